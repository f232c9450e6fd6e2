// DDS Security end to end: credentials made by scripts/make_security.sh, two
// secure `swarmsight container` processes (drone 1: state_publisher; drone 2:
// state_publisher + drift_estimator as leader), a secure probe of the test
// (identity drone_9 of the same CA) as the positive control, and two
// participants without valid credentials in the same domain: a plain one (no
// security at all) and one whose certificate and permissions come from
// another CA. Those two must receive nothing and get nothing accepted: no
// detection fused, and (a secure drone 2 running local_mapper +
// observation_executor, its sensors played by the test with the "sim" tool
// identity) no ObservationTask answered or turned.
//
// Absence is asserted honestly: only after the positive control has shown the
// data flowing (the secure probe receives states, its detection was fused),
// and then over a further bounded window in which the intruders keep
// publishing valid detections.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "container_test.hpp"
#include "drone_player.hpp"
#include "swarmsight/bag/bag.hpp"
#include "swarmsight/runtime/dds.hpp"

namespace swarmsight {
namespace {

using namespace std::chrono_literals;
using runtime::QosPreset;
using swarmsight_msgs::msg::ComponentStatus;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DriftEstimate;
using swarmsight_msgs::msg::DroneState;
using ::testing::HasSubstr;
using swarmsight_msgs::msg::ObservationTask;
using swarmsight_msgs::msg::TaskStatus;
using swarmsight_msgs::msg::YawCommand;
using testing::wall_now;

constexpr uint32_t kProbeId = 9;  // the test's own secure identity

runtime::SecurityConfig credentials(const std::string& dir, const std::string& who) {
  runtime::SecurityConfig s;
  s.enabled = true;
  s.identity_ca = dir + "/ca.cert.pem";
  s.permissions_ca = dir + "/ca.cert.pem";
  s.governance = dir + "/governance.p7s";
  s.identity_certificate = dir + "/" + who + "/cert.pem";
  s.private_key = dir + "/" + who + "/key.pem";
  s.permissions = dir + "/" + who + "/permissions.p7s";
  return s;
}

/// The drift_estimator's updates_applied from its /swarm/status (0 if not seen yet).
uint64_t updates_applied(const std::vector<ComponentStatus>& v) {
  uint64_t n = 0;
  for (const auto& s : v)
    if (s.component_name() == "drift_estimator")
      for (size_t k = 0; k < s.counter_names().size(); ++k)
        if (s.counter_names()[k] == "updates_applied") n = s.counter_values()[k];
  return n;
}

/// Drone 1 sees drone 2 at image time t: hover positions (0, 2·id, 1), yaw 0.
DetectionArray detection(double t, uint64_t seq) {
  DetectionArray f;
  f.header().stamp(runtime::to_msg_time(t));
  f.header().frame_id("drone_1/base_link");
  f.observer_id(1);
  f.seq(seq);
  swarmsight_msgs::msg::Detection d;
  d.target_id(2);
  d.position_body().y(2.0);
  for (int k = 0; k < 9; k += 4) d.covariance()[k] = 0.01;
  d.confidence(1.0f);
  f.detections().push_back(d);
  return f;
}

// ---- the task test plays drone 2 (testing::DronePlayer, as in planner_components_test)
const double kObsX = 2.0, kObsZ = 1.0;  // drone 2 hovers at (2, 0, 1) in its VIO frame

/// Drone 2 (yaw pi/2) is told to look at drone 1 at the origin (yaw pi), valid for 5 s.
ObservationTask task_for_drone2(uint64_t id, uint64_t term) {
  ObservationTask k;
  const double t = wall_now();
  k.header().stamp(runtime::to_msg_time(t));
  k.header().frame_id("drone_2/odom");
  k.task_id(id);
  k.leader_id(1);
  k.leader_term(term);
  k.observer_id(2);
  k.target_id(1);
  k.desired_yaw(M_PI);
  k.turn_time(2.0);
  k.hold_time(0.5);
  k.target_position().z(kObsZ);
  k.expires(runtime::to_msg_time(t + 5.0));
  return k;
}

class Security : public testing::ContainerTest {
 protected:
  // Credentials once for the suite (openssl takes a few seconds on a busy machine).
  static void SetUpTestSuite() {
    creds_ = testing::temp_dir("security_credentials");
    const std::string script = testing::source_dir() + "/scripts/make_security.sh";
    const auto t0 = std::chrono::steady_clock::now();
    // Tool "sim" plays drone 2's sensors in the task test (a drone may only
    // write its own namespace, the simulator writes every drone's).
    script_ok_ = std::system((script + " " + creds_ + "/sec --drones '1 2 9' --tools 'recorder sim' > " + creds_ +
                              "/make_sec.log 2>&1")
                                 .c_str()) == 0 &&
                 // Another CA, the same subject names: a valid-looking drone_9 the swarm must not trust.
                 std::system((script + " " + creds_ + "/rogue --drones 9 --ca-name 'rogue CA' > " + creds_ +
                              "/make_rogue.log 2>&1")
                                 .c_str()) == 0;
    std::printf("[security_test] credentials for 6 identities and 2 CAs in %.1f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  void SetUp() override {
    ContainerTest::SetUp();
    ASSERT_TRUE(script_ok_) << testing::read_file(creds_ + "/make_sec.log")
                            << testing::read_file(creds_ + "/make_rogue.log");
    sec_ = creds_ + "/sec";
    rogue_ = creds_ + "/rogue";
  }

  std::string secure_dds() const {
    return "dds:\n  security:\n    enabled: true\n    identity_ca: " + sec_ + "/ca.cert.pem\n" +
           "    identity_certificate: " + sec_ + "/drone_{id}/cert.pem\n    private_key: " + sec_ +
           "/drone_{id}/key.pem\n    permissions_ca: " + sec_ + "/ca.cert.pem\n    governance: " + sec_ +
           "/governance.p7s\n    permissions: " + sec_ + "/drone_{id}/permissions.p7s\n";
  }

  /// Drone 1 (states) and drone 2 (states + the leader's drift filter), both secure, one config each.
  void start_swarm() {
    const std::string states = "  - component: state_publisher\n    params: {source: hover, rate_hz: 20}\n";
    start_drone(1, write_config("drone1.yaml", "container: {leader: off, status_period_s: 0.2}\n" + secure_dds() +
                                                   "components:\n" + states));
    start_drone(2, write_config("drone2.yaml",
                                "container: {leader: on, status_period_s: 0.2}\n" + secure_dds() + "components:\n" +
                                    states + "  - component: drift_estimator\n    params: {detection_wait_s: 0}\n"));
  }

  runtime::DdsConfig secure_probe_cfg() const {
    runtime::DdsConfig c;
    c.security = credentials(sec_, "drone_" + std::to_string(kProbeId));
    return c;
  }

  std::string logs() { return "drone 1:\n" + log_of(1) + "\ndrone 2:\n" + log_of(2); }

  static inline std::string creds_;
  static inline bool script_ok_ = false;
  std::string sec_, rogue_;
};

TEST_F(Security, SecureContainersExchangeStatesAndFuseASecureDetection) {
  start_swarm();
  testing::TestParticipant tp("secure_probe", secure_probe_cfg());
  testing::Probe<DroneState> states(tp, runtime::topics::kStates, QosPreset::kState);
  testing::Probe<DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  testing::Probe<ComponentStatus> status(tp, runtime::topics::kStatus, QosPreset::kStatus);
  testing::Injector<DetectionArray> inject(tp, runtime::topics::kDetections, QosPreset::kEvent);

  // Both drones' states reach the (secure) test.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(states.wait_for(
      [](const auto& v) {
        size_t a = 0, b = 0;
        for (const auto& s : v) (s.drone_id() == 1 ? a : b) += s.drone_id() <= 2;
        return a >= 5 && b >= 5;
      },
      30s))
      << logs();
  std::printf("[security_test] first secure states from both drones %.2f s after the containers started\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  // Container to container: drone 2's filter holds drone 1, from drone 1's states.
  ASSERT_TRUE(drift.wait_for(
      [](const auto& v) {
        if (v.empty()) return false;
        bool one = false;
        for (const auto& d : v.back().drifts()) one = one || d.drone_id() == 1;
        return one && v.back().leader_id() == 2;
      },
      20s))
      << logs();
  ASSERT_TRUE(testing::wait_until([&] { return inject.matched() > 0; }, 20s)) << logs();
  auto newest_of_drone1 = [&] {
    double t = 0.0;
    for (const auto& s : states.samples())
      if (s.drone_id() == 1) t = runtime::from_msg_time(s.header().stamp());
    return t;
  };
  // The leader's pose history of drone 1 starts at the first state it got,
  // just before the drift above showed drone 1 (the containers' secure
  // discovery can end a second after the test's): an image time 0.1 s before
  // the newest state the test holds may be older than that (dropped too_old).
  // 0.2 s more of drone 1's states put it inside the history.
  const double t_in_filter = newest_of_drone1();
  ASSERT_TRUE(testing::wait_until([&] { return newest_of_drone1() >= t_in_filter + 0.2; }, 5s)) << logs();
  const double t1 = newest_of_drone1();
  ASSERT_TRUE(inject.publish(detection(t1 - 0.1, 1)));
  EXPECT_TRUE(status.wait_for([](const auto& v) { return updates_applied(v) == 1; }, 10s))
      << "the secure detection must be fused\n"
      << logs();
}

TEST_F(Security, ParticipantsWithoutValidCredentialsNeitherReceiveNorGetADetectionAccepted) {
  start_swarm();
  testing::TestParticipant secure("secure_probe", secure_probe_cfg());
  testing::Probe<DroneState> secure_states(secure, runtime::topics::kStates, QosPreset::kState);
  testing::Probe<ComponentStatus> secure_status(secure, runtime::topics::kStatus, QosPreset::kStatus);
  testing::Injector<DetectionArray> secure_inject(secure, runtime::topics::kDetections, QosPreset::kEvent);

  testing::TestParticipant plain("plain_intruder");  // no security at all
  // Control for the plain probe: a plain peer it does hear (same domain, same topic).
  testing::TestParticipant plain_peer("plain_peer");
  testing::Injector<DroneState> plain_peer_states(plain_peer, runtime::topics::kStates, QosPreset::kState);
  testing::Probe<DroneState> plain_states(plain, runtime::topics::kStates, QosPreset::kState);
  testing::Probe<ComponentStatus> plain_status(plain, runtime::topics::kStatus, QosPreset::kStatus);
  testing::Injector<DetectionArray> plain_inject(plain, runtime::topics::kDetections, QosPreset::kEvent);

  runtime::DdsConfig rogue_cfg;
  rogue_cfg.security = credentials(rogue_, "drone_9");  // a valid certificate of another CA
  testing::TestParticipant rogue("rogue_intruder", rogue_cfg);
  testing::Probe<DroneState> rogue_states(rogue, runtime::topics::kStates, QosPreset::kState);
  testing::Injector<DetectionArray> rogue_inject(rogue, runtime::topics::kDetections, QosPreset::kEvent);

  // Positive control: data flows to the secure probe...
  ASSERT_TRUE(secure_states.wait_for([](const auto& v) { return v.size() >= 20; }, 30s)) << logs();
  ASSERT_TRUE(testing::wait_until([&] { return secure_inject.matched() > 0; }, 20s)) << logs();
  ASSERT_TRUE(secure_status.wait_for([](const auto& v) { return !v.empty(); }, 10s)) << logs();

  // ...while the intruders publish valid detections (a state-consistent
  // frame, image time 0.1 s before drone 1's latest state) all along.
  auto latest_t1 = [&] {
    double t = 0.0;
    for (const auto& s : secure_states.samples())
      if (s.drone_id() == 1) t = runtime::from_msg_time(s.header().stamp());
    return t;
  };
  uint64_t seq = 100;
  DroneState peer_state;
  peer_state.drone_id(77);
  peer_state.pose().orientation().w(1.0);
  auto intrude = [&] {
    const double t = latest_t1();
    plain_inject.publish(detection(t - 0.1, ++seq));
    rogue_inject.publish(detection(t - 0.1, ++seq));
    peer_state.header().stamp(runtime::to_msg_time(t));
    plain_peer_states.publish(peer_state);
  };
  for (int k = 0; k < 5; ++k) {
    intrude();
    ASSERT_FALSE(secure_status.wait_for([](const auto& v) { return updates_applied(v) > 0; }, 200ms))
        << "an intruder's detection was fused\n"
        << logs();
  }
  // ...and one secure detection is fused.
  ASSERT_TRUE(secure_inject.publish(detection(latest_t1() - 0.1, 1)));
  ASSERT_TRUE(secure_status.wait_for([](const auto& v) { return updates_applied(v) >= 1; }, 10s)) << logs();

  // A further window of 2 s in which the intruders publish a fresh frame at
  // every new state the swarm sends (paced by the data, ~40 frames).
  const size_t secure_before = secure_states.samples().size();
  const auto end = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < end) {
    const size_t n = secure_states.samples().size();
    ASSERT_TRUE(secure_states.wait_for([&](const auto& v) { return v.size() > n; }, 2s)) << logs();
    intrude();
  }
  // The last status after the window still counts exactly the one secure update.
  const size_t status_before = secure_status.samples().size();
  ASSERT_TRUE(secure_status.wait_for([&](const auto& v) { return v.size() > status_before + 2; }, 5s));
  EXPECT_EQ(updates_applied(secure_status.samples()), 1u) << "an intruder's detection was fused\n" << logs();
  EXPECT_GT(secure_states.samples().size(), secure_before + 20) << "the swarm kept talking to the secure probe";

  size_t from_swarm = 0, from_peer = 0;
  for (const auto& st : plain_states.samples()) (st.drone_id() == 77 ? from_peer : from_swarm)++;
  EXPECT_GT(from_peer, 10u) << "control: the plain probe hears a plain peer on the same topic";
  EXPECT_EQ(from_swarm, 0u) << "a plain participant received swarm states";
  EXPECT_EQ(plain_status.samples().size(), 0u) << "a plain participant received component status";
  EXPECT_EQ(rogue_states.samples().size(), 0u) << "another CA's participant received swarm states";
  EXPECT_EQ(plain_inject.matched(), 0u) << "the plain writer matched a secure reader";
  EXPECT_EQ(rogue_inject.matched(), 0u) << "the rogue writer matched a secure reader";
}

TEST_F(Security, ParticipantsWithoutValidCredentialsGetNoObservationTaskAnswered) {
  // Drone 2, secure: the local_mapper's known map and the observation_executor.
  start_drone(2, write_config("observer.yaml", "container: {leader: off, status_period_s: 0}\n" + secure_dds() +
                                                   "components:\n  - component: local_mapper\n"
                                                   "  - component: observation_executor\n    params: {tick_hz: 50}\n"));
  // The test's secure participants: "sim" plays drone 2's sensors, drone_9 sends tasks and listens.
  runtime::DdsConfig sim_cfg;
  sim_cfg.security = credentials(sec_, "sim");
  testing::TestParticipant sim("secure_sim", sim_cfg);
  testing::TestParticipant secure("secure_probe", secure_probe_cfg());
  testing::Injector<ObservationTask> secure_tasks(secure, runtime::topics::kObservationTasks, QosPreset::kCommand);
  testing::Probe<TaskStatus> statuses(secure, runtime::topics::kTaskStatus, QosPreset::kEvent);
  testing::Probe<YawCommand> commands(secure, "/drone_2/yaw_command", QosPreset::kCommand);

  // The intruders: no security, and a valid-looking drone_9 of another CA.
  testing::TestParticipant plain("plain_intruder");
  testing::Injector<ObservationTask> plain_tasks(plain, runtime::topics::kObservationTasks, QosPreset::kCommand);
  testing::Probe<TaskStatus> plain_statuses(plain, runtime::topics::kTaskStatus, QosPreset::kEvent);
  testing::Probe<YawCommand> plain_commands(plain, "/drone_2/yaw_command", QosPreset::kCommand);
  runtime::DdsConfig rogue_cfg;
  rogue_cfg.security = credentials(rogue_, "drone_9");
  testing::TestParticipant rogue("rogue_intruder", rogue_cfg);
  testing::Injector<ObservationTask> rogue_tasks(rogue, runtime::topics::kObservationTasks, QosPreset::kCommand);
  testing::Probe<TaskStatus> rogue_statuses(rogue, runtime::topics::kTaskStatus, QosPreset::kEvent);

  // Plays drone 2: odometry every 20 ms with the yaw following the last
  // command, the cloud (obstacles on a 5 m sphere around it: the rays clear
  // the space around it) every 0.25 s, the path every 0.1 s.
  testing::DronePlayer drone2(sim, 2, {kObsX, 0.0, kObsZ}, M_PI / 2, commands);
  drone2.cloud = testing::fibonacci_sphere({kObsX, 0.0, kObsZ}, 5.0, 3000);
  namespace SC = swarmsight_msgs::msg::TaskStatus_Constants;
  auto status_of = [&](uint64_t id, int state = -1) {
    for (const auto& s : statuses.samples())
      if (s.task_id() == id && (state < 0 || s.status() == state)) return true;
    return false;
  };
  auto command_of = [&](uint64_t id) {
    for (const auto& c : commands.samples())
      if (c.task_id() == id) return true;
    return false;
  };

  // Positive control: the drone is up (idle yaw commands reach the secure
  // probe), a secure task is answered from the secure side and turned.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(drone2.play([&] { return !commands.samples().empty() && secure_tasks.matched() > 0; }, 20s)) << log_of(2);
  // The map needs a few clouds before a turn is safe (earlier tasks are
  // REJECTED SAFETY): a task every 0.5 s until one is ACCEPTED.
  constexpr uint64_t kSecureTask = 1000;
  uint64_t secure_id = kSecureTask, first_answered = 0;
  auto next_try = std::chrono::steady_clock::now();
  ASSERT_TRUE(drone2.play(
      [&] {
        for (uint64_t id = kSecureTask + 1; id <= secure_id; ++id) {
          if (first_answered == 0 && status_of(id)) first_answered = id;
          if (status_of(id, SC::ACCEPTED)) {
            secure_id = id;
            return true;
          }
        }
        if (std::chrono::steady_clock::now() >= next_try) {
          secure_tasks.publish(task_for_drone2(++secure_id, 1));
          next_try += 500ms;
        }
        return false;
      },
      15s))
      << "no secure task ACCEPTED (first answered: " << first_answered << ")\n"
      << log_of(2);
  const double control_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(drone2.play([&] { return command_of(secure_id); }, 5s)) << "the accepted task is turned";

  // The intruders send tasks of a newer leader term (they would supersede the
  // secure one) for 2 s, one each per 0.1 s, paced by drone 2's own commands.
  uint64_t plain_id = 2000, rogue_id = 3000;
  const size_t status_before = statuses.samples().size(), commands_before = commands.samples().size();
  const auto window_end = std::chrono::steady_clock::now() + 2s;
  auto next_intrusion = std::chrono::steady_clock::now();
  drone2.play(
      [&] {
        if (std::chrono::steady_clock::now() >= next_intrusion) {
          plain_tasks.publish(task_for_drone2(++plain_id, 7));
          rogue_tasks.publish(task_for_drone2(++rogue_id, 7));
          next_intrusion += 100ms;
        }
        return std::chrono::steady_clock::now() >= window_end;
      },
      3s);
  // End of the window: a later secure task is still answered (the executor and
  // its status writer were live for everything sent before it).
  const uint64_t late_id = 1500;
  ASSERT_TRUE(secure_tasks.publish(task_for_drone2(late_id, 1)));
  ASSERT_TRUE(drone2.play([&] { return status_of(late_id); }, 10s)) << "no TaskStatus for the late secure task\n"
                                                                    << log_of(2);

  size_t intruder_status = 0, intruder_commands = 0;
  for (const auto& s : statuses.samples()) intruder_status += s.task_id() >= 2000;
  for (const auto& c : commands.samples()) intruder_commands += c.task_id() >= 2000;
  const size_t window_commands = commands.samples().size() - commands_before;
  std::printf(
      "[security_test] secure task %lu (of %lu sent) ACCEPTED %.2f s after drone 2 started; window: %lu plain + "
      "%lu rogue tasks, %zu yaw commands and %zu statuses reached the secure probe, %zu for an intruder's "
      "task, %zu yaw commands for one\n",
      static_cast<unsigned long>(secure_id), static_cast<unsigned long>(secure_id - kSecureTask), control_s,
      static_cast<unsigned long>(plain_id - 2000),
      static_cast<unsigned long>(rogue_id - 3000), window_commands, statuses.samples().size() - status_before,
      intruder_status, intruder_commands);
  EXPECT_GE(plain_id - 2000, 15u);
  EXPECT_GT(window_commands, 50u) << "drone 2 kept commanding (50 Hz) during the window";
  EXPECT_EQ(intruder_status, 0u) << "an intruder's task was answered\n" << log_of(2);
  EXPECT_EQ(intruder_commands, 0u) << "an intruder's task was turned\n" << log_of(2);
  for (const auto& s : statuses.samples()) {
    if (s.task_id() == secure_id) {
      EXPECT_NE(s.status(), SC::ABORTED) << "superseded by an intruder's newer term";
    }
  }
  EXPECT_EQ(plain_tasks.matched(), 0u) << "the plain task writer matched a secure reader";
  EXPECT_EQ(rogue_tasks.matched(), 0u) << "the rogue task writer matched a secure reader";
  EXPECT_EQ(plain_statuses.samples().size(), 0u) << "a plain participant received task statuses";
  EXPECT_EQ(plain_commands.samples().size(), 0u) << "a plain participant received yaw commands";
  EXPECT_EQ(rogue_statuses.samples().size(), 0u) << "another CA's participant received task statuses";
}

TEST_F(Security, ASecureRecorderRecordsTheSwarmAndAPlainRecorderGetsNothing) {
  start_swarm();
  // The recorder's identity "recorder" (a tool: may subscribe to everything).
  std::string dds = secure_dds();
  for (const char* f : {"cert.pem", "key.pem", "permissions.p7s"}) {
    const std::string from = std::string("drone_{id}/") + f, to = std::string("recorder/") + f;
    dds.replace(dds.find(from), from.size(), to);
  }
  const std::string rec_cfg = write_config("recorder.yaml", dds);
  auto record = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> argv = {
        testing::swarmsight_binary(), "record", "--out", dir_ + "/" + name, "--duration", "4", "-q"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return group_.spawn(name, argv, {}, dir_ + "/" + name + ".log");
  };
  // Both record the same 4 s: the secure one is the positive control of the plain one.
  const size_t secure = record("secure_bag", {"--config", rec_cfg});
  const size_t plain = record("plain_bag", {});
  ASSERT_TRUE(testing::wait_until(
      [&] {
        group_.poll();
        return !group_.children()[secure].running && !group_.children()[plain].running;
      },
      30s));
  ASSERT_EQ(group_.children()[secure].exit_code, 0) << testing::read_file(dir_ + "/secure_bag.log");
  ASSERT_EQ(group_.children()[plain].exit_code, 0) << testing::read_file(dir_ + "/plain_bag.log");
  auto states_in = [](const std::string& bag_dir) {
    std::map<uint32_t, size_t> per_drone;
    bag::BagReader(bag_dir).for_each({runtime::topics::kStates}, [&](const bag::BagMessage& m) {
      DroneState s;
      swarmsight_msgs::msg::DroneStatePubSubType t;
      eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<uint32_t>(m.data.size()));
      std::memcpy(p.data, m.data.data(), m.data.size());
      p.length = static_cast<uint32_t>(m.data.size());
      if (t.deserialize(&p, &s)) ++per_drone[s.drone_id()];
      return true;
    });
    return per_drone;
  };
  const auto got = states_in(dir_ + "/secure_bag");
  EXPECT_GT(got.count(1) ? got.at(1) : 0, 20u) << "the secure recorder decrypts and stores drone 1's states";
  EXPECT_GT(got.count(2) ? got.at(2) : 0, 20u);
  EXPECT_TRUE(states_in(dir_ + "/plain_bag").empty()) << "a plain recorder stored swarm states";
  std::printf("[security_test] secure recorder: %zu + %zu states of drones 1 and 2 in 4 s; plain recorder: 0\n",
              got.count(1) ? got.at(1) : 0, got.count(2) ? got.at(2) : 0);
}

TEST_F(Security, AContainerWithAMissingCredentialFileStopsWithTheKeyAndPath) {
  const std::string cfg =
      write_config("bad.yaml", "container: {leader: off}\n" + secure_dds() +
                                   "components:\n  - component: state_publisher\n    params: {source: hover}\n");
  // Drone 5 has no credentials: {id} expands to a folder the script never made.
  const size_t h = start_drone(5, cfg);
  ASSERT_TRUE(testing::wait_until(
      [&] {
        group_.poll();
        return !group_.children()[h].running;
      },
      20s))
      << log_of(5);
  EXPECT_EQ(group_.children()[h].exit_code, 1);
  EXPECT_THAT(log_of(5), HasSubstr("parameter 'identity_certificate' = " + sec_ +
                                   "/drone_5/cert.pem violates rule: a readable file (No such file or directory)"));
}

}  // namespace
}  // namespace swarmsight
