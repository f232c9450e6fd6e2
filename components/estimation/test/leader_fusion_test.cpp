#include "swarmsight/estimation/leader_fusion.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace swarmsight::estimation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Drone `id` at x = `x` (y = 10·id, z = 1), level, at time t.
FusionState state(DroneId id, double t, double x = 0.0) {
  FusionState s;
  s.id = id;
  s.t = t;
  s.p_WB = Eigen::Vector3d(x, 10.0 * id, 1.0);
  return s;
}

/// Observer `obs` sees `target` (-1: anonymous) at image time t, measured
/// `z` (observer body = W, the states are level).
FusionFrame frame(DroneId obs, std::uint64_t seq, double t, std::int64_t target, const Eigen::Vector3d& z) {
  FusionFrame f;
  f.observer = obs;
  f.seq = seq;
  f.t = t;
  FusionDetection d;
  d.target_id = target;
  d.p_OT_O = z;
  d.N_O = 0.01 * Eigen::Matrix3d::Identity();
  f.detections.push_back(d);
  return f;
}

/// The true relative position of drone 2 seen from drone 1 (both at x = 0).
const Eigen::Vector3d kZ12(0.0, 10.0, 0.0);

std::size_t count(const FusionReport& r, const std::string& reason) {
  std::size_t n = 0;
  for (const auto& d : r.drops) n += d.reason == reason;
  return n;
}

class LeaderFusionTest : public ::testing::Test {
 protected:
  LeaderFusionParams params() const {
    LeaderFusionParams p;
    p.detection_wait_s = 0.3;
    p.max_pending_frames = 2;
    return p;
  }

  /// Drones 1 and 2 with states at t = 0 and 1 (history and filter).
  void two_drones() {
    for (double t : {0.0, 1.0})
      for (DroneId id : {1u, 2u}) ASSERT_TRUE(sut.on_state(state(id, t), &filter, r));
    ASSERT_TRUE(r.drops.empty());
    r = {};
  }

  DriftFilter filter;
  LeaderFusion sut{params()};
  FusionReport r;
};

TEST_F(LeaderFusionTest, DroneJoinsTheFilterAtItsFirstStateOnlyOnTheLeader) {
  ASSERT_TRUE(sut.on_state(state(1, 0.0), nullptr, r));  // not the leader: history only
  EXPECT_FALSE(filter.has_drone(1));
  EXPECT_NE(sut.poses().history(1), nullptr);
  EXPECT_TRUE(r.joined.empty());

  ASSERT_TRUE(sut.on_state(state(1, 1.0), &filter, r));
  ASSERT_TRUE(sut.on_state(state(2, 1.0), &filter, r));
  ASSERT_TRUE(sut.on_state(state(2, 2.0), &filter, r));

  EXPECT_TRUE(filter.has_drone(1));
  ASSERT_EQ(r.joined.size(), 2u);
  EXPECT_EQ(r.joined[0], std::make_pair(DroneId{1}, std::size_t{1}));
  EXPECT_EQ(r.joined[1], std::make_pair(DroneId{2}, std::size_t{2}));
  EXPECT_TRUE(r.drops.empty());
}

TEST_F(LeaderFusionTest, ReadyFrameIsFusedAtOnce) {
  two_drones();
  sut.on_detections(frame(1, 1, 0.5, 2, kZ12), 5.0, filter, r);
  EXPECT_EQ(r.updates_applied, 1u);
  EXPECT_EQ(filter.counters().updates_applied, 1u);
  EXPECT_EQ(sut.pending_frames(), 0u);
  EXPECT_TRUE(r.drops.empty());
}

TEST_F(LeaderFusionTest, FrameNewerThanAStateWaitsAndIsFusedWhenTheStateArrives) {
  two_drones();
  sut.on_detections(frame(1, 1, 1.5, 2, kZ12), 5.0, filter, r);
  EXPECT_EQ(sut.pending_frames(), 1u);
  EXPECT_EQ(r.updates_applied, 0u);

  // The observer catches up, the target does not yet: still waiting.
  ASSERT_TRUE(sut.on_state(state(1, 2.0), &filter, r));
  EXPECT_FALSE(sut.process_next_pending(5.1, filter, r));
  EXPECT_EQ(sut.pending_frames(), 1u);

  ASSERT_TRUE(sut.on_state(state(2, 2.0), &filter, r));
  EXPECT_TRUE(sut.process_next_pending(5.1, filter, r));
  EXPECT_EQ(sut.pending_frames(), 0u);
  EXPECT_EQ(r.updates_applied, 1u);
  EXPECT_TRUE(r.drops.empty()) << r.drops.front().reason;
}

TEST_F(LeaderFusionTest, FrameWaitsAtMostDetectionWaitThenIsTriedAndCountedTooNew) {
  two_drones();
  sut.on_detections(frame(1, 1, 1.5, 2, kZ12), 10.0, filter, r);
  EXPECT_FALSE(sut.process_next_pending(10.2, filter, r));  // 0.2 s < 0.3 s
  EXPECT_EQ(sut.pending_frames(), 1u);

  sut.process_pending(10.5, filter, r);

  EXPECT_EQ(sut.pending_frames(), 0u);
  EXPECT_EQ(r.updates_applied, 0u);
  ASSERT_EQ(r.drops.size(), 1u);
  EXPECT_EQ(r.drops[0].reason, "too_new");
  EXPECT_NE(r.drops[0].detail.find("frame of drone 1 seq 1"), std::string::npos) << r.drops[0].detail;
}

TEST_F(LeaderFusionTest, ReportCarriesTheSourceTimeOfTheNewestFrameThatApplied) {
  two_drones();
  // A waiting frame keeps its source time until it is fused.
  FusionFrame waiting = frame(1, 1, 1.5, 2, kZ12);
  waiting.source_time = 100.25;
  sut.on_detections(waiting, 5.0, filter, r);
  EXPECT_EQ(r.newest_fused_source_time, 0.0);
  ASSERT_TRUE(sut.on_state(state(1, 2.0), &filter, r));
  ASSERT_TRUE(sut.on_state(state(2, 2.0), &filter, r));
  ASSERT_TRUE(sut.process_next_pending(5.1, filter, r));
  ASSERT_EQ(r.updates_applied, 1u);
  EXPECT_EQ(r.newest_fused_source_time, 100.25);

  // A frame whose only detection is refused does not count, however new.
  r = {};
  FusionFrame refused = frame(1, 2, 1.8, 1, kZ12);  // target = observer: same_drone
  refused.source_time = 200.0;
  sut.on_detections(refused, 5.2, filter, r);
  FusionFrame applied = frame(1, 3, 1.9, 2, kZ12);
  applied.source_time = 150.5;
  sut.on_detections(applied, 5.3, filter, r);
  EXPECT_EQ(count(r, "same_drone"), 1u);
  EXPECT_EQ(r.updates_applied, 1u);
  EXPECT_EQ(r.newest_fused_source_time, 150.5);
}

TEST_F(LeaderFusionTest, FullQueueForcesTheOldestFrameOut) {
  two_drones();
  for (std::uint64_t seq = 1; seq <= 3; ++seq) sut.on_detections(frame(1, seq, 1.5, 2, kZ12), 5.0, filter, r);

  EXPECT_EQ(sut.pending_frames(), 2u);  // max_pending_frames
  ASSERT_EQ(r.drops.size(), 1u);        // seq 1, tried while its states are missing
  EXPECT_EQ(r.drops[0].reason, "too_new");
  EXPECT_NE(r.drops[0].detail.find("seq 1:"), std::string::npos) << r.drops[0].detail;

  // The end of a bag: the rest is tried too, oldest first.
  sut.flush_pending(filter, r);
  EXPECT_EQ(sut.pending_frames(), 0u);
  ASSERT_EQ(count(r, "too_new"), 3u);
  EXPECT_NE(r.drops[2].detail.find("seq 3:"), std::string::npos) << r.drops[2].detail;
}

TEST_F(LeaderFusionTest, NoWaitWithZeroDetectionWait) {
  LeaderFusionParams p = params();
  p.detection_wait_s = 0.0;
  sut = LeaderFusion(p);
  two_drones();
  sut.on_detections(frame(1, 1, 1.5, 2, kZ12), 5.0, filter, r);
  EXPECT_EQ(sut.pending_frames(), 0u);
  EXPECT_EQ(count(r, "too_new"), 1u);
}

TEST_F(LeaderFusionTest, UnknownTargetIsCountedUnknownDrone) {
  two_drones();
  sut.on_detections(frame(1, 1, 0.5, 7, kZ12), 5.0, filter, r);  // drone 7: never a state
  EXPECT_EQ(sut.pending_frames(), 0u);                           // nothing to wait for
  ASSERT_EQ(r.drops.size(), 1u);
  EXPECT_EQ(r.drops[0].reason, "unknown_drone");
}

TEST_F(LeaderFusionTest, BadDetectionsAreCountedByReason) {
  two_drones();
  sut.on_detections(frame(1, 1, 0.5, 1, kZ12), 5.0, filter, r);                          // observer itself
  sut.on_detections(frame(1, 2, 0.5, -2, kZ12), 5.0, filter, r);                         // bad target id
  sut.on_detections(frame(1, 3, 0.5, 2, Eigen::Vector3d(kNaN, 0, 0)), 5.0, filter, r);  // NaN
  sut.on_detections(frame(1, 4, kNaN, 2, kZ12), 5.0, filter, r);                         // NaN stamp
  sut.on_detections(frame(1, 5, 0.5, 2, Eigen::Vector3d(0, 20, 0)), 5.0, filter, r);    // 10 m off
  sut.on_detections(frame(1, 6, -5.0, 2, kZ12), 5.0, filter, r);                         // before the history
  sut.on_detections(FusionFrame{}, 5.0, filter, r);                                      // empty: ignored

  EXPECT_EQ(count(r, "same_drone"), 1u);
  EXPECT_EQ(count(r, "invalid"), 3u);
  EXPECT_EQ(count(r, "gate"), 1u);
  EXPECT_EQ(count(r, "too_old"), 1u);
  EXPECT_EQ(r.drops.size(), 6u);
  EXPECT_EQ(r.updates_applied, 0u);
  EXPECT_EQ(sut.pending_frames(), 0u);
}

TEST_F(LeaderFusionTest, AnonymousDetectionsAreAssociatedOrCountedUnassociated) {
  two_drones();
  sut.on_detections(frame(1, 1, 0.5, -1, kZ12), 5.0, filter, r);
  EXPECT_EQ(r.updates_applied, 1u);
  EXPECT_TRUE(r.drops.empty());

  sut.on_detections(frame(1, 2, 0.5, -1, Eigen::Vector3d(30, -30, 5)), 5.0, filter, r);  // nobody there
  EXPECT_EQ(r.updates_applied, 1u);
  EXPECT_EQ(count(r, "unassociated"), 1u);

  sut.on_detections(frame(9, 3, 0.5, -1, kZ12), 5.0, filter, r);  // observer without a state
  EXPECT_EQ(count(r, "unknown_drone"), 1u);
}

TEST_F(LeaderFusionTest, ReportsWhereEachAnonymousDetectionWent) {
  two_drones();
  FusionFrame f = frame(1, 7, 0.5, 2, kZ12);  // a named one first: not an association
  FusionDetection nobody;
  nobody.p_OT_O = Eigen::Vector3d(30, -30, 5);
  nobody.N_O = 0.01 * Eigen::Matrix3d::Identity();
  f.detections.push_back(nobody);                   // index 1: unassociated, not listed
  f.detections.push_back(frame(1, 7, 0.5, -1, kZ12).detections[0]);  // index 2: drone 2
  sut.on_detections(f, 5.0, filter, r);
  ASSERT_EQ(r.associations.size(), 1u);
  EXPECT_EQ(r.associations[0].observer, 1u);
  EXPECT_EQ(r.associations[0].seq, 7u);
  EXPECT_EQ(r.associations[0].index, 2u);
  EXPECT_EQ(r.associations[0].target, 2u);
  EXPECT_TRUE(r.associations[0].applied);
  EXPECT_EQ(r.associations[0].frame_size, 3u) << "index 2 of the frame's three detections";
  EXPECT_DOUBLE_EQ(r.associations[0].t, 0.5) << "the image time";
  EXPECT_EQ(r.updates_applied, 2u);
}

TEST_F(LeaderFusionTest, AnonymousFrameWaitsForEveryDroneOfTheFilter) {
  two_drones();
  ASSERT_TRUE(sut.on_state(state(1, 2.0), &filter, r));  // drone 2 still at 1.0
  sut.on_detections(frame(1, 1, 1.5, -1, kZ12), 5.0, filter, r);
  EXPECT_EQ(sut.pending_frames(), 1u);
  ASSERT_TRUE(sut.on_state(state(2, 2.0), &filter, r));
  sut.process_pending(5.0, filter, r);
  EXPECT_EQ(sut.pending_frames(), 0u);
  EXPECT_EQ(r.updates_applied, 1u);
}

TEST_F(LeaderFusionTest, AStateBeyond1e5MetresIsCountedInvalidAndKeptOut) {
  FusionState s = state(1, 0.0, 1e300);  // finite: found by the hostile peer test
  EXPECT_FALSE(sut.on_state(s, &filter, r));
  s = state(1, 0.0);
  s.v_WB.y() = -2e5;
  EXPECT_FALSE(sut.on_state(s, &filter, r));
  EXPECT_EQ(count(r, "invalid_state"), 2u);
  EXPECT_FALSE(filter.has_drone(1));
  EXPECT_TRUE(sut.on_state(state(1, 0.0, 99999.0), &filter, r));
}

TEST_F(LeaderFusionTest, NaNStateIsCountedInvalidAndKeptOut) {
  FusionState s = state(1, 0.0);
  s.v_WB.x() = kNaN;
  EXPECT_FALSE(sut.on_state(s, &filter, r));
  s = state(1, kNaN);
  EXPECT_FALSE(sut.on_state(s, &filter, r));
  s = state(1, 0.0);
  s.q_WB = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_FALSE(sut.on_state(s, &filter, r));

  EXPECT_EQ(count(r, "invalid_state"), 3u);
  // No history is left behind: a frame needing drone 1 counts it unknown at
  // once instead of waiting detection_wait_s for it.
  EXPECT_EQ(sut.poses().history(1), nullptr);
  EXPECT_FALSE(filter.has_drone(1));
}

TEST_F(LeaderFusionTest, OutOfOrderAndStaleStatesAreCounted) {
  ASSERT_TRUE(sut.on_state(state(1, 10.0), &filter, r));
  ASSERT_TRUE(sut.on_state(state(1, 11.0), &filter, r));
  // Inside the history (it interpolates with it) but not newer for the filter.
  EXPECT_TRUE(sut.on_state(state(1, 10.5), &filter, r));
  EXPECT_EQ(count(r, "state_out_of_order"), 1u);
  // Older than max_age before the newest: not even the history takes it.
  EXPECT_FALSE(sut.on_state(state(1, 1.0), &filter, r));
  EXPECT_EQ(count(r, "stale_state"), 1u);
  EXPECT_EQ(r.drops.size(), 2u);
}

// ---- VIO faults (issue 17 item 5, docs/reliability.md) -----------------------

/// Drone `id` flying at 1 m/s along x from x = 0 at t = 0 (y = 10·id), VIO
/// offset by `jump` (a reset moves the VIO, not the drone).
FusionState flying(DroneId id, double t, const Eigen::Vector3d& jump = Eigen::Vector3d::Zero()) {
  FusionState s = state(id, t, t);
  s.p_WB += jump;
  s.v_WB = Eigen::Vector3d(1.0, 0.0, 0.0);
  return s;
}

class VioFaultTest : public LeaderFusionTest {
 protected:
  /// Drones 1, 2, 3 flying 0..1 s at 20 Hz, detections 1->2 and 2->3 fused
  /// (drifts and cross-covariances non-zero).
  void fly_and_fuse() {
    DriftFilterParams fp;
    fp.initial_variance = 0.04;
    filter = DriftFilter(fp);
    for (int k = 0; k <= 20; ++k)
      for (DroneId id : {1u, 2u, 3u}) ASSERT_TRUE(sut.on_state(flying(id, 0.05 * k), &filter, r));
    // Drone 2 measured 0.1 m off in x from both neighbours: its drift moves.
    sut.on_detections(frame(1, 1, 0.5, 2, kZ12 + Eigen::Vector3d(-0.1, 0, 0)), 1.0, filter, r);
    sut.on_detections(frame(2, 2, 0.6, 3, kZ12 + Eigen::Vector3d(0.1, 0, 0)), 1.0, filter, r);
    ASSERT_EQ(r.updates_applied, 2u);
    ASSERT_TRUE(r.drops.empty()) << r.drops.front().reason << ": " << r.drops.front().detail;
    r = {};
  }
};

TEST_F(VioFaultTest, VioResetReJoinsTheDroneWithAWidePriorAndKeepsTheOthers) {
  fly_and_fuse();
  const Eigen::Vector3d d1 = *filter.drift(1), d2 = *filter.drift(2), d3 = *filter.drift(3);
  const Eigen::Matrix3d P1 = *filter.drift_covariance(1);
  const Eigen::Matrix3d P13 = *filter.cross_covariance(1, 3);
  ASSERT_GT(filter.cross_covariance(1, 2)->norm(), 1e-6);

  // VINS re-initialises on drone 2: its VIO jumps 4 m in x and 3 m in y.
  const Eigen::Vector3d jump(4.0, -3.0, 0.0);
  ASSERT_TRUE(sut.on_state(flying(2, 1.05, jump), &filter, r));

  ASSERT_EQ(count(r, "vio_reset"), 1u);
  EXPECT_NE(r.drops[0].detail.find("VIO reset at t = 1.05 s: jump of 5 m"), std::string::npos) << r.drops[0].detail;
  // Drift d = p_vio - p_true moved by the jump, with a wide prior and no correlations.
  EXPECT_LT((*filter.drift(2) - (d2 + jump)).norm(), 1e-9);
  EXPECT_TRUE(filter.drift_covariance(2)->isApprox(4.0 * Eigen::Matrix3d::Identity()));
  EXPECT_EQ(filter.cross_covariance(1, 2)->norm(), 0.0);
  EXPECT_EQ(filter.cross_covariance(2, 3)->norm(), 0.0);
  // The others are untouched.
  EXPECT_EQ(*filter.drift(1), d1);
  EXPECT_EQ(*filter.drift(3), d3);
  EXPECT_EQ(*filter.drift_covariance(1), P1);
  EXPECT_EQ(*filter.cross_covariance(1, 3), P13);
  // The old VIO frame's poses are gone; propagation restarts at the new pose
  // (the 5 m jump adds no random walk).
  EXPECT_EQ(sut.poses().history(2)->size(), 1u);
  ASSERT_TRUE(sut.on_state(flying(2, 1.10, jump), &filter, r));
  EXPECT_LT((filter.drift_covariance(2)->diagonal() - Eigen::Vector3d::Constant(4.0)).maxCoeff(), 1e-3);
  EXPECT_EQ(r.drops.size(), 1u);
}

TEST_F(VioFaultTest, DetectionFromBeforeAResetIsNotFusedAcrossTheJump) {
  fly_and_fuse();
  // A frame of image time 0.9 s is late; the reset at 1.05 s arrives first.
  const Eigen::Vector3d jump(6.0, 0.0, 0.0);
  for (DroneId id : {1u, 3u}) ASSERT_TRUE(sut.on_state(flying(id, 1.05), &filter, r));
  ASSERT_TRUE(sut.on_state(flying(2, 1.05, jump), &filter, r));
  const Eigen::VectorXd x = filter.state();
  sut.on_detections(frame(1, 3, 0.9, 2, kZ12), 2.0, filter, r);
  EXPECT_EQ(r.updates_applied, 0u);
  EXPECT_EQ(count(r, "too_old"), 1u);
  EXPECT_EQ(filter.state(), x);
}

TEST_F(VioFaultTest, StateStampedBeforeAResetIsRefused) {
  fly_and_fuse();
  ASSERT_TRUE(sut.on_state(flying(2, 1.10, Eigen::Vector3d(0, 5, 0)), &filter, r));
  // A late state of the old frame would be interpolated with the new one.
  EXPECT_FALSE(sut.on_state(flying(2, 1.05), &filter, r));
  EXPECT_EQ(count(r, "pre_reset_state"), 1u);
  EXPECT_EQ(sut.poses().history(2)->size(), 1u);
}

TEST_F(VioFaultTest, AfterAResetDetectionsPullTheDriftBackToTheTruth) {
  fly_and_fuse();
  const Eigen::Vector3d d1 = *filter.drift(1);
  const Eigen::Vector3d jump(3.0, 2.0, -1.0);
  for (int k = 21; k <= 60; ++k) {
    const double t = 0.05 * k;
    ASSERT_TRUE(sut.on_state(flying(1, t), &filter, r));
    ASSERT_TRUE(sut.on_state(flying(2, t, jump), &filter, r));
    ASSERT_TRUE(sut.on_state(flying(3, t), &filter, r));
    // Perfect detections of 2 by 1 (at the truth).
    if (k % 5 == 0) sut.on_detections(frame(1, 10 + k, t - 0.05, 2, kZ12), t, filter, r);
  }
  EXPECT_EQ(count(r, "vio_reset"), 1u);
  EXPECT_EQ(count(r, "gate"), 0u);
  // Relative drift d2 - d1 = jump (+ drone 1's drift, which the detections
  // cannot tell apart from drone 2's): back to the jump within centimetres.
  EXPECT_LT(((*filter.drift(2) - *filter.drift(1)) - jump).norm(), 0.05);
  EXPECT_LT((*filter.drift(1) - d1).norm(), 0.05);
}

TEST_F(VioFaultTest, AccelerationAndLossGapsAreNotAReset) {
  DriftFilter f;
  // 5 m/s² along x from rest, states at 20 Hz with a 1.5 s gap (radio loss).
  auto accel = [](double t) {
    FusionState s = state(1, t, 2.5 * t * t);
    s.v_WB = Eigen::Vector3d(5.0 * t, 0.0, 0.0);
    return s;
  };
  for (int k = 0; k <= 20; ++k) ASSERT_TRUE(sut.on_state(accel(0.05 * k), &f, r));
  ASSERT_TRUE(sut.on_state(accel(2.5), &f, r));
  // A turn: velocity reverses over 0.5 s (the mean-velocity prediction misses 0.3 m).
  FusionState turn = state(1, 3.0, 15.625 + 0.3);  // x(2.5 s) = 15.625 m, mean velocity 0
  turn.v_WB = Eigen::Vector3d(-12.5, 0.0, 0.0);
  ASSERT_TRUE(sut.on_state(turn, &f, r));
  EXPECT_EQ(count(r, "vio_reset"), 0u);
  EXPECT_TRUE(r.drops.empty()) << r.drops.front().detail;
}

// White VIO noise (σ_v = 0.2 m per sample, the robustness grid's largest)
// is not a reset: two samples differ by |N(0, 2σ_v²)| per axis, often more
// than vio_reset_jump_m = 1 m in 3-D. The test allows 6·√2·σ_v for it when
// told the noise, and a real reset of metres is still one.
TEST_F(VioFaultTest, WhiteVioNoiseIsNotTakenForAReset) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  auto noisy = [&](double t) { return flying(1, t, 0.2 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng))); };
  std::size_t without = 0;
  {
    LeaderFusion untold(params());  // not told the noise (vio_position_noise 0)
    FusionReport q;
    for (int k = 0; k <= 4000; ++k) untold.on_state(noisy(0.005 * k), nullptr, q);
    without = count(q, "vio_reset");
  }
  EXPECT_GT(without, 3u) << "untold, the noise does trip the 1 m test (this is what the margin is for)";
  LeaderFusionParams p = params();
  p.vio_position_noise = {0.2, 0.2, 0.2};
  LeaderFusion told(p);
  for (int k = 0; k <= 4000; ++k) ASSERT_TRUE(told.on_state(noisy(0.005 * k), &filter, r));
  EXPECT_EQ(count(r, "vio_reset"), 0u) << "4000 noisy samples at 200 Hz";
  ASSERT_TRUE(told.on_state(flying(1, 20.01, Eigen::Vector3d(0, 0, 5)), &filter, r));
  EXPECT_EQ(count(r, "vio_reset"), 1u) << "a 5 m jump is a reset whatever the noise";
}

TEST_F(VioFaultTest, ResetDetectionCanBeSwitchedOff) {
  LeaderFusionParams p = params();
  p.vio_reset.jump_m = 0.0;
  LeaderFusion off(p);
  ASSERT_TRUE(off.on_state(flying(1, 0.0), &filter, r));
  ASSERT_TRUE(off.on_state(flying(1, 0.05, Eigen::Vector3d(10, 0, 0)), &filter, r));
  EXPECT_TRUE(r.drops.empty());
  EXPECT_EQ(off.poses().history(1)->size(), 2u);
}

TEST_F(VioFaultTest, ResetOnANonLeaderClearsItsHistoryOnly) {
  for (int k = 0; k <= 4; ++k) ASSERT_TRUE(sut.on_state(flying(1, 0.05 * k), nullptr, r));
  ASSERT_TRUE(sut.on_state(flying(1, 0.25, Eigen::Vector3d(0, 0, 3)), nullptr, r));
  EXPECT_EQ(count(r, "vio_reset"), 1u);
  EXPECT_EQ(sut.poses().history(1)->size(), 1u);
  EXPECT_FALSE(filter.has_drone(1));
}

TEST_F(VioFaultTest, DuplicateAndOutOfOrderStatesAreCountedAndDoNotPropagate) {
  fly_and_fuse();
  const Eigen::Matrix3d P2 = *filter.drift_covariance(2);
  // The same sample twice (a VIO driver re-sending), then one from the past.
  ASSERT_TRUE(sut.on_state(flying(2, 0.05 * 20), &filter, r));
  ASSERT_TRUE(sut.on_state(flying(2, 0.975), &filter, r));
  EXPECT_EQ(count(r, "state_out_of_order"), 2u);
  EXPECT_EQ(count(r, "vio_reset"), 0u);
  EXPECT_EQ(*filter.drift_covariance(2), P2);
  EXPECT_EQ(filter.counters().propagations_non_increasing_time, 2u);
}

// PX4's reset_counter (px4_bridge -> DroneState.vio_reset_count): a reported
// reset re-joins the drone even when its jump is far below vio_reset_jump_m.
TEST_F(VioFaultTest, ReportedResetReJoinsTheDroneEvenWithASmallJump) {
  fly_and_fuse();
  const Eigen::Vector3d d2 = *filter.drift(2);
  const Eigen::Vector3d jump(0.2, 0.1, 0.0);  // 0.22 m: the jump test alone would pass it as motion
  FusionState s = flying(2, 1.05, jump);
  s.vio_reset_count = 1;
  ASSERT_TRUE(sut.on_state(s, &filter, r));
  ASSERT_EQ(count(r, "vio_reset"), 1u);
  EXPECT_NE(r.drops[0].detail.find("reported by the drone: reset count 0 -> 1"), std::string::npos)
      << r.drops[0].detail;
  EXPECT_LT((*filter.drift(2) - (d2 + jump)).norm(), 1e-9);
  EXPECT_TRUE(filter.drift_covariance(2)->isApprox(4.0 * Eigen::Matrix3d::Identity()));
  EXPECT_EQ(filter.cross_covariance(1, 2)->norm(), 0.0);
  // The same count again is no new reset; a state from before it is refused.
  r = {};
  FusionState next = flying(2, 1.10, jump);
  next.vio_reset_count = 1;
  ASSERT_TRUE(sut.on_state(next, &filter, r));
  EXPECT_EQ(count(r, "vio_reset"), 0u);
  FusionState old = flying(2, 1.02);
  EXPECT_FALSE(sut.on_state(old, &filter, r));
  EXPECT_EQ(count(r, "pre_reset_state"), 1u);
}

TEST_F(VioFaultTest, SameJumpWithoutAReportedResetIsFusedAsMotion) {
  fly_and_fuse();
  const Eigen::Matrix3d P2 = *filter.drift_covariance(2);
  ASSERT_TRUE(sut.on_state(flying(2, 1.05, Eigen::Vector3d(0.2, 0.1, 0.0)), &filter, r));
  EXPECT_EQ(count(r, "vio_reset"), 0u);
  EXPECT_FALSE(filter.drift_covariance(2)->isApprox(4.0 * Eigen::Matrix3d::Identity()));
  EXPECT_GE(filter.drift_covariance(2)->trace(), P2.trace());
}

TEST(LeaderFusionParamsTest, TakesTheFusionFieldsOfAParameterStruct) {
  struct Other {
    PoseHistoryParams history;
    VioResetParams vio_reset;
    double detection_wait_s = 0.7;
    int max_pending_frames = 5;
    DriftFilterParams filter;
  } o;
  o.history.future_tolerance = 0.05;
  o.filter.vio_position_noise = {0.1, 0.2, 0.3};
  o.vio_reset.jump_m = 2.5;
  const LeaderFusionParams p = leader_fusion_params(o);
  EXPECT_EQ(p.vio_reset.jump_m, 2.5);
  EXPECT_EQ(p.detection_wait_s, 0.7);
  EXPECT_EQ(p.max_pending_frames, 5);
  EXPECT_EQ(p.history.future_tolerance, 0.05);
  EXPECT_EQ(p.vio_position_noise[2], 0.3) << "the filter's VIO noise, for the reset test";
}

}  // namespace
}  // namespace swarmsight::estimation
