#include "swarmsight/runtime/qos.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace swarmsight::runtime {
namespace {

namespace dds = eprosima::fastdds::dds;

TEST(QosPresets, SensorIsBestEffortVolatile) {
  const auto w = writer_qos(QosPreset::kSensor);
  EXPECT_EQ(w.reliability().kind, dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(w.durability().kind, dds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(w.history().kind, dds::KEEP_LAST_HISTORY_QOS);
}

TEST(QosPresets, StateHasLifespanAndDeepReaderHistory) {
  QosTuning t;
  t.state_lifespan_s = 0.25;
  t.state_reader_depth = 300;
  const auto w = writer_qos(QosPreset::kState, t);
  const auto r = reader_qos(QosPreset::kState, t);
  EXPECT_EQ(w.reliability().kind, dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(w.lifespan().duration.seconds, 0);
  EXPECT_EQ(w.lifespan().duration.nanosec, 250000000u);
  EXPECT_EQ(r.history().depth, 300);
}

// A status reader holds one burst of the whole swarm (100 drones x 9 statuses
// on the same sim tick); the writer keeps 10, as ros2 topic echo expects.
TEST(QosPresets, StatusReaderHoldsAWholeSwarmsBurst) {
  EXPECT_EQ(writer_qos(QosPreset::kStatus).history().depth, 10);
  EXPECT_GE(reader_qos(QosPreset::kStatus).history().depth, 100 * 9);
  EXPECT_EQ(reader_qos(QosPreset::kStatus).reliability().kind, dds::BEST_EFFORT_RELIABILITY_QOS);
  QosTuning t;
  t.status_reader_depth = 64;
  EXPECT_EQ(reader_qos(QosPreset::kStatus, t).history().depth, 64);
}

// Fast DDS would silently use max_samples_per_instance (400 by default) as the
// depth: every deep history raises the limit with it, consistently
// (max_samples >= max_instances x max_samples_per_instance, else Fast DDS
// refuses the QoS).
TEST(QosPresets, DeepHistoriesRaiseTheirResourceLimits) {
  for (auto p : all_presets()) {
    for (const auto& [limits, depth] : {std::pair{reader_qos(p).resource_limits(), reader_qos(p).history().depth},
                                        std::pair{writer_qos(p).resource_limits(), writer_qos(p).history().depth}}) {
      EXPECT_GE(limits.max_samples_per_instance, depth) << to_string(p);
      EXPECT_GE(limits.max_samples, limits.max_instances * limits.max_samples_per_instance) << to_string(p);
    }
  }
  EXPECT_EQ(reader_qos(QosPreset::kStatus).resource_limits().max_samples_per_instance, 1024);
  EXPECT_EQ(reader_qos(QosPreset::kRosout).resource_limits().max_samples_per_instance, 1000);
}

TEST(QosPresets, ReliableStateIsTransientLocalKeepLastOne) {
  for (auto p : {QosPreset::kReliableState, QosPreset::kSnapshot}) {
    const auto w = writer_qos(p);
    const auto r = reader_qos(p);
    EXPECT_EQ(w.reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
    EXPECT_EQ(w.durability().kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
    EXPECT_EQ(r.durability().kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
    EXPECT_EQ(w.history().depth, 1);
  }
}

TEST(QosPresets, CommandIsReliableWithLifespan) {
  QosTuning t;
  t.command_lifespan_s = 2.0;
  const auto w = writer_qos(QosPreset::kCommand, t);
  EXPECT_EQ(w.reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.lifespan().duration.seconds, 2);
}

TEST(QosPresets, ReliableWritersUseTunedHeartbeat) {
  QosTuning t;
  t.heartbeat_period_s = 0.05;
  const auto w = writer_qos(QosPreset::kEvent, t);
  EXPECT_EQ(w.reliable_writer_qos().times.heartbeatPeriod.seconds, 0);
  EXPECT_EQ(w.reliable_writer_qos().times.heartbeatPeriod.nanosec, 50000000u);
}

TEST(QosPresets, SnapshotWriterIsAsynchronousBehindTheFlowController) {
  const auto w = writer_qos(QosPreset::kSnapshot);
  EXPECT_EQ(w.publish_mode().kind, dds::ASYNCHRONOUS_PUBLISH_MODE);
  EXPECT_STREQ(w.publish_mode().flow_controller_name, kSnapshotFlowController);
}

TEST(QosPresets, VizWriterIsReliableSoBothRvizAndEchoDefaultsMatch) {
  const auto w = writer_qos(QosPreset::kViz);
  EXPECT_EQ(w.reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.durability().kind, dds::VOLATILE_DURABILITY_QOS);
}

// tf2_ros (geometry2 tf2_ros/include/tf2_ros/qos.hpp): DynamicBroadcasterQoS = QoS(100),
// StaticBroadcasterQoS = QoS(1).transient_local(), StaticListenerQoS = QoS(100).transient_local().
TEST(QosPresets, TfPresetsAreTheOnesTf2RosUses) {
  const auto tf = writer_qos(QosPreset::kTf);
  EXPECT_EQ(tf.reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(tf.durability().kind, dds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(tf.history().depth, 100);
  EXPECT_EQ(reader_qos(QosPreset::kTf).history().depth, 100);
  const auto st = writer_qos(QosPreset::kTfStatic);
  EXPECT_EQ(st.reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(st.durability().kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(st.history().kind, dds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(st.history().depth, 1);
  const auto sr = reader_qos(QosPreset::kTfStatic);
  EXPECT_EQ(sr.durability().kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(sr.history().depth, 100);
}

TEST(QosPresets, NamesRoundTripAndUnknownNameListsValidOnes) {
  for (auto p : all_presets()) EXPECT_EQ(preset_from_string(to_string(p)), p);
  try {
    preset_from_string("fast");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("unknown QoS preset 'fast' (known: sensor, state,"));
  }
}

}  // namespace
}  // namespace swarmsight::runtime
