// `swarmsight launch` end to end: real launcher processes that start the sim
// container and one container per drone over Fast DDS on loopback (the test's
// own domain). No sleeps: every wait is a condition with a deadline.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace swarmsight::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct PidEntry {
  std::string mode, name;
  pid_t pid = -1;
};

std::vector<PidEntry> read_pids(const std::string& dir) {
  std::vector<PidEntry> out;
  std::ifstream f(dir + "/pids.txt");
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    PidEntry e;
    if (s >> e.mode >> e.name >> e.pid) out.push_back(e);
  }
  return out;
}

bool alive(pid_t pid) { return ::kill(pid, 0) == 0; }

std::set<std::string> shm_files() {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string n = e.path().filename().string();
    for (const char* p : {"fastrtps_", "sem.fastrtps_", "fast_datasharing_", "sem.fast_datasharing_"})
      if (n.rfind(p, 0) == 0) out.insert(e.path().string());
  }
  return out;
}

/// Files of `now` not in `before` that no live process has open or mapped
/// (other tests' live participants may create files meanwhile: those are not leaks).
std::vector<std::string> new_stale_shm(const std::set<std::string>& before) {
  std::vector<std::string> fresh;
  for (const auto& f : shm_files())
    if (!before.count(f)) fresh.push_back(f);
  if (fresh.empty()) return fresh;
  std::set<std::string> in_use;
  std::error_code ec;
  for (const auto& p : fs::directory_iterator("/proc", ec)) {
    const std::string name = p.path().filename().string();
    if (name.empty() || !std::isdigit(static_cast<unsigned char>(name[0]))) continue;
    std::error_code ec2;
    for (const auto& fd : fs::directory_iterator(p.path() / "fd", ec2)) {
      std::error_code ec3;
      const auto t = fs::read_symlink(fd.path(), ec3);
      if (!ec3) in_use.insert(t.string());
    }
    std::ifstream maps(p.path() / "maps");
    std::string line;
    while (std::getline(maps, line)) {
      const auto pos = line.find("/dev/shm/");
      if (pos != std::string::npos) in_use.insert(line.substr(pos));
    }
  }
  std::vector<std::string> stale;
  for (const auto& f : fresh)
    if (!in_use.count(f)) stale.push_back(f);
  return stale;
}

class LaunchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = unique_domain();
    dir_ = temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    out_ = dir_ + "/out";
    shm_before_ = shm_files();
  }
  void TearDown() override {
    group_.stop_all(std::chrono::seconds(5));
    runtime::clean_stale_shm();
  }
  size_t start_launch(std::vector<std::string> args, bool explicit_domain = true,
                      std::vector<std::string> env = {}) {
    std::vector<std::string> argv{swarmsight_binary(), "launch"};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--out", out_});
    if (explicit_domain) argv.insert(argv.end(), {"--domain", std::to_string(domain_)});
    return group_.spawn("launch", argv, env, dir_ + "/launch.log");
  }
  /// Waits for the launcher to end; returns its exit code (-signal if killed).
  int wait_launch(size_t idx, std::chrono::seconds deadline) {
    if (!wait_until([&] {
          group_.poll();
          return !group_.children()[idx].running;
        }, deadline, 50ms))
      return 999;
    const auto& c = group_.children()[idx];
    return c.term_signal ? -c.term_signal : c.exit_code;
  }
  std::string launch_log() { return read_file(dir_ + "/launch.log"); }
  /// The launcher has started `n` processes of `mode` and the simulator is flying.
  bool flying(const std::string& mode, size_t n) {
    size_t count = 0;
    for (const auto& e : read_pids(out_)) count += e.mode == mode;
    return count == n && read_file(out_ + "/" + mode + "/sim.log").find("flying") != std::string::npos;
  }
  nlohmann::json report() { return nlohmann::json::parse(read_file(out_ + "/report.json")); }
  std::string scenario(const std::string& name) { return source_dir() + "/config/scenarios/" + name; }

  int domain_ = 0;
  std::string dir_, out_;
  std::set<std::string> shm_before_;
  runtime::ProcessGroup group_;
};

// The three modes on a 30 s line4 flight with the same seed, with the ideal
// model (--fidelity ideal: true ids, the ray-fan map): with the realistic
// default `simulate` rejects all 27 tasks of this flight for safety (the 5 m
// camera map, docs/experiments.md), `launch` uses no detection either, and all
// three modes end at vio's RPE, so there is no ordering to check. In a line abreast a drone rarely
// has a neighbour in its forward FoV, so passive often EQUALS vio exactly (no
// detection happens); asserted: vio >= passive > active on the final paper
// RPE, and active used detections and completed tasks.
TEST_F(LaunchTest, ModeOrderingOnShortLine4) {
  const size_t l = start_launch(
      {scenario("test_line4_short.yaml"), "--mode", "all", "--seed", "1", "--speed", "8", "--fidelity", "ideal"});
  const int rc = wait_launch(l, 200s);
  ASSERT_EQ(rc, 0) << launch_log();
  const auto r = report();
  EXPECT_EQ(r["scenario"], "test_line4_short");
  EXPECT_EQ(r["drones"], 4);
  EXPECT_EQ(r["seed"], 1);
  EXPECT_NEAR(r["duration_s"].get<double>(), 30.0, 0.1);
  EXPECT_TRUE(r["failures"].empty()) << r["failures"].dump();
  const double vio = r["modes"]["vio"]["rpe_paper_final"], passive = r["modes"]["passive"]["rpe_paper_final"],
               active = r["modes"]["active"]["rpe_paper_final"];
  EXPECT_GE(vio, passive - 1e-9) << launch_log();
  EXPECT_GT(passive, active) << launch_log();
  EXPECT_EQ(r["modes"]["active"]["fidelity"], "ideal");
  EXPECT_GT(r["modes"]["active"]["detections_used"].get<int>(), 0);
  EXPECT_GT(r["modes"]["active"]["tasks"]["sent"].get<int>(), 0);
  EXPECT_GT(r["modes"]["active"]["tasks"]["completed"].get<int>(), 0);
  EXPECT_EQ(r["modes"]["active"]["collisions"], 0);
  // One election at start, at 8x too: drone_0 leads term 1 and every drone
  // decided once. (Before the grace ran from the drone's first /clock and an
  // announcement counted as proof of its sender's life, drones whose clock
  // started late took over with higher terms: 2-4 terms per start at 4x.)
  for (const char* mode : {"passive", "active"}) {
    const auto& e = r["modes"][mode]["election"];
    EXPECT_EQ(e["final_term"], 1) << mode << ": " << e.dump();
    EXPECT_EQ(e["max_changes_per_drone"], 1) << mode << ": " << e.dump();
    for (int i = 0; i < 4; ++i) EXPECT_EQ(e["leader_of"]["drone_" + std::to_string(i)], 0) << mode << ": " << e.dump();
  }
  for (const char* f : {"rpe.csv", "summary.md"}) EXPECT_TRUE(fs::exists(out_ + "/" + f)) << f;
  for (const auto& e : read_pids(out_)) EXPECT_FALSE(alive(e.pid)) << e.name;
  EXPECT_EQ(new_stale_shm(shm_before_), std::vector<std::string>{});
}

// The realistic default over DDS (issue 14): test_line4_short in omni mode
// (every pair in range seen whatever the yaw, so detections happen in a line
// abreast). Every detection the simulator sent was anonymous (target_id -1)
// and late (stamped at the image time), so each one the leader's filter
// applied was associated by the leader's drift_estimator; the correction it
// gives must beat the uncorrected VIO (10.80 m final paper RPE for seed 1:
// the vio flight is deterministic, bit-identical to `simulate`).
TEST_F(LaunchTest, RealisticOmniFlightIsAssociatedByTheLeader) {
  const size_t l = start_launch({scenario("test_line4_short.yaml"), "--mode", "omni", "--seed", "1", "--speed", "8"});
  const int rc = wait_launch(l, 120s);
  ASSERT_EQ(rc, 0) << launch_log();
  const auto r = report();
  EXPECT_TRUE(r["failures"].empty()) << r["failures"].dump();
  const auto& m = r["modes"]["omni"];
  EXPECT_EQ(m["fidelity"], "realistic");
  const int published = m["world_sim"]["detections_published"].get<int>(), used = m["detections_used"].get<int>();
  EXPECT_GT(published, 500) << "4 drones, 15 Hz, 30 s, neighbours at 2 m";
  EXPECT_GT(used, published / 2) << "most anonymous detections associated and applied";
  EXPECT_LE(used, published);
  EXPECT_GT(m["detector"]["detected"].get<int>(), 0);
  EXPECT_TRUE(m["fusion_drops"].is_object());
  EXPECT_LT(m["rpe_paper_final"].get<double>(), 0.5 * 10.80) << launch_log();
  EXPECT_EQ(m["collisions"], 0);
  // The leader's associations, scored by world_sim against each frame's truth
  // (/swarm/associations): every applied detection is scored, few are wrong.
  const auto& a = m["association"];
  ASSERT_TRUE(a["scored"].get<bool>()) << a.dump();
  // (detections_used is drift_estimator's count from its last /swarm/status, 1 s apart: it may lag.)
  EXPECT_GE(a["applied"].get<int>(), 0.95 * used) << a.dump();
  EXPECT_LE(a["applied"].get<int>(), 1.05 * used + 20) << a.dump();
  EXPECT_GT(a["frames_scored"].get<int>(), 100) << a.dump();
  EXPECT_LE(a["error_rate"].get<double>(), 0.05) << a.dump();
}

// Also --viz: the viz container's viz_bridge draws the launched swarm on
// /swarm/markers (a probe in the run's domain stands in for rviz2), and is
// stopped with the rest.
TEST_F(LaunchTest, CtrlCStopsEverythingAndCleansUp) {
  TestParticipant tp;  // the run's domain: --domain is unique_domain()
  Probe<visualization_msgs::msg::MarkerArray> markers(tp, runtime::topics::kMarkers, runtime::QosPreset::kViz);
  const size_t l = start_launch({scenario("test_line4_short.yaml"), "--mode", "active", "--duration", "120",
                                 "--speed", "1", "--viz"});
  ASSERT_TRUE(wait_until([&] { return flying("active", 6); }, 60s, 50ms)) << launch_log();
  // Drawn: markers of the 4 drones in the shared VIO world frame.
  EXPECT_TRUE(markers.wait_for(
      [](const auto& v) {
        if (v.empty()) return false;
        std::set<int32_t> ids;
        for (const auto& m : v.back().markers())
          if (m.ns() == "swarmsight/label" && m.header().frame_id() == "swarm/odom") ids.insert(m.id());
        return ids.size() >= 4;
      },
      20s))
      << read_file(out_ + "/active/viz.log");
  const auto pids = read_pids(out_);
  for (const auto& e : pids) EXPECT_TRUE(alive(e.pid)) << e.name;
  group_.signal(l, SIGINT);
  EXPECT_EQ(wait_launch(l, 30s), 130) << launch_log();
  for (const auto& e : pids) EXPECT_FALSE(alive(e.pid)) << e.name << " " << e.pid;
  EXPECT_EQ(new_stale_shm(shm_before_), std::vector<std::string>{});
  EXPECT_TRUE(report()["launch"]["interrupted"].get<bool>());
}

// A ROS 2 user's shell: ROS_DOMAIN_ID set, no --domain (and the tests' own
// SWARMSIGHT_DOMAIN_ID emptied, so it does not decide). The launcher runs on that
// domain, says so with the command to watch it, and on that domain the corrected
// odometry (what `ros2 topic echo /drone_0/odometry` prints) and every drone's
// frame tree on /tf and /tf_static are there.
TEST_F(LaunchTest, RosDomainIdChoosesTheDomainAndTheWatchCommandIsPrinted) {
  TestParticipant tp;  // on domain_ = the ROS_DOMAIN_ID given to the launcher
  Probe<nav_msgs::msg::Odometry> odom(tp, "/drone_0/odometry", runtime::QosPreset::kViz);
  Probe<tf2_msgs::msg::TFMessage> tf(tp, runtime::topics::kTf, runtime::QosPreset::kTf);
  Probe<tf2_msgs::msg::TFMessage> tf_static(tp, runtime::topics::kTfStatic, runtime::QosPreset::kTfStatic);
  const size_t l = start_launch({scenario("test_line4_short.yaml"), "--mode", "passive", "--duration", "120",
                                 "--speed", "1"},
                                false, {"SWARMSIGHT_DOMAIN_ID=", "ROS_DOMAIN_ID=" + std::to_string(domain_)});
  ASSERT_TRUE(wait_until([&] { return flying("passive", 5); }, 60s, 50ms)) << launch_log();
  const std::string d = std::to_string(domain_);
  EXPECT_NE(launch_log().find("DDS domain " + d + " (from ROS_DOMAIN_ID); watch the run with: ROS_DOMAIN_ID=" + d +
                              " ros2 topic echo /drone_0/odometry"),
            std::string::npos)
      << launch_log();
  EXPECT_TRUE(odom.wait_for(
      [](const auto& v) { return !v.empty() && v.back().header().frame_id() == "swarm/odom"; }, 30s))
      << read_file(out_ + "/passive/drone_0.log");
  // Every drone's chain: swarm/odom -> odom -> base_link on /tf, the camera on /tf_static.
  const auto edges = [](const std::vector<tf2_msgs::msg::TFMessage>& v) {
    std::set<std::string> e;
    for (const auto& m : v)
      for (const auto& x : m.transforms()) e.insert(x.header().frame_id() + ">" + x.child_frame_id());
    return e;
  };
  EXPECT_TRUE(wait_until(
      [&] {
        const auto e = edges(tf.samples());
        const auto s = edges(tf_static.samples());
        for (int i = 0; i < 4; ++i) {
          const std::string n = "drone_" + std::to_string(i);
          if (!e.count("swarm/odom>" + n + "/odom") || !e.count(n + "/odom>" + n + "/base_link") ||
              !s.count(n + "/base_link>" + n + "/camera_link") ||
              !s.count(n + "/camera_link>" + n + "/camera_optical_frame"))
            return false;
        }
        return true;
      },
      30s));
  group_.signal(l, SIGINT);
  EXPECT_EQ(wait_launch(l, 30s), 130) << launch_log();
}

TEST_F(LaunchTest, BadScenarioKeyIsNamedAndNothingStarts) {
  std::ifstream in(scenario("line4.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  s.replace(s.find("max_accel:"), 10, "max_acel:");
  std::ofstream(dir_ + "/typo.yaml") << s;
  const size_t l = start_launch({dir_ + "/typo.yaml"});
  EXPECT_EQ(wait_launch(l, 30s), 2);
  const std::string log = launch_log();
  EXPECT_NE(log.find("max_acel"), std::string::npos) << log;
  EXPECT_NE(log.find("typo.yaml"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out_ + "/pids.txt"));  // checked before anything was started
}

TEST_F(LaunchTest, KilledContainerIsReportedAndFailsTheRun) {
  const size_t l = start_launch({scenario("test_line4_short.yaml"), "--mode", "passive", "--duration", "120",
                                 "--speed", "1"});
  ASSERT_TRUE(wait_until([&] { return flying("passive", 5); }, 60s, 50ms)) << launch_log();
  pid_t victim = -1;
  for (const auto& e : read_pids(out_))
    if (e.name == "drone_2") victim = e.pid;
  ASSERT_GT(victim, 0);
  ASSERT_EQ(::kill(victim, SIGKILL), 0);  // a process our launcher started for this test
  EXPECT_EQ(wait_launch(l, 30s), 1) << launch_log();
  const auto r = report();
  ASSERT_FALSE(r["failures"].empty());
  bool found = false;
  for (const auto& f : r["failures"])
    if (f["process"] == "drone_2") {
      found = true;
      EXPECT_NE(f["end"].get<std::string>().find("signal 9"), std::string::npos) << f.dump();
    }
  EXPECT_TRUE(found) << r["failures"].dump();
  for (const auto& e : read_pids(out_)) EXPECT_FALSE(alive(e.pid)) << e.name;
  EXPECT_EQ(new_stale_shm(shm_before_), std::vector<std::string>{});
}

}  // namespace
}  // namespace swarmsight::testing
