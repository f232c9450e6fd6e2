// DDS Security end to end: credentials made by scripts/make_security.sh, two
// secure `swarmsight container` processes (drone 1: state_publisher; drone 2:
// state_publisher + drift_estimator as leader), a secure probe of the test
// (identity drone_9 of the same CA) as the positive control, and two
// participants without valid credentials in the same domain: a plain one (no
// security at all) and one whose certificate and permissions come from
// another CA. Those two must receive nothing and get nothing accepted.
//
// Absence is asserted honestly: only after the positive control has shown the
// data flowing (the secure probe receives states, its detection was fused),
// and then over a further bounded window in which the intruders keep
// publishing valid detections.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <map>

#include "container_test.hpp"
#include "swarmsight/bag/bag.hpp"

namespace swarmsight {
namespace {

using namespace std::chrono_literals;
using runtime::QosPreset;
using swarmsight_msgs::msg::ComponentStatus;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DriftEstimate;
using swarmsight_msgs::msg::DroneState;
using ::testing::HasSubstr;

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

class Security : public testing::ContainerTest {
 protected:
  // Credentials once for the suite (openssl takes a few seconds on a busy machine).
  static void SetUpTestSuite() {
    creds_ = testing::temp_dir("security_credentials");
    const std::string script = testing::source_dir() + "/scripts/make_security.sh";
    const auto t0 = std::chrono::steady_clock::now();
    script_ok_ = std::system((script + " " + creds_ + "/sec --drones '1 2 9' --tools recorder > " + creds_ +
                              "/make_sec.log 2>&1")
                                 .c_str()) == 0 &&
                 // Another CA, the same subject names: a valid-looking drone_9 the swarm must not trust.
                 std::system((script + " " + creds_ + "/rogue --drones 9 --ca-name 'rogue CA' > " + creds_ +
                              "/make_rogue.log 2>&1")
                                 .c_str()) == 0;
    std::printf("[security_test] credentials for 5 identities and 2 CAs in %.1f s\n",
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
  double t1 = 0.0;
  for (const auto& s : states.samples())
    if (s.drone_id() == 1) t1 = runtime::from_msg_time(s.header().stamp());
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
