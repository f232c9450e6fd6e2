// `swarmsight bag replay` on hand-made bags: the replayed filter equals a
// reference DriftFilter fed the same data, late states are waited for,
// recorded /swarm/drift is compared, bad input is counted or named.
#include "swarmsight/bag/bag_replay.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "swarmsight/bag/bag.hpp"
#include "swarmsight/bag/cdr.hpp"
#include "swarmsight/common/params.hpp"
#include "synthetic_flight.hpp"

namespace swarmsight::bag {
namespace {

namespace fs = std::filesystem;
using Flight = swarmsight::testing::SyntheticFlight;
using ::testing::HasSubstr;

std::string fresh_dir(const std::string& tag) {
  const fs::path p = fs::temp_directory_path() / ("swarmsight_bag_replay_test_" + std::to_string(getpid()) + "_" + tag);
  fs::remove_all(p);
  return p.string();
}

swarmsight_msgs::msg::DriftEstimate estimate_of(const estimation::DriftFilter& f, double offset = 0.0) {
  swarmsight_msgs::msg::DriftEstimate m;
  m.leader_id(7);
  for (auto id : f.drone_ids()) {
    swarmsight_msgs::msg::DroneDrift d;
    d.drone_id(id);
    const Eigen::Vector3d x = *f.drift(id);
    d.drift().x(x.x() + offset);
    d.drift().y(x.y());
    d.drift().z(x.z());
    m.drifts().push_back(d);
  }
  return m;
}

/// A bag of a flight: states at 20 Hz, a frame every 10 steps with image time
/// `image_lag` before the newest state (negative: newer than every state so
/// far, so it must wait for the next states), the leader's drift (plus
/// `drift_offset` on x) after each frame is applied.
struct BagOfFlight {
  std::string dir;
  estimation::DriftFilter ref;
  int frames = 0;
};
BagOfFlight make_bag(const std::string& tag, int steps, bool anonymous, double image_lag, double drift_offset = 0.0) {
  const Flight f;
  BagOfFlight out{fresh_dir(tag), estimation::DriftFilter(f.filter_params()), 0};
  BagWriter w(out.dir);
  const int states = w.add_topic({"/swarm/states", "swarmsight_msgs/msg/DroneState", "cdr", ""});
  const int dets = w.add_topic({"/swarm/detections", "swarmsight_msgs/msg/DetectionArray", "cdr", ""});
  const int drift = w.add_topic({"/swarm/drift", "swarmsight_msgs/msg/DriftEstimate", "cdr", ""});
  std::mt19937 rng(11);
  int64_t recv = 1700000000000000000LL;  // receive times 1 ms apart, in bag order
  auto put = [&](int topic, const std::vector<uint8_t>& b) { w.write(topic, recv += 1000000, b.data(), b.size()); };
  // The reference applies a frame with the true identities (the frame's
  // detections are the other drones in id order) at the VIO poses of the image time.
  auto apply = [&](int o, double t_img, const swarmsight_msgs::msg::DetectionArray& frame) {
    int j = 0;
    for (const auto& d : frame.detections()) {
      if (j == o) ++j;
      estimation::RelativeMeasurement m;
      m.observer = static_cast<estimation::DroneId>(o);
      m.target = static_cast<estimation::DroneId>(j);
      m.p_WO_vio = f.p_vio(o, t_img);
      m.q_WO_vio = f.q(o);
      m.p_WT_vio = f.p_vio(j, t_img);
      m.p_OT_O = Eigen::Vector3d(d.position_body().x(), d.position_body().y(), d.position_body().z());
      for (int c = 0; c < 9; ++c) m.N_O(c / 3, c % 3) = d.covariance()[c];
      EXPECT_EQ(out.ref.update(m).outcome, estimation::UpdateOutcome::kOk);
      ++j;
    }
    put(drift, encode_cdr(estimate_of(out.ref, drift_offset)));
    ++out.frames;
  };
  struct Waiting {
    int o;
    double t_img;
    swarmsight_msgs::msg::DetectionArray frame;
  };
  std::optional<Waiting> waiting;
  for (int k = 0; k <= steps; ++k) {
    const double t = f.t0 + k * f.dt;
    for (int i = 0; i < Flight::kN; ++i) {
      const auto id = static_cast<estimation::DroneId>(i);
      put(states, encode_cdr(f.state(i, t, static_cast<uint64_t>(k))));
      if (!out.ref.has_drone(id)) out.ref.add_drone(id);
      out.ref.propagate(id, t, f.p_vio(i, t));
    }
    if (waiting) {  // its bracketing states are in now
      apply(waiting->o, waiting->t_img, waiting->frame);
      waiting.reset();
    }
    if (k == 0 || k % 10 != 0 || k == steps) continue;
    const int o = (k / 10) % Flight::kN;
    const double t_img = t - image_lag;
    const auto frame = f.frame(o, t_img, static_cast<uint64_t>(k), anonymous, rng);
    put(dets, encode_cdr(frame));
    if (image_lag < 0.0)
      waiting = Waiting{o, t_img, frame};
    else
      apply(o, t_img, frame);
  }
  w.close();
  return out;
}

double max_diff(const BagReplayResult& r, const estimation::DriftFilter& ref) {
  double d = 0.0;
  for (auto id : ref.drone_ids()) d = std::max(d, (r.drift.at(id) - *ref.drift(id)).cwiseAbs().maxCoeff());
  return d;
}

BagReplayParams params_of(const Flight& f) {
  BagReplayParams p;
  p.filter = f.filter_params();
  return p;
}

TEST(BagReplay, NamedDetectionsGiveTheReferenceFilterAndMatchTheRecordedDrift) {
  auto b = make_bag("named", 200, false, 0.33);
  const auto r = replay_bag(BagReader(b.dir), params_of(Flight{}));
  EXPECT_EQ(r.states, 3u * 201u);
  EXPECT_EQ(r.detection_frames, static_cast<uint64_t>(b.frames));
  EXPECT_EQ(r.updates_applied, 2u * b.frames);
  EXPECT_TRUE(r.drops.empty()) << r.to_json().dump();
  EXPECT_LT(max_diff(r, b.ref), 1e-9);
  for (auto id : b.ref.drone_ids())
    EXPECT_LT((r.drift_covariance.at(id) - *b.ref.drift_covariance(id)).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_TRUE(r.comparison);
  EXPECT_EQ(r.comparison->recorded_estimates, static_cast<uint64_t>(b.frames));
  EXPECT_LT(r.comparison->final_max_abs_diff, 1e-9);
  EXPECT_LT(r.comparison->max_abs_diff, 1e-9);
  EXPECT_GT(b.ref.drift(2)->norm(), 0.01) << "the flight must move the estimate to be a test";
}

TEST(BagReplay, AnonymousDetectionsAreAssociatedLikeTheComponent) {
  auto b = make_bag("anonymous", 200, true, 0.33);
  const auto r = replay_bag(BagReader(b.dir), params_of(Flight{}));
  EXPECT_EQ(r.updates_applied, 2u * b.frames);
  EXPECT_EQ(r.drops.count("unassociated"), 0u);
  EXPECT_LT(max_diff(r, b.ref), 1e-9);
}

TEST(BagReplay, AFrameNewerThanTheStatesWaitsForTheStatesThatBracketIt) {
  auto b = make_bag("late_states", 200, false, -0.03);  // image 30 ms after the newest state (> 20 ms tolerance)
  const auto r = replay_bag(BagReader(b.dir), params_of(Flight{}));
  EXPECT_EQ(r.updates_applied, 2u * b.frames) << r.to_json().dump();
  EXPECT_EQ(r.drops.count("too_new"), 0u);
  EXPECT_LT(max_diff(r, b.ref), 1e-9);
  ASSERT_TRUE(r.comparison);
  EXPECT_LT(r.comparison->final_max_abs_diff, 1e-9);
}

TEST(BagReplay, ADifferentRecordedDriftIsReportedAsTheDifference) {
  auto b = make_bag("offset", 100, false, 0.33, /*drift_offset=*/0.1);
  const auto r = replay_bag(BagReader(b.dir), params_of(Flight{}));
  ASSERT_TRUE(r.comparison);
  EXPECT_NEAR(r.comparison->final_max_abs_diff, 0.1, 1e-9);
  EXPECT_NEAR(r.comparison->max_abs_diff, 0.1, 1e-9);
}

TEST(BagReplay, UndecodableMessagesAreCountedAndABagWithoutStatesIsAnError) {
  const std::string dir = fresh_dir("garbage");
  {
    BagWriter w(dir);
    const int s = w.add_topic({"/swarm/states", "swarmsight_msgs/msg/DroneState", "cdr", ""});
    const uint8_t junk[] = {0, 1, 0, 0, 7};
    w.write(s, 1, junk, sizeof junk);
    const auto good = encode_cdr(Flight{}.state(0, 1000.0, 0));
    w.write(s, 2, good.data(), good.size());
  }
  const auto r = replay_bag(BagReader(dir), BagReplayParams{});
  EXPECT_EQ(r.undecodable, 1u);
  EXPECT_EQ(r.states, 1u);
  EXPECT_EQ(r.drones, std::vector<uint32_t>{0});

  const std::string empty = fresh_dir("nostates");
  {
    BagWriter w(empty);
    w.add_topic({"/swarm/drift", "swarmsight_msgs/msg/DriftEstimate", "cdr", ""});
  }
  EXPECT_THAT([&] { replay_bag(BagReader(empty), BagReplayParams{}); },
              ::testing::ThrowsMessage<BagError>(HasSubstr("no /swarm/states")));
}

TEST(BagReplay, ParamsComeFromAContainerConfigOrAPlainMap) {
  const std::string dir = fresh_dir("params");
  fs::create_directories(dir);
  std::ofstream(dir + "/c.yaml") << "container: {leader: on}\ncomponents:\n  - component: state_publisher\n"
                                    "  - component: drift_estimator\n    params: {q_distance: [0.1, 0.2, 0.3], "
                                    "detection_wait_s: 0.5, drift_rate_hz: 20}\n";
  const auto p = load_replay_params(dir + "/c.yaml");
  EXPECT_DOUBLE_EQ(p.filter.q_distance[1], 0.2);
  EXPECT_DOUBLE_EQ(p.detection_wait_s, 0.5);
  std::ofstream(dir + "/m.yaml") << "{future_tolerance: 0.05}\n";
  EXPECT_DOUBLE_EQ(load_replay_params(dir + "/m.yaml").history.future_tolerance, 0.05);
  std::ofstream(dir + "/bad.yaml") << "{q_distanse: [1, 1, 1]}\n";
  EXPECT_THAT([&] { load_replay_params(dir + "/bad.yaml"); },
              ::testing::ThrowsMessage<params::ParamError>(HasSubstr("unknown parameter 'q_distanse'")));
  std::ofstream(dir + "/none.yaml") << "components:\n  - component: state_publisher\n";
  EXPECT_THAT([&] { load_replay_params(dir + "/none.yaml"); },
              ::testing::ThrowsMessage<params::ParamError>(HasSubstr("without a drift_estimator")));
}

}  // namespace
}  // namespace swarmsight::bag
