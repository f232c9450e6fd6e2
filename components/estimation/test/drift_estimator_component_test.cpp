// The drift_estimator component in a real `swarmsight container` process: the
// test injects DroneStates and DetectionArrays over DDS and probes
// /swarm/drift and /swarm/filter_snapshot.
//
// The flight (testing::SyntheticFlight): three drones on straight lines at
// constant, different velocities, with a drift that grows linearly with the
// distance travelled (a VIO scale/heading error). On straight lines the VIO
// path is straight too, so the propagated variance and the interpolated
// image-time poses do not depend on which states a best-effort link happened
// to drop: a DriftFilter fed the same data in the test is an exact reference,
// step by step. (The distance low-pass is exact for a path linear between
// samples, so it is loss-independent on straight lines; its chords are
// not — where a chord closes depends on which sample arrived — so this test
// counts every sample's chord: distance_step 0, in the container and in the
// reference.)
//
// Synchronisation: before each detection frame the test waits until the
// component's published covariance shows it propagated through the last state
// (re-sending that state meanwhile; a duplicate is dropped as out of order),
// and after it until the published drift equals the reference's update.
#include <cmath>
#include <fstream>
#include <map>
#include <random>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/estimation/snapshot_msg.hpp"
#include "synthetic_flight.hpp"
// Angle brackets: this folder has its own test_support.hpp (the filter tests').
#include <test_support.hpp>

namespace swarmsight {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;
using estimation::DriftFilter;
using estimation::DriftFilterParams;
using estimation::DroneId;
using runtime::ProcessGroup;
using runtime::QosPreset;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DriftEstimate;
using swarmsight_msgs::msg::DroneState;
using swarmsight_msgs::msg::FilterSnapshot;
using Flight = testing::SyntheticFlight;
using Det = Flight::Detection;

constexpr uint32_t kLeaderId = 7;  // the container's drone (not one of the flying ones)
constexpr double kImageLag = 0.33; // [s] image time before the newest state when the frame is sent

/// Largest differences between a published estimate and the reference.
struct Diff {
  double drift = INFINITY, cov = INFINITY;
};
Diff compare(const DriftEstimate& m, const DriftFilter& ref) {
  Diff d;
  if (m.drifts().size() != ref.size()) return d;
  d.drift = d.cov = 0.0;
  for (const auto& dd : m.drifts()) {
    const auto x = ref.drift(dd.drone_id());
    const auto P = ref.drift_covariance(dd.drone_id());
    if (!x) return Diff{};
    d.drift = std::max(d.drift, (Eigen::Vector3d(dd.drift().x(), dd.drift().y(), dd.drift().z()) - *x).cwiseAbs().maxCoeff());
    for (int k = 0; k < 9; ++k) d.cov = std::max(d.cov, std::abs(dd.covariance()[k] - (*P)(k / 3, k % 3)));
  }
  return d;
}

class DriftEstimatorComponent : public ::testing::Test {
 protected:
  /// The container's filter parameters (see start_container).
  DriftFilterParams ref_params() const {
    DriftFilterParams p = flight_.filter_params();
    p.distance_step = 0.0;
    return p;
  }

  void SetUp() override {
    testing::unique_domain();
    dir_ = testing::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    group_.stop_all(3s);
    runtime::clean_stale_shm();
  }

  void start_container(const std::string& leader, const std::string& extra_params = "") {
    const std::string path = dir_ + "/estimator.yaml";
    std::ofstream(path) << "container: {leader: \"" << leader << "\", status_period_s: 0.2}\n"
                        << "components:\n  - component: drift_estimator\n"
                        << "    params: {q_distance: [0.004, 0.004, 0.001], q_time: [1.0e-5, 1.0e-5, 1.0e-6], "
                        << "distance_step: 0, drift_rate_hz: 50, snapshot_rate_hz: 5" << extra_params << "}\n";
    group_.spawn("estimator",
                 {testing::swarmsight_binary(), "container", "--drone-id", std::to_string(kLeaderId), "--config", path},
                 {}, log_path());
  }
  std::string log_path() const { return dir_ + "/estimator.log"; }
  std::string log() const { return testing::read_file(log_path()); }

  /// Waits until some drift estimate received after `from` matches the
  /// reference; while waiting re-sends `resend` (duplicates are harmless).
  ::testing::AssertionResult wait_match(testing::Probe<DriftEstimate>& probe, const DriftFilter& ref,
                                        const std::vector<DroneState>& resend, const char* what) {
    Diff best;
    int polls = 0;
    const bool ok = testing::wait_until(
        [&] {
          const auto v = probe.samples();
          for (size_t k = from_; k < v.size(); ++k) {
            const Diff d = compare(v[k], ref);
            if (d.drift <= 1e-6 && d.cov <= 1e-9) {
              from_ = k;
              return true;
            }
            if (d.drift + d.cov < best.drift + best.cov) best = d;
          }
          if (++polls % 5 == 0)
            for (const auto& s : resend) states_->publish(s);
          return false;
        },
        5s);
    if (ok) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << what << ": no drift estimate matched the reference (closest: drift "
                                         << best.drift << " m, covariance " << best.cov << " m^2)\n"
                                         << log();
  }

  /// Flies `steps` state steps; every 10th step one drone detects the other
  /// two (named, or anonymous in one frame). The reference filter gets the
  /// same data; each frame is checked against it.
  void fly(testing::Probe<DriftEstimate>& probe, DriftFilter& ref, int steps, bool anonymous) {
    std::mt19937 rng(7);
    uint64_t frame_seq = 0;
    for (int k = 0; k <= steps; ++k) {
      const double t = flight_.t0 + k * flight_.dt;
      std::vector<DroneState> step;
      for (int i = 0; i < Flight::kN; ++i) {
        step.push_back(flight_.state(i, t, static_cast<uint64_t>(k)));
        states_->publish(step.back());
        if (!ref.has_drone(static_cast<DroneId>(i))) ref.add_drone(static_cast<DroneId>(i));
        ref.propagate(static_cast<DroneId>(i), t, flight_.p_vio(i, t));
      }
      if (k == 0) {
        ASSERT_TRUE(wait_match(probe, ref, step, "first states"));
      }
      if (k == 0 || k % 10 != 0) continue;
      ASSERT_TRUE(wait_match(probe, ref, step, "propagation before a frame"));
      const int o = (k / 10) % Flight::kN;
      const double t_img = t - kImageLag;
      DetectionArray frame;
      frame.header().stamp(runtime::to_msg_time(t_img));
      frame.header().frame_id("drone_" + std::to_string(o) + "/base_link");
      frame.observer_id(static_cast<uint32_t>(o));
      frame.seq(++frame_seq);
      for (int j = 0; j < Flight::kN; ++j) {
        if (j == o) continue;
        const Det d = flight_.detection(o, j, t_img, rng);
        frame.detections().push_back(Flight::to_msg(d, anonymous ? -1 : j));
        ASSERT_EQ(ref.update(flight_.measurement(o, j, t_img, d)).outcome, estimation::UpdateOutcome::kOk);
      }
      detections_->publish(frame);
      ASSERT_TRUE(wait_match(probe, ref, step, "update of a frame")) << "frame at step " << k;
    }
  }

  /// The test's participant and its state/detection writers (fixture members,
  /// so the writers are deleted before the participant).
  testing::TestParticipant& make_ports() {
    tp_ = std::make_unique<testing::TestParticipant>();
    states_ = std::make_unique<testing::Injector<DroneState>>(*tp_, runtime::topics::kStates, QosPreset::kState);
    detections_ =
        std::make_unique<testing::Injector<DetectionArray>>(*tp_, runtime::topics::kDetections, QosPreset::kEvent);
    return *tp_;
  }

  /// Good states of drones 0 and 1 over 0.5 s (0.05 s apart), re-sent until
  /// both are in the filter. Returns the last ones sent (t0 + 10 dt).
  std::vector<DroneState> join_drones_0_and_1(testing::Probe<DriftEstimate>& drift) {
    std::vector<DroneState> last;
    for (int k = 0; k <= 10; ++k) {
      last.clear();
      for (int i = 0; i < 2; ++i) {
        last.push_back(flight_.state(i, flight_.t0 + k * flight_.dt, static_cast<uint64_t>(k)));
        states_->publish(last.back());
      }
    }
    EXPECT_TRUE(drift.wait_for(
        [&](const auto& v) {
          for (const auto& s : last) states_->publish(s);
          return !v.empty() && v.back().drifts().size() == 2;
        },
        5s))
        << log();
    return last;
  }

  /// The relative drifts of the reference converge to the true ones (3σ of
  /// the relative covariance), and are informative.
  void expect_relative_drifts_converged(const DriftFilter& ref, double t_end) {
    for (int i = 0; i < Flight::kN; ++i)
      for (int j = i + 1; j < Flight::kN; ++j) {
        const auto di = static_cast<DroneId>(i), dj = static_cast<DroneId>(j);
        const Eigen::Vector3d est = *ref.drift(dj) - *ref.drift(di);
        const Eigen::Vector3d tru = flight_.drift(j, t_end) - flight_.drift(i, t_end);
        const Eigen::Matrix3d C = *ref.relative_covariance(di, dj);
        for (int a = 0; a < 3; ++a)
          EXPECT_LE(std::abs(est[a] - tru[a]), 3.0 * std::sqrt(C(a, a)))
              << "pair " << i << "-" << j << " axis " << a << ": est " << est[a] << " true " << tru[a];
        // Informative: far below the relative drift it corrects (0.18-0.45 m here).
        EXPECT_LT(C.trace(), 0.02) << "pair " << i << "-" << j;
        EXPECT_GT(tru.norm(), 0.15) << "the flight must drift enough to be a test";
      }
  }

  std::string dir_;
  ProcessGroup group_;
  Flight flight_;
  std::unique_ptr<testing::TestParticipant> tp_;  // declared before the writers: outlives them
  std::unique_ptr<testing::Injector<DroneState>> states_;
  std::unique_ptr<testing::Injector<DetectionArray>> detections_;
  size_t from_ = 0;
};

TEST_F(DriftEstimatorComponent, NamedDetectionsConvergeAndEqualAReferenceFilterFedTheSameData) {
  start_container("on");
  auto& tp = make_ports();
  testing::Probe<DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  testing::Probe<FilterSnapshot> snapshots(tp, runtime::topics::kFilterSnapshot, QosPreset::kSnapshot);
  ASSERT_TRUE(testing::wait_until([&] { return states_->matched() > 0 && detections_->matched() > 0; }, 15s))
      << log();

  DriftFilter ref(ref_params());
  const int steps = 400;  // 20 s of flight, 40 frames of 2 detections
  fly(drift, ref, steps, /*anonymous=*/false);
  if (HasFatalFailure()) return;
  expect_relative_drifts_converged(ref, flight_.t0 + steps * flight_.dt);

  const auto v = drift.samples();
  for (size_t k = 1; k < v.size(); ++k) ASSERT_GT(v[k].seq(), v[k - 1].seq()) << "seq must increase";
  EXPECT_EQ(v.back().leader_id(), kLeaderId);
  EXPECT_EQ(v.back().leader_term(), 1u) << "leader: on activates with term 1";

  // The full state also goes out as a snapshot, equal to the reference's
  // (cross-covariances included) and with the counters.
  const auto want = ref.export_snapshot();
  ASSERT_TRUE(snapshots.wait_for(
      [&](const auto& s) {
        if (s.empty() || s.back().counters().empty()) return false;
        return s.back().counters()[0] == want.counters.updates_applied;
      },
      5s));
  const FilterSnapshot got = snapshots.samples().back();
  EXPECT_EQ(got.leader_id(), kLeaderId);
  EXPECT_EQ(got.drone_ids(), want.drone_ids);
  ASSERT_EQ(got.covariance_upper().size(), want.covariance_upper.size());
  for (size_t k = 0; k < want.covariance_upper.size(); ++k)
    EXPECT_NEAR(got.covariance_upper()[k], want.covariance_upper[k], 1e-9) << k;
  EXPECT_EQ(want.counters.updates_applied, 80u);
}

TEST_F(DriftEstimatorComponent, AnonymousDetectionsAreAssociatedToTheRightDrones) {
  start_container("on");
  auto& tp = make_ports();
  testing::Probe<DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  ASSERT_TRUE(testing::wait_until([&] { return states_->matched() > 0 && detections_->matched() > 0; }, 15s))
      << log();
  // The reference is told the true identities: the component, seeing only
  // anonymous detections, must reach the same numbers.
  DriftFilter ref(ref_params());
  const int steps = 300;
  testing::Probe<DetectionArray> associations(tp, runtime::topics::kAssociations, QosPreset::kEvent);
  fly(drift, ref, steps, /*anonymous=*/true);
  if (HasFatalFailure()) return;
  expect_relative_drifts_converged(ref, flight_.t0 + steps * flight_.dt);
  EXPECT_EQ(associations.samples().size(), 0u) << "publish_associations is off by default";
  group_.stop_all(3s);
  EXPECT_THAT(log(), ::testing::Not(HasSubstr("unassociated"))) << "every detection must find its drone";
  EXPECT_THAT(log(), HasSubstr("60 update(s) applied"));
}

// publish_associations (evaluation, issue 14): per fused anonymous frame the
// drone each detection went to, in the frame's order, for world_sim to score.
TEST_F(DriftEstimatorComponent, PublishesWhereEachAnonymousDetectionWentWhenAsked) {
  start_container("on", ", publish_associations: true");
  auto& tp = make_ports();
  testing::Probe<DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  testing::Probe<DetectionArray> associations(tp, runtime::topics::kAssociations, QosPreset::kEvent);
  ASSERT_TRUE(testing::wait_until([&] { return states_->matched() > 0 && detections_->matched() > 0; }, 15s)) << log();
  DriftFilter ref(ref_params());
  const int steps = 100;  // frames at steps 10, 20, ..., 100: observer (k / 10) % 3
  fly(drift, ref, steps, /*anonymous=*/true);
  if (HasFatalFailure()) return;
  const std::size_t frames = steps / 10;
  ASSERT_TRUE(associations.wait_for([&](const auto& v) { return v.size() >= frames; }, 5s)) << log();
  const auto v = associations.samples();
  ASSERT_EQ(v.size(), frames);
  for (std::size_t k = 0; k < frames; ++k) {
    const int step = static_cast<int>(10 * (k + 1));
    const uint32_t o = static_cast<uint32_t>((step / 10) % Flight::kN);
    EXPECT_EQ(v[k].seq(), k + 1);
    EXPECT_EQ(v[k].observer_id(), o);
    EXPECT_NEAR(runtime::from_msg_time(v[k].header().stamp()), flight_.t0 + step * flight_.dt - kImageLag, 1e-6)
        << "stamped at the image time";
    std::vector<int32_t> targets, truth;
    for (const auto& d : v[k].detections()) targets.push_back(d.target_id());
    for (int j = 0; j < Flight::kN; ++j)
      if (j != static_cast<int>(o)) truth.push_back(j);  // the frame's order (fly())
    EXPECT_EQ(targets, truth) << "frame " << k + 1;
  }
}

TEST_F(DriftEstimatorComponent, NotLeaderPublishesNothing) {
  // With a detection reader while inactive (standby_detections), so the
  // frames do reach it: it must still fuse and publish nothing. (By default
  // an inactive one has no detection reader at all: OnDemandSubscription.)
  start_container("off", ", standby_detections: true");
  auto& tp = make_ports();
  testing::Probe<DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  testing::Probe<FilterSnapshot> snapshots(tp, runtime::topics::kFilterSnapshot, QosPreset::kSnapshot);
  testing::Probe<swarmsight_msgs::msg::ComponentStatus> status(tp, runtime::topics::kStatus, QosPreset::kStatus);
  ASSERT_TRUE(testing::wait_until([&] { return states_->matched() > 0 && detections_->matched() > 0; }, 15s))
      << log();
  std::mt19937 rng(3);
  for (int k = 0; k <= 40; ++k) {
    const double t = flight_.t0 + k * flight_.dt;
    for (int i = 0; i < Flight::kN; ++i) states_->publish(flight_.state(i, t, static_cast<uint64_t>(k)));
    if (k % 10 == 0 && k > 0) {
      DetectionArray frame;
      frame.header().stamp(runtime::to_msg_time(t - kImageLag));
      frame.observer_id(0);
      frame.detections().push_back(Flight::to_msg(flight_.detection(0, 1, t - kImageLag, rng), 1));
      detections_->publish(frame);
    }
  }
  // The component is loaded and reports itself inactive; by then (>= 5
  // status periods, 50 drift periods) an active one would have published.
  int inactive_reports = 0;
  ASSERT_TRUE(status.wait_for(
      [&](const auto& v) {
        inactive_reports = 0;
        for (const auto& s : v)
          if (s.component_name() == "drift_estimator" && !s.active()) ++inactive_reports;
        return inactive_reports >= 5;
      },
      10s))
      << log();
  EXPECT_TRUE(drift.samples().empty());
  EXPECT_TRUE(snapshots.samples().empty());
}

// The pacer's size against the CDR the type support really writes
// (4 and 100 drones): the snapshots' bytes per second are paced by it.
TEST(SnapshotPayloadBytes, IsTheSerializedSizeWithinOnePercent) {
  for (const int n : {4, 100}) {
    DriftFilter f(estimation::DriftFilterParams{});
    for (int i = 0; i < n; ++i) {
      f.add_drone(static_cast<DroneId>(i));
      f.propagate(static_cast<DroneId>(i), 1.0, Eigen::Vector3d(i, 0, 0));
    }
    FilterSnapshot m;
    components::to_msg(f.export_snapshot(), m);
    m.header().frame_id("swarm");
    swarmsight::msgs::Traits<FilterSnapshot>::PubSubType type;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
    ASSERT_TRUE(type.serialize(&m, &payload));
    const double estimate = static_cast<double>(components::payload_bytes(m));
    EXPECT_NEAR(estimate, payload.length, 0.01 * payload.length) << n << " drones";
    if (n == 100) {
      EXPECT_GT(payload.length, 360000u) << "9n²/2 doubles of covariance";
    }
  }
}

TEST_F(DriftEstimatorComponent, ResumesFromAnInjectedSnapshotAndPropagatesFromItsLastOdometry) {
  // A previous leader's filter: 3 drones, 100 steps with frames.
  DriftFilter ref(ref_params());
  std::mt19937 rng(11);
  const int steps = 100;
  for (int k = 0; k <= steps; ++k) {
    const double t = flight_.t0 + k * flight_.dt;
    for (int i = 0; i < Flight::kN; ++i) {
      if (!ref.has_drone(static_cast<DroneId>(i))) ref.add_drone(static_cast<DroneId>(i));
      ref.propagate(static_cast<DroneId>(i), t, flight_.p_vio(i, t));
    }
    if (k > 0 && k % 10 == 0) {
      const int o = (k / 10) % Flight::kN;
      const int j = (o + 1) % Flight::kN;
      const Det d = flight_.detection(o, j, t - kImageLag, rng);
      ASSERT_EQ(ref.update(flight_.measurement(o, j, t - kImageLag, d)).outcome, estimation::UpdateOutcome::kOk);
    }
  }
  FilterSnapshot snap;
  components::to_msg(ref.export_snapshot(), snap);
  snap.leader_id(3);
  snap.leader_term(5);
  snap.seq(42);
  snap.header().stamp(runtime::to_msg_time(flight_.t0 + steps * flight_.dt));

  start_container("on");
  auto& tp = make_ports();
  testing::Injector<FilterSnapshot> snap_in(tp, runtime::topics::kFilterSnapshot, QosPreset::kSnapshot);
  testing::Probe<DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  ASSERT_TRUE(snap_in.publish(snap));  // transient local: delivered when the container matches
  ASSERT_TRUE(testing::wait_until([&] { return states_->matched() > 0 && detections_->matched() > 0; }, 15s))
      << log();

  // Before any new data: the published drift is the snapshot's.
  ASSERT_TRUE(wait_match(drift, ref, {}, "resume from the snapshot"));

  // The next states propagate from each drone's last odometry in the
  // snapshot (t and position of step `steps`), then a new frame updates.
  const int k = steps + 7;
  const double t = flight_.t0 + k * flight_.dt;
  std::vector<DroneState> step;
  for (int i = 0; i < Flight::kN; ++i) {
    step.push_back(flight_.state(i, t, static_cast<uint64_t>(k)));
    states_->publish(step.back());
    ref.propagate(static_cast<DroneId>(i), t, flight_.p_vio(i, t));
  }
  ASSERT_TRUE(wait_match(drift, ref, step, "propagation after the resume"));
  // The image time must lie inside the new history, which starts at t.
  const Det d = flight_.detection(2, 0, t, rng);
  DetectionArray frame;
  frame.header().stamp(runtime::to_msg_time(t));
  frame.observer_id(2);
  frame.detections().push_back(Flight::to_msg(d, 0));
  ASSERT_EQ(ref.update(flight_.measurement(2, 0, t, d)).outcome, estimation::UpdateOutcome::kOk);
  detections_->publish(frame);
  ASSERT_TRUE(wait_match(drift, ref, step, "update after the resume"));
  EXPECT_THAT(log(), HasSubstr("imported filter snapshot"));
  EXPECT_THAT(log(), HasSubstr("leader 3 term 5 seq 42: 3 drone(s)"));
}

TEST_F(DriftEstimatorComponent, BadStatesAndDetectionsAreDroppedAndCountedByReason) {
  start_container("on");
  auto& tp = make_ports();
  testing::Probe<DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  testing::Probe<swarmsight_msgs::msg::ComponentStatus> status(tp, runtime::topics::kStatus, QosPreset::kStatus);
  ASSERT_TRUE(testing::wait_until([&] { return states_->matched() > 0 && detections_->matched() > 0; }, 15s))
      << log();
  const std::vector<DroneState> last = join_drones_0_and_1(drift);
  ASSERT_FALSE(HasFailure());

  const double t_end = flight_.t0 + 10 * flight_.dt;
  DroneState nan_state = flight_.state(0, t_end + 0.05, 11);
  nan_state.pose().position().x(std::nan(""));
  DroneState zero_q = flight_.state(0, t_end + 0.06, 12);
  zero_q.pose().orientation().w(0.0);
  zero_q.pose().orientation().z(0.0);
  DroneState stale = flight_.state(0, flight_.t0 - 5.0, 13);
  for (const auto& s : {nan_state, zero_q, stale, last[0]}) states_->publish(s);  // last[0]: a duplicate

  std::mt19937 rng(5);
  // The last good states were re-sent until they arrived; earlier ones may
  // have been lost before the best-effort reader matched.
  const double t_img = t_end;
  auto frame = [&](double t, int observer, std::vector<swarmsight_msgs::msg::Detection> dets) {
    DetectionArray f;
    f.header().stamp(runtime::to_msg_time(t));
    f.observer_id(static_cast<uint32_t>(observer));
    f.detections(std::move(dets));
    detections_->publish(f);
  };
  const Det good = flight_.detection(0, 1, t_img, rng);
  Det nan_det = good;
  nan_det.z.x() = std::nan("");
  Det outlier = good;
  outlier.z += Eigen::Vector3d(3.0, -3.0, 1.0);
  frame(t_img, 0,
        {Flight::to_msg(nan_det, 1), Flight::to_msg(good, 0), Flight::to_msg(good, 9), Flight::to_msg(good, -5),
         Flight::to_msg(outlier, 1)});
  frame(flight_.t0 - 5.0, 0, {Flight::to_msg(good, 1)});  // before the kept history
  frame(t_end + 10.0, 0, {Flight::to_msg(good, 1)});      // after the newest state, even after waiting
  frame(t_img, 0, {Flight::to_msg(outlier, -1)});         // anonymous, near no drone
  frame(t_img, 5, {Flight::to_msg(good, 1)});             // observer never sent a state

  const std::vector<std::string> reasons = {
      "invalid_state", "stale_state", "state_out_of_order", "invalid",         "same_drone", "unknown_drone", "gate",
      "too_old",       "too_new",     "unassociated",       "unknown_observer"};
  std::map<std::string, uint64_t> got;
  const bool all = status.wait_for(
      [&](const auto& v) {
        got.clear();
        for (const auto& s : v)
          if (s.component_name() == "drift_estimator")
            for (size_t k = 0; k < s.counter_names().size(); ++k) got[s.counter_names()[k]] = s.counter_values()[k];
        for (const auto& r : reasons)
          if (!got.count("drop." + r)) return false;
        return true;
      },
      10s);
  std::string seen;
  for (const auto& [k, v] : got) seen += k + "=" + std::to_string(v) + " ";
  ASSERT_TRUE(all) << "counters seen: " << seen << "\n" << log();
  EXPECT_EQ(got["drop.invalid_state"], 2u);
  EXPECT_EQ(got["drop.invalid"], 2u) << "NaN position and target id -5";
  EXPECT_EQ(got["drop.unknown_drone"], 1u) << "target 9";
  EXPECT_EQ(got["drop.unknown_observer"], 1u) << "observer 5 never sent a state: not queued at all";
  EXPECT_EQ(got["updates_applied"], 0u) << "no bad input may reach the filter";
  group_.stop_all(3s);
  EXPECT_EQ(group_.children()[0].exit_code, 0) << log();
  EXPECT_EQ(group_.children()[0].term_signal, 0) << "must not crash";
}

// Issue 17 item 5 over DDS: a VIO reset of drone 1 (its VIO jumps 5 m, as
// when VINS re-initialises) is counted on /swarm/status and the drone re-joins
// the leader's filter with the wide prior, its correlations cut; drone 0 keeps
// its estimate (docs/reliability.md).
TEST_F(DriftEstimatorComponent, VioResetIsCountedAndTheDroneReJoinsWithAWidePrior) {
  start_container("on");
  auto& tp = make_ports();
  testing::Probe<DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  testing::Probe<swarmsight_msgs::msg::ComponentStatus> status(tp, runtime::topics::kStatus, QosPreset::kStatus);
  ASSERT_TRUE(testing::wait_until([&] { return states_->matched() > 0 && detections_->matched() > 0; }, 15s))
      << log();
  const std::vector<DroneState> last = join_drones_0_and_1(drift);
  ASSERT_FALSE(HasFailure());

  // Drone 1's VIO jumps by 5 m (x 3, y -4) after t_end; its states go on from there.
  const double t_end = flight_.t0 + 10 * flight_.dt;
  auto jumped = [&](int k) {
    DroneState s = flight_.state(1, t_end + k * flight_.dt, static_cast<uint64_t>(10 + k));
    s.pose().position().x(s.pose().position().x() + 3.0);
    s.pose().position().y(s.pose().position().y() - 4.0);
    return s;
  };
  auto variance_of = [](const DriftEstimate& m, uint32_t id) {
    for (const auto& d : m.drifts())
      if (d.drone_id() == id) return d.covariance()[0];
    return -1.0;
  };
  int k = 1;
  ASSERT_TRUE(drift.wait_for(
      [&](const auto& v) {
        // Re-sent with advancing stamps until one arrives (best effort).
        states_->publish(flight_.state(0, t_end + k * flight_.dt, static_cast<uint64_t>(10 + k)));
        states_->publish(jumped(k));
        ++k;
        return !v.empty() && variance_of(v.back(), 1) > 3.9;
      },
      5s))
      << log();
  const DriftEstimate m = drift.samples().back();
  EXPECT_LT(variance_of(m, 1), 4.1) << "the reset prior (vio_reset_variance 4 m^2) plus little random walk";
  EXPECT_LT(variance_of(m, 0), 0.1) << "drone 0 keeps its estimate";
  for (const auto& d : m.drifts())
    if (d.drone_id() == 1) {
      // Drift = p_vio - p_true moved with the jump (within the random walk of one state).
      EXPECT_NEAR(d.drift().x(), 3.0, 0.05);
      EXPECT_NEAR(d.drift().y(), -4.0, 0.05);
    }
  uint64_t resets = 0;
  ASSERT_TRUE(status.wait_for(
      [&](const auto& v) {
        for (const auto& s : v)
          if (s.component_name() == "drift_estimator")
            for (size_t c = 0; c < s.counter_names().size(); ++c)
              if (s.counter_names()[c] == "drop.vio_reset") resets = s.counter_values()[c];
        return resets > 0;
      },
      5s))
      << log();
  EXPECT_EQ(resets, 1u) << "one reset, not one per state after it";
  EXPECT_NE(log().find("VIO reset"), std::string::npos) << log();
}

}  // namespace
}  // namespace swarmsight
