// On-demand subscriptions (Component::create_subscription_on_demand): the
// drift_estimator's /swarm/detections reader exists only while the component
// is active, so a detection writer of another participant matches it only
// then and sends a standby nothing; `standby_detections: true` keeps it
// always. An in-process container (so the test can activate the component
// itself) and the test's own Fast DDS participant as the writer.
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>

#include <gtest/gtest.h>

#include "swarmsight/runtime/container.hpp"
#include "test_support.hpp"

namespace swarmsight::runtime {
namespace {

using namespace std::chrono_literals;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DroneState;

ContainerConfig config(const std::string& estimator_params) {
  return ContainerConfig::from_yaml(
      YAML::Load("{container: {leader: \"off\", status_period_s: 0}, components: [{component: drift_estimator, "
                 "params: {" +
                 estimator_params + "}}]}"),
      "inline.yaml", 5);
}

/// The component's own count of matched writers of `topic` (nullopt: it has no reader of it now).
std::optional<uint64_t> matched_writers(const Component& c, const std::string& topic) {
  for (const auto& [key, n] : c.matched_counts())
    if (key == "matched_writers:" + topic) return n;
  return std::nullopt;
}

/// One of the component's /swarm/status counters (nullopt: it has none).
std::optional<uint64_t> counter(const Component& c, const std::string& name) {
  for (const auto& [k, v] : c.counters())
    if (k == name) return v;
  return std::nullopt;
}

/// A frame from an observer no state ever introduced: the estimator counts it
/// as unknown_observer, which shows that the frame reached its callback.
DetectionArray frame_of_unknown_observer(uint64_t seq) {
  DetectionArray f;
  f.header().stamp(to_msg_time(1.0));
  f.observer_id(42);
  f.seq(seq);
  swarmsight_msgs::msg::Detection d;
  d.target_id(43);
  d.position_body().x(2.0);
  for (int k : {0, 4, 8}) d.covariance()[k] = 0.01;
  f.detections().push_back(d);
  return f;
}

class OnDemandSubscription : public ::testing::Test {
 protected:
  void SetUp() override { testing::unique_domain(); }
  void TearDown() override {
    if (container) container->shutdown();
    container.reset();
    clean_stale_shm();
  }
  /// An in-process container with a drift_estimator given `params`, started; its component.
  Component* start(const std::string& params) {
    container = std::make_unique<Container>(config(params));
    container->load();
    container->start();
    return container->find("drift_estimator");
  }

  std::unique_ptr<Container> container;
};

TEST_F(OnDemandSubscription, OnlyTheActiveDriftEstimatorHasADetectionReader) {
  Component* est = start("");
  ASSERT_NE(est, nullptr);
  testing::TestParticipant tp;
  testing::Injector<DroneState> states(tp, topics::kStates, QosPreset::kState);
  testing::Injector<DetectionArray> detections(tp, topics::kDetections, QosPreset::kEvent);

  // Inactive: its states reader matches the test's writer (both ways), its
  // detections reader does not exist (announced in the same discovery
  // exchange, it would have matched by then).
  ASSERT_TRUE(testing::wait_until(
      [&] { return states.matched() == 1 && matched_writers(*est, topics::kStates).value_or(0) == 1; }, 15s));
  EXPECT_EQ(detections.matched(), 0u);
  EXPECT_FALSE(matched_writers(*est, topics::kDetections).has_value());
  EXPECT_EQ(counter(*est, "detections_reader"), std::optional<uint64_t>(0));
  const size_t inactive_readers = est->reader_guids().size();
  // The port is declared all the same (--list-ports, docs/ports.md).
  bool declared = false;
  for (const auto& p : est->ports())
    if (p.ros_topic == topics::kDetections && p.direction == PortInfo::Direction::kIn)
      declared = p.note == "reader only while active";
  EXPECT_TRUE(declared);

  for (uint64_t term : {1, 2}) {  // twice: a reader deleted at deactivation is created again
    const auto t_activate = std::chrono::steady_clock::now();
    est->set_active(true, term);
    ASSERT_TRUE(testing::wait_until(
        [&] { return detections.matched() == 1 && matched_writers(*est, topics::kDetections).value_or(0) == 1; }, 15s))
        << "term " << term;
    // What a failover pays for it (docs/networking.md): on loopback a discovery round trip.
    std::printf("term %llu: the detection reader matched both ways %.1f ms after set_active\n",
                static_cast<unsigned long long>(term),
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_activate).count());
    EXPECT_EQ(est->reader_guids().size(), inactive_readers + 1);
    EXPECT_EQ(counter(*est, "detections_reader"), std::optional<uint64_t>(1));
    // Frames reach the callback (re-sent until the reader's side has matched too).
    const uint64_t before = est->drops().get("unknown_observer");
    uint64_t seq = 100 * term;
    ASSERT_TRUE(testing::wait_until(
        [&] {
          detections.publish(frame_of_unknown_observer(++seq));
          return est->drops().get("unknown_observer") > before;
        },
        10s, 50ms))
        << "term " << term;

    est->set_active(false, term);
    ASSERT_TRUE(testing::wait_until(
        [&] { return detections.matched() == 0 && !matched_writers(*est, topics::kDetections).has_value(); }, 15s))
        << "term " << term;
    EXPECT_EQ(est->reader_guids().size(), inactive_readers);
    EXPECT_EQ(counter(*est, "detections_reader"), std::optional<uint64_t>(0));
  }
}

TEST_F(OnDemandSubscription, StandbyDetectionsKeepsTheReaderWhileInactive) {
  Component* est = start("standby_detections: true");
  ASSERT_NE(est, nullptr);
  for (const auto& p : est->ports()) {
    if (p.ros_topic == topics::kDetections) {
      EXPECT_EQ(p.note, "");
    }
  }
  testing::TestParticipant tp;
  testing::Injector<DetectionArray> detections(tp, topics::kDetections, QosPreset::kEvent);
  ASSERT_TRUE(testing::wait_until([&] { return detections.matched() == 1; }, 15s));
  const size_t readers = est->reader_guids().size();
  est->set_active(true, 1);
  ASSERT_TRUE(testing::wait_until([&] { return est->active(); }, 5s));
  est->set_active(false, 1);
  ASSERT_TRUE(testing::wait_until([&] { return !est->active(); }, 5s));
  // A deleted reader would unmatch the writer within a discovery round trip
  // (the test above sees it in milliseconds); this one must not.
  EXPECT_FALSE(testing::wait_until([&] { return detections.matched() == 0; }, 1s));
  EXPECT_EQ(est->reader_guids().size(), readers);
  EXPECT_EQ(counter(*est, "detections_reader"), std::optional<uint64_t>(1));
}

}  // namespace
}  // namespace swarmsight::runtime
