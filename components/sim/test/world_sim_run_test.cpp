// The world_sim flight without DDS: sim::WorldSimRun driven by a synthetic
// wall clock, its outputs recorded by a fake.
#include "swarmsight/sim/world_sim_run.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

namespace ss = swarmsight::sim;

namespace {

/// Records what the run sends; readers are "missing" until ready = true.
class FakeOutputs : public ss::WorldSimOutputs {
 public:
  bool ready = false;
  std::vector<double> clock_stamps;
  std::vector<std::pair<ss::VioSample, double>> vio_sent;
  std::size_t truths = 0, detection_frames = 0, paths = 0, clouds = 0;
  struct Frame {
    uint32_t observer = 0;
    double stamp = 0.0, sent_at = 0.0;  ///< [s] the frame's stamp, the clock when it was sent
    uint64_t seq = 0;
    std::vector<ss::SimDetection> z;
    bool anonymous = false;
  };
  std::vector<Frame> frames;
  struct Cloud {
    std::size_t drone = 0;
    double stamp = 0.0;
    std::vector<Eigen::Vector3d> points;
  };
  std::vector<Cloud> cloud_sent;

  void clock(double t) override { clock_stamps.push_back(t); }
  void vio(const ss::VioSample& v, double stamp) override { vio_sent.emplace_back(v, stamp); }
  void truth(uint32_t, const ss::DroneTruth&, double, uint64_t, double) override { ++truths; }
  void detections(uint32_t observer, double stamp, uint64_t seq, const std::vector<ss::SimDetection>& z,
                  bool anonymous) override {
    ++detection_frames;
    frames.push_back({observer, stamp, clock_stamps.empty() ? 0.0 : clock_stamps.back(), seq, z, anonymous});
  }
  void path(std::size_t, const std::vector<ss::TrajectorySample>&, const Eigen::Vector3d&, double, double) override {
    ++paths;
  }
  void cloud(std::size_t i, const std::vector<Eigen::Vector3d>& points, double stamp) override {
    ++clouds;
    cloud_sent.push_back({i, stamp, points});
  }
  bool has_cloud(std::size_t) const override { return true; }
  std::string missing_readers() const override { return ready ? "" : "no VIO reader of drone 0; "; }
};

ss::WorldSimParams pair_params(const std::string& mode) {
  ss::WorldSimParams p;
  p.scenario = std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/test_pair_short.yaml";
  p.mode = mode;
  p.wait_for_swarm = false;  // no drone containers here: fly once the (fake) readers are there
  p.speed = 4.0;
  p.progress_period_s = 0.0;
  return p;
}

std::shared_ptr<spdlog::logger> quiet() {
  return std::make_shared<spdlog::logger>("world_sim_run_test", std::make_shared<spdlog::sinks::null_sink_mt>());
}

struct Flight {
  explicit Flight(const ss::WorldSimParams& p) : run(p, ss::load_world_scenario(p, "test"), out, quiet()) {}
  /// Ticks every 5 ms of wall time until `done`, for at most `max_s` [s] of wall time.
  template <class Done>
  void tick_until(Done done, double max_s = 60.0) {
    for (const double end = wall + max_s; wall < end && !done(); wall += 0.005) run.tick(wall);
  }
  FakeOutputs out;
  ss::WorldSimRun run;
  double wall = 100.0;  // any steady-clock origin
};

}  // namespace

TEST(WorldSimRun, WaitsForTheReadersThenFliesDrainsAndReports) {
  ss::WorldSimParams p = pair_params("passive");
  p.fidelity = "ideal";  // an (often empty) frame per drone at every camera tick
  Flight f(p);
  f.tick_until([] { return false; }, 1.0);  // 1 s of wall time without readers
  EXPECT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kWaiting);
  ASSERT_FALSE(f.out.clock_stamps.empty());
  EXPECT_EQ(f.out.clock_stamps.back(), 0.0) << "the clock stays at 0 until the readers are there";
  EXPECT_TRUE(f.out.vio_sent.empty());

  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kDone; });
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDone);
  // The clock never runs backwards, and runs on for the drain after the 3 s flight.
  for (std::size_t k = 1; k < f.out.clock_stamps.size(); ++k)
    ASSERT_GE(f.out.clock_stamps[k], f.out.clock_stamps[k - 1]) << "clock sample " << k;
  const nlohmann::json& r = f.run.result();
  ASSERT_TRUE(r.contains("extra") && r["extra"].contains("world_sim")) << r.dump();
  const nlohmann::json& ws = r["extra"]["world_sim"];
  EXPECT_EQ(r["mode"], "passive");
  const double sim_time = ws["sim_time_s"].get<double>();
  EXPECT_NEAR(sim_time, 3.0, 0.01);
  EXPECT_NEAR(f.out.clock_stamps.back(), ws["preflight_clock_s"].get<double>() + sim_time + 1.5, 0.01);
  EXPECT_EQ(r["summary"]["samples"], 31) << "metrics at 10 Hz over 3 s";
  // 200 Hz VIO for both drones over the flight (plus pre-flight samples); 15 Hz detection frames per drone.
  EXPECT_GE(f.out.vio_sent.size(), 2u * 200u * 3u);
  EXPECT_NEAR(static_cast<double>(f.out.detection_frames), 2.0 * 15.0 * 3.0, 4.0);
  EXPECT_EQ(f.out.paths, 0u) << "paths and clouds are for the active mode";
  EXPECT_GT(f.out.truths, 0u);
}

// The report's tallies come from /swarm/status; a container with a status
// heartbeat sends them late, so the drain waits (boundedly) for a status of
// the leader's drift_estimator stamped after it.
TEST(WorldSimRun, TheDrainWaitsForTheLeadersStatusAfterTheFlight) {
  ss::WorldSimParams p = pair_params("passive");
  Flight f(p);
  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kFlying; });
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kFlying);
  auto status = [&](uint64_t applied) {
    ss::StatusRecord r{0, "drift_estimator", true, {{"updates_applied", applied}}, f.out.clock_stamps.back()};
    f.run.on_component_status(r);
  };
  status(10);
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kDraining; });
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDraining);
  const double drain_end = f.out.clock_stamps.back() + p.drain_s;
  // Past drain_s without a new status: still draining, the clock runs on.
  f.tick_until([&] { return f.out.clock_stamps.back() > drain_end + 2.0; });
  EXPECT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDraining);
  status(42);  // stamped after the drain: the tally is final
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kDone; }, 1.0);
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDone);
  EXPECT_EQ(f.run.result()["detections_used"], 42) << f.run.result().dump();
}

TEST(WorldSimRun, TheTallyWaitIsBounded) {
  ss::WorldSimParams p = pair_params("passive");
  p.tally_wait_s = 2.0;
  Flight f(p);
  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kFlying; });
  // A leader's status before the flight; none after it (its container died).
  f.run.on_component_status({1, "drift_estimator", true, {{"updates_applied", 5}}, f.out.clock_stamps.back()});
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kDone; });
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDone);
  const double t_end = f.run.result()["extra"]["world_sim"]["preflight_clock_s"].get<double>() +
                       f.run.result()["extra"]["world_sim"]["sim_time_s"].get<double>();
  EXPECT_NEAR(f.out.clock_stamps.back(), t_end + p.drain_s + p.tally_wait_s, 0.05);
  EXPECT_EQ(f.run.result()["detections_used"], 5);
}

TEST(WorldSimRun, CorrectedOdometryMatchesTheVioSampleItCorrects) {
  Flight f(pair_params("passive"));
  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kFlying && f.out.vio_sent.size() > 50; });
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kFlying);
  const auto [v, stamp] = f.out.vio_sent.back();
  const Eigen::Vector3d drift(0.3, -0.2, 0.1);
  EXPECT_TRUE(f.run.on_corrected(v.drone, stamp, v.p_W - drift).ok());
  EXPECT_EQ(f.run.counters().corrections, 1u);
  // The stamp as the wire carries it back (whole ns) still matches.
  EXPECT_TRUE(f.run.on_corrected(v.drone, std::floor(stamp * 1e9) * 1e-9, v.p_W).ok());
  EXPECT_STREQ(f.run.on_corrected(v.drone, stamp + 1e-3, v.p_W).reason(), "correction_unmatched");
  EXPECT_STREQ(f.run.on_corrected(v.drone, stamp - 10.0, v.p_W).reason(), "correction_unmatched");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_STREQ(f.run.on_corrected(v.drone, stamp, Eigen::Vector3d(nan, 0, 0)).reason(), "bad_odometry");
  EXPECT_STREQ(f.run.on_corrected(7, stamp, v.p_W).reason(), "unknown_drone");
  EXPECT_STREQ(f.run.on_corrected(v.drone, stamp, Eigen::Vector3d(1e300, 0, 0)).reason(), "bad_odometry")
      << "finite but absurd";
  EXPECT_EQ(f.run.counters().corrections, 2u);
}

TEST(WorldSimRun, RefusesBadYawCommandsAndCountsGoodOnes) {
  Flight f(pair_params("active"));
  EXPECT_TRUE(f.run.on_yaw(0, 0.5, 1).ok()) << "before the flight: ignored, not an error";
  EXPECT_EQ(f.run.counters().yaw_commands, 0u);
  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kFlying; });
  EXPECT_STREQ(f.run.on_yaw(0, std::numeric_limits<double>::infinity(), 1).reason(), "bad_yaw_command");
  EXPECT_STREQ(f.run.on_yaw(-1, 0.5, 1).reason(), "unknown_drone");
  EXPECT_TRUE(f.run.on_yaw(1, 0.5, 3).ok());
  EXPECT_TRUE(f.run.on_yaw(1, 0.0, 0).ok());
  EXPECT_EQ(f.run.counters().yaw_commands, 2u);
  f.tick_until([&] { return f.out.paths > 0 && f.out.clouds > 0; }, 2.0);
  EXPECT_GT(f.out.paths, 0u) << "active mode sends planned paths";
  EXPECT_GT(f.out.clouds, 0u) << "and obstacle clouds";
}

TEST(WorldSimRun, ASwarmThatNeverComesUpEndsWithAnErrorResult) {
  ss::WorldSimParams p = pair_params("passive");
  p.start_timeout_s = 2.0;
  Flight f(p);
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kDone; }, 5.0);
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDone);
  ASSERT_TRUE(f.run.result().contains("error")) << f.run.result().dump();
  EXPECT_NE(f.run.result()["error"].get<std::string>().find("no VIO reader of drone 0"), std::string::npos)
      << "the error says what was missing";
}

TEST(WorldSimRun, TaskStatusesBeforeTheFlightAreNotCounted) {
  Flight f(pair_params("active"));
  EXPECT_TRUE(f.run.on_task_status(0, 1, 1, 200, 0).ok()) << "pre-flight: ignored";
  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kFlying; });
  f.run.on_task(0, 1, 5);
  EXPECT_STREQ(f.run.on_task_status(0, 1, 5, 200, 0).reason(), "bad_task_status");
}

// ---- fidelity ---------------------------------------------------------------------

namespace {
double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}
}  // namespace

TEST(WorldSimRun, IdealFramesCarryTheTrueIdsAndGoOutAtOnce) {
  ss::WorldSimParams p = pair_params("omni");  // omni: the pair (2 m abreast) sees each other
  p.fidelity = "ideal";
  Flight f(p);
  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kDone; });
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDone);
  std::size_t seen = 0;
  for (const auto& fr : f.out.frames) {
    EXPECT_FALSE(fr.anonymous);
    EXPECT_DOUBLE_EQ(fr.sent_at, fr.stamp) << "no latency in the ideal model";
    for (const auto& d : fr.z) {
      EXPECT_EQ(d.truth_id, 1 - static_cast<int>(fr.observer));
      EXPECT_TRUE(d.N_O.isApprox(0.04 * Eigen::Matrix3d::Identity())) << "sigma 0.2 m per axis";
      ++seen;
    }
  }
  EXPECT_GT(seen, 60u) << "omni at 2 m: nearly every frame of the 3 s sees the other drone";
  EXPECT_EQ(f.run.result()["extra"]["fidelity"], "ideal");
}

// Realistic: the frames of sim::RealisticDetector, ANONYMOUS (the leader
// associates), sent the detector's latency after the image but stamped at the
// image time, with the detector's nominal covariance.
TEST(WorldSimRun, RealisticFramesAreAnonymousLateAndStampedAtTheImageTime) {
  ss::WorldSimParams p = pair_params("omni");
  Flight f(p);
  const ss::Scenario& sc = f.run.scenario();
  ASSERT_FALSE(sc.header.ideal()) << "realistic is the default fidelity";
  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kDone; });
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDone);
  const double t0 = f.run.result()["extra"]["world_sim"]["preflight_clock_s"].get<double>();
  const double frame = 1.0 / sc.detection.rate_hz, tick = f.run.world().tick_period();
  const ss::RealisticDetector nominal(sc.detection, sc.realism, 1);  // covariance is a pure function
  ASSERT_GT(f.out.frames.size(), 60u);
  double sum_delay = 0.0, max_delay = 0.0;
  std::size_t true_hits = 0, reordered = 0;
  for (std::size_t k = 0; k < f.out.frames.size(); ++k) {
    const auto& fr = f.out.frames[k];
    EXPECT_TRUE(fr.anonymous) << "frame " << k << ": realistic frames carry no target id";
    ASSERT_FALSE(fr.z.empty()) << "empty frames are not sent (as closed_loop)";
    // The stamp is the image time: on the camera's 15 Hz schedule (within one world tick) ...
    const double img = fr.stamp - t0;
    const double phase = img - std::floor(img / frame + 1e-9) * frame;
    EXPECT_LT(phase, tick + 1e-6) << "frame " << k << " stamped " << img << " s: not an image time";
    // ... and the frame went out later, by the latency.
    const double delay = fr.sent_at - fr.stamp;
    EXPECT_GE(delay, -1e-9) << "frame " << k;
    sum_delay += delay;
    max_delay = std::max(max_delay, delay);
    if (k > 0 && fr.seq < f.out.frames[k - 1].seq) ++reordered;
    for (const auto& d : fr.z) {
      EXPECT_TRUE(d.N_O.isApprox(nominal.nominal_covariance(d.p_OT_O), 1e-12)) << "the detector's nominal covariance";
      if (d.truth_id == 1 - static_cast<int>(fr.observer)) ++true_hits;
    }
  }
  const double mean_delay = sum_delay / static_cast<double>(f.out.frames.size());
  // delay_mean 0.08 s, jitter 0.03 s; the frame goes out at the first world tick after its latency.
  EXPECT_NEAR(mean_delay, sc.realism.delay_mean + 0.5 * tick, 0.015) << "mean latency";
  EXPECT_GT(max_delay, sc.realism.delay_mean + sc.realism.delay_jitter) << "jittered";
  EXPECT_GT(true_hits, 50u);
  const nlohmann::json& extra = f.run.result()["extra"];
  EXPECT_EQ(extra["fidelity"], "realistic");
  EXPECT_EQ(extra["detector"]["detected"].get<int64_t>() + extra["detector"]["false_positives"].get<int64_t>(),
            static_cast<int64_t>(f.run.counters().detections_published))
      << "every detection made was sent (the drain carries the last frames' latency)";
  (void)reordered;  // frames may overtake each other (jitter > frame spacing / 2 is rare at 0.03 s)
  EXPECT_FALSE(extra["association"]["scored"].get<bool>()) << "score_associations is off by default";
}

// Issue 14 in launch: the leader's association of each frame (what
// /swarm/associations carries) is scored against the truth the frame was
// drawn from, as simulate scores LeaderFusion's in process.
TEST(WorldSimRun, LeadersAssociationsAreScoredAgainstTheTruthOfEachFrame) {
  ss::WorldSimParams p = pair_params("omni");
  p.score_associations = true;
  Flight f(p);
  f.out.ready = true;
  f.run.on_component_status({0, "drift_estimator", true, {}, 0.0});  // drone_0 leads
  f.run.on_component_status({1, "drift_estimator", false, {}, 0.0});
  std::size_t fed = 0;
  std::int64_t applied = 0, wrong = 0, false_positives = 0;
  std::map<std::string, int> refused;
  f.tick_until([&] {
    for (; fed < f.out.frames.size(); ++fed) {
      const auto& fr = f.out.frames[fed];
      std::vector<std::int64_t> targets;
      for (const auto& d : fr.z) {
        const std::int64_t other = 1 - static_cast<std::int64_t>(fr.observer);
        std::int64_t target = d.truth_id < 0 ? other : d.truth_id;           // a trunk can only go to the other drone
        if (fed % 5 == 0) target = d.truth_id < 0 ? other : d.truth_id + 7;  // wrong (an id nobody has)
        if (fed % 7 == 3) target = -1;                                       // not applied
        targets.push_back(target);
        if (target < 0) continue;
        ++applied;
        if (d.truth_id < 0) ++false_positives;
        if (target != d.truth_id) ++wrong;
      }
      // Refused first: the same from drone_1, whose drift_estimator is not
      // active (it must not take the frame in the leader's place).
      const auto not_leader = f.run.on_associations(1, fr.observer, fr.seq, targets);
      ++refused[not_leader.ok() ? "ok" : not_leader.reason()];
      EXPECT_TRUE(f.run.on_associations(0, fr.observer, fr.seq, targets).ok()) << "frame " << fed;
      // Refused: a repeat, another observer, another size, a frame never sent.
      for (const auto& st :
           {f.run.on_associations(0, fr.observer, fr.seq, targets),
            f.run.on_associations(0, 1 - fr.observer, fr.seq, targets),
            f.run.on_associations(0, fr.observer, fr.seq, std::vector<std::int64_t>(fr.z.size() + 1, -1)),
            f.run.on_associations(0, fr.observer, fr.seq + 1000000, targets)})
        ++refused[st.ok() ? "ok" : st.reason()];
    }
    return f.run.phase() == ss::WorldSimRun::Phase::kDone;
  });
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDone);
  ASSERT_GT(fed, 60u);
  // (test_pair_short has no trunk within the 3 m detection range, so no false
  // positive here: false_positives_applied is checked by equality only.)
  const nlohmann::json& a = f.run.result()["extra"]["association"];
  EXPECT_TRUE(a["scored"].get<bool>());
  EXPECT_EQ(a["applied"].get<std::int64_t>(), applied);
  EXPECT_EQ(a["wrong"].get<std::int64_t>(), wrong);
  EXPECT_EQ(a["false_positives_applied"].get<std::int64_t>(), false_positives);
  EXPECT_EQ(a["frames_scored"].get<std::int64_t>(), static_cast<std::int64_t>(fed));
  EXPECT_NEAR(a["error_rate"].get<double>(), static_cast<double>(wrong) / static_cast<double>(applied), 1e-12);
  EXPECT_GT(a["error_rate"].get<double>(), 0.1);
  EXPECT_LT(a["error_rate"].get<double>(), 0.5);
  EXPECT_EQ(refused["ok"], 0);
  EXPECT_EQ(refused["association_repeated"], static_cast<int>(fed));
  EXPECT_EQ(refused["association_frame_mismatch"], static_cast<int>(2 * fed));
  EXPECT_EQ(refused["association_unknown_frame"], static_cast<int>(fed));
  EXPECT_EQ(refused["association_not_from_leader"], static_cast<int>(fed));
}

TEST(WorldSimRun, ScoringAssociationsWithoutAnonymousFramesIsRefused) {
  for (const char* what : {"ideal", "rendered", "vio"}) {
    ss::WorldSimParams p = pair_params(std::string(what) == "vio" ? "vio" : "omni");
    p.score_associations = true;
    if (std::string(what) == "ideal") p.fidelity = "ideal";
    if (std::string(what) == "rendered") p.detections = "rendered";
    try {
      Flight f(p);
      ADD_FAILURE() << "accepted score_associations with " << what;
    } catch (const swarmsight::params::ParamError& e) {
      EXPECT_NE(std::string(e.what()).find("score_associations"), std::string::npos) << e.what();
    }
  }
}

// The frames kept for scoring stay bounded: a frame sent more than 10 s ago
// is forgotten (it is past every pose history), and its association is
// refused as too old rather than unknown.
TEST(WorldSimRun, AssociationsOfFramesSentLongAgoAreTooOldAndForgotten) {
  ss::WorldSimParams p = pair_params("omni");
  p.score_associations = true;
  p.duration_s = 14.0;  // longer than the 10 s a sent frame is kept
  p.distance = 20.0;
  Flight f(p);
  f.out.ready = true;
  f.run.on_component_status({0, "drift_estimator", true, {}, 0.0});
  std::optional<std::string> late;
  f.tick_until([&] {
    if (!f.out.frames.empty() && !f.out.clock_stamps.empty() &&
        f.out.clock_stamps.back() - f.out.frames.front().sent_at > 11.0) {
      const auto& first = f.out.frames.front();
      const auto st =
          f.run.on_associations(0, first.observer, first.seq, std::vector<std::int64_t>(first.z.size(), -1));
      late = st.ok() ? "ok" : st.reason();
      return true;
    }
    return f.run.phase() == ss::WorldSimRun::Phase::kDone;
  });
  ASSERT_TRUE(late.has_value()) << "the flight ended before 11 s after its first frame";
  EXPECT_EQ(*late, "association_too_old");
}

// Realistic, active: each drone's obstacle cloud is its own camera's view
// (depth_scan over the camera FoV to realism.map_range; rays without a
// surface end at twice that, beyond the mapper's range, and only clear).
TEST(WorldSimRun, RealisticCloudsAreTheDronesOwnCameraView) {
  for (const std::string fidelity : {"realistic", "ideal"}) {
    ss::WorldSimParams p = pair_params("active");
    p.fidelity = fidelity;
    Flight f(p);
    const ss::Scenario& sc = f.run.scenario();
    f.out.ready = true;
    f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kDone; });
    ASSERT_GT(f.out.cloud_sent.size(), 4u) << fidelity;
    std::size_t outside = 0, beyond_range = 0, points = 0, unmatched = 0;
    for (const auto& c : f.out.cloud_sent) {
      // The VIO sample the cloud is stamped with: the camera's (VIO-frame) pose.
      const ss::VioSample* at = nullptr;
      for (const auto& [v, stamp] : f.out.vio_sent)
        if (static_cast<std::size_t>(v.drone) == c.drone && std::abs(stamp - c.stamp) < 1e-9) at = &v;
      if (!at) {  // the clouds sent at the start, before the first flight VIO tick
        ++unmatched;
        continue;
      }
      const double yaw = yaw_of(at->q_WB);
      for (const Eigen::Vector3d& q : c.points) {
        const Eigen::Vector3d d = q - at->p_W;
        const double bearing = std::remainder(std::atan2(d.y(), d.x()) - yaw, 2.0 * M_PI);
        if (std::abs(bearing) > 0.5 * sc.detection.fov_horizontal + 1e-6) ++outside;
        const double r = d.norm();
        const bool hit = r <= sc.realism.map_range + 1e-6, no_return = std::abs(r - 2.0 * sc.realism.map_range) < 1e-6;
        if (!hit && !no_return) ++beyond_range;
        ++points;
      }
    }
    EXPECT_LE(unmatched, 2u) << fidelity;
    EXPECT_GT(points, 1000u) << fidelity;
    EXPECT_EQ(outside, 0u) << fidelity << ": every point inside the camera's horizontal FoV";
    if (fidelity == "realistic") {
      EXPECT_EQ(beyond_range, 0u) << "hits within map_range, no-returns at 2 map_range";
      const double per_second = static_cast<double>(f.out.cloud_sent.size()) / (2.0 * 3.0);
      EXPECT_NEAR(per_second, sc.realism.map_rate_hz, 0.7) << "map_rate_hz per drone";
    } else {
      EXPECT_GT(beyond_range, points / 2) << "the ideal fan's free rays end at obstacle_range + 1 m = 9 m";
    }
  }
}
