// localization_corrector in a real container process: VIO and drift in,
// corrected odometry with covariance out.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "test_support.hpp"

namespace swarmsight {
namespace {

using namespace std::chrono_literals;

class LocalizationCorrectorComponent : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::unique_domain();
    dir_ = testing::temp_dir("corrector");
    std::ofstream(dir_ + "/c.yaml") << "components:\n  - component: localization_corrector\n"
                                       "    params: {max_rate_hz: 0}\n";
    group_.spawn("drone_4", {testing::swarmsight_binary(), "container", "--drone-id", "4", "--config", dir_ + "/c.yaml"},
                 {}, dir_ + "/drone_4.log");
  }
  void TearDown() override {
    group_.stop_all(3s);
    runtime::clean_stale_shm();
  }
  static nav_msgs::msg::Odometry vio(double t, double x) {
    nav_msgs::msg::Odometry o;
    o.header().stamp(runtime::to_msg_time(t));
    o.pose().pose().position().x(x);
    o.pose().pose().position().y(2.0);
    o.pose().pose().orientation().w(1.0);
    o.pose().covariance()[0] = 0.001;
    return o;
  }
  static swarmsight_msgs::msg::DriftEstimate drift(uint64_t term, uint64_t seq, uint32_t id, double dx) {
    swarmsight_msgs::msg::DriftEstimate d;
    d.leader_term(term);
    d.seq(seq);
    swarmsight_msgs::msg::DroneDrift dd;
    dd.drone_id(id);
    dd.drift().x(dx);
    dd.covariance()[0] = 0.04;
    dd.covariance()[4] = 0.04;
    dd.covariance()[8] = 0.01;
    d.drifts().push_back(dd);
    return d;
  }

  std::string dir_;
  runtime::ProcessGroup group_;
};

TEST_F(LocalizationCorrectorComponent, SubtractsTheLatestDriftAndAddsItsCovariance) {
  testing::TestParticipant tp;
  testing::Injector<nav_msgs::msg::Odometry> vio_in(tp, "/drone_4/vio/odometry", runtime::QosPreset::kSensor);
  testing::Injector<swarmsight_msgs::msg::DriftEstimate> drift_in(tp, runtime::topics::kDrift,
                                                                  runtime::QosPreset::kReliableState);
  testing::Probe<nav_msgs::msg::Odometry> out(tp, "/drone_4/odometry", runtime::QosPreset::kViz);
  ASSERT_TRUE(testing::wait_until([&] { return vio_in.matched() > 0 && drift_in.matched() > 0; }, 15s));

  // Before any drift: VIO passes through.
  double t = 1.0;
  ASSERT_TRUE(out.wait_for([&](const auto& v) { vio_in.publish(vio(t += 0.01, 10.0)); return !v.empty(); }, 10s));
  EXPECT_DOUBLE_EQ(out.samples().front().pose().pose().position().x(), 10.0);

  drift_in.publish(drift(1, 1, 4, 0.75));
  ASSERT_TRUE(out.wait_for(
      [&](const auto& v) {
        vio_in.publish(vio(t += 0.01, 10.0));
        return !v.empty() && std::abs(v.back().pose().pose().position().x() - 9.25) < 1e-12;
      },
      10s));
  const auto last = out.samples().back();
  EXPECT_NEAR(last.pose().covariance()[0], 0.041, 1e-12);  // VIO 0.001 + drift 0.04
  EXPECT_EQ(last.header().frame_id(), "swarm/odom");  // corrected: in the swarm frame
  EXPECT_EQ(last.child_frame_id(), "drone_4/base_link");

  // A deposed leader's late estimate (older term) must not undo the new one.
  drift_in.publish(drift(2, 1, 4, 0.5));
  ASSERT_TRUE(out.wait_for(
      [&](const auto& v) {
        vio_in.publish(vio(t += 0.01, 10.0));
        return std::abs(v.back().pose().pose().position().x() - 9.5) < 1e-12;
      },
      10s));
  drift_in.publish(drift(1, 2, 4, 3.0));
  // Flush: a newer sample from the current term must still be the one applied afterwards.
  drift_in.publish(drift(2, 2, 4, 0.25));
  ASSERT_TRUE(out.wait_for(
      [&](const auto& v) {
        vio_in.publish(vio(t += 0.01, 10.0));
        return std::abs(v.back().pose().pose().position().x() - 9.75) < 1e-12;
      },
      10s));
  for (const auto& o : out.samples()) EXPECT_GT(o.pose().pose().position().x(), 9.0) << "older term was applied";
}

}  // namespace
}  // namespace swarmsight
