// `swarmsight record` against a live swarm: a drift_estimator container (the
// leader), the test flying three drones over DDS (states, detection frames,
// odometry), and the recorder as its own process, stopped with SIGINT. Then
// the bag is checked the way rosbag2 reads it (sqlite3 tables, metadata.yaml
// counts, offered QoS) and byte for byte against what was published, and
// `swarmsight bag replay` must give the live leader's drift.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <map>
#include <nlohmann/json.hpp>

#include "container_test.hpp"
#include "sqlite_rows.hpp"
#include "swarmsight/bag/bag.hpp"
#include "swarmsight/bag/bag_replay.hpp"
#include "swarmsight/bag/cdr.hpp"
#include "synthetic_flight.hpp"

namespace swarmsight {
namespace {

using namespace std::chrono_literals;
using Flight = testing::SyntheticFlight;
using runtime::QosPreset;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DriftEstimate;
using swarmsight_msgs::msg::DroneState;
using ::testing::HasSubstr;
using testing::sqlite_rows;

constexpr uint32_t kLeaderId = 7;

class Record : public testing::ContainerTest {
 protected:
  bool exited(size_t h) {
    group_.poll();
    return !group_.children()[h].running;
  }
};

TEST_F(Record, ALiveSwarmIsRecordedAsARosbag2BagAndReplaysToTheLeadersDrift) {
  const Flight f;
  const std::string estimator_cfg = write_config(
      "estimator.yaml",
      "container: {leader: on, status_period_s: 0.5}\ncomponents:\n  - component: drift_estimator\n"
      "    params: {q_distance: [0.004, 0.004, 0.001], q_time: [1.0e-5, 1.0e-5, 1.0e-6], drift_rate_hz: 50}\n");
  start_drone(kLeaderId, estimator_cfg);
  const std::string bag_dir = dir_ + "/flight_bag";
  const size_t rec =
      group_.spawn("record", {testing::swarmsight_binary(), "record", "--out", bag_dir}, {}, dir_ + "/record.log");
  auto rec_log = [&] { return testing::read_file(dir_ + "/record.log"); };

  testing::TestParticipant tp;
  testing::Injector<DroneState> states(tp, runtime::topics::kStates, QosPreset::kState);
  testing::Injector<DetectionArray> dets(tp, runtime::topics::kDetections, QosPreset::kEvent);
  testing::Injector<nav_msgs::msg::Odometry> odom(tp, "/drone_1/odometry", QosPreset::kViz);
  testing::Probe<DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  // Both the leader and the recorder listen before the flight starts.
  ASSERT_TRUE(testing::wait_until([&] { return states.matched() >= 2 && dets.matched() >= 2; }, 20s))
      << "matched states " << states.matched() << ", detections " << dets.matched() << "\n"
      << rec_log() << log_of(kLeaderId);

  // The flight: 120 steps of 20 Hz states, a frame every 10 steps; each step
  // waits for a new drift estimate (the leader publishes them at 50 Hz), which
  // paces the flight at about real time and lets the recorder discover
  // /drone_1/odometry (a glob in its default list) on the way.
  std::map<std::pair<uint32_t, uint64_t>, std::vector<uint8_t>> sent_states;
  std::map<uint64_t, std::vector<uint8_t>> sent_frames;
  std::mt19937 rng(5);
  const int steps = 120;
  for (int k = 0; k <= steps; ++k) {
    const double t = f.t0 + k * f.dt;
    for (int i = 0; i < Flight::kN; ++i) {
      const DroneState s = f.state(i, t, static_cast<uint64_t>(k));
      sent_states[{s.drone_id(), s.seq()}] = bag::encode_cdr(s);
      states.publish(s);
    }
    nav_msgs::msg::Odometry o;
    o.header().stamp(runtime::to_msg_time(t));
    o.header().frame_id("drone_1/odom");
    o.pose().pose().position().x(f.p_vio(1, t).x());
    odom.publish(o);
    if (k > 0 && k % 10 == 0) {
      const DetectionArray frame = f.frame((k / 10) % Flight::kN, t - 0.33, static_cast<uint64_t>(k), false, rng);
      sent_frames[frame.seq()] = bag::encode_cdr(frame);
      dets.publish(frame);
    }
    if (k == 0) {
      // A writer matches its readers before they have matched it, and a
      // best-effort reader drops what comes before: re-send the first states
      // (duplicates are dropped as out of order, live and in the replay alike)
      // until the leader has published 10 estimates, so the recorder has them too.
      int polls = 0;
      ASSERT_TRUE(testing::wait_until(
          [&] {
            if (++polls % 5 == 0)
              for (int i = 0; i < Flight::kN; ++i) states.publish(f.state(i, t, 0));
            return drift.samples().size() >= 10;
          },
          10s))
          << log_of(kLeaderId) << rec_log();
      continue;
    }
    const size_t n = drift.samples().size();
    ASSERT_TRUE(drift.wait_for([&](const auto& v) { return v.size() > n; }, 5s)) << log_of(kLeaderId);
  }
  // The live leader applied every frame (two detections each): its last estimate is final.
  const size_t frames = sent_frames.size();
  const size_t n_before = drift.samples().size();
  ASSERT_TRUE(drift.wait_for([&](const auto& v) { return v.size() > n_before + 5; }, 5s));
  const DriftEstimate live = drift.samples().back();

  group_.signal(rec, SIGINT);
  ASSERT_TRUE(testing::wait_until([&] { return exited(rec); }, 20s)) << rec_log();
  EXPECT_EQ(group_.children()[rec].exit_code, 0) << rec_log();
  EXPECT_THAT(rec_log(), HasSubstr("(SIGINT)"));

  // ---- the db3, read with sqlite3 the way rosbag2 does ----------------------
  const std::string db_path = bag_dir + "/flight_bag_0.db3";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK) << db_path;
  EXPECT_EQ(sqlite_rows(db, "SELECT schema_version, ros_distro FROM schema;"),
            (std::vector<std::vector<std::string>>{{"3", "humble"}}));
  std::map<std::string, std::vector<std::string>> topic;  // name -> type, format, qos, count
  for (const auto& r : sqlite_rows(db,
                                   "SELECT name, type, serialization_format, offered_qos_profiles, (SELECT COUNT(*) "
                                   "FROM messages WHERE messages.topic_id = topics.id) FROM topics;"))
    topic[r[0]] = {r[1], r[2], r[3], r[4]};
  for (const char* t : {"/swarm/states", "/swarm/detections", "/swarm/observation_tasks", "/swarm/task_status",
                        "/swarm/drift", "/swarm/leader", "/drone_1/odometry"})
    ASSERT_TRUE(topic.count(t)) << t << " missing\n" << rec_log();
  EXPECT_EQ(topic["/swarm/states"][0], "swarmsight_msgs/msg/DroneState");
  EXPECT_EQ(topic["/drone_1/odometry"][0], "nav_msgs/msg/Odometry") << "discovered through the glob";
  EXPECT_EQ(topic["/swarm/states"][1], "cdr");
  EXPECT_GT(std::stoul(topic["/drone_1/odometry"][3]), 0u);
  // Offered QoS as the writers announced it: states best effort with a 0.5 s lifespan, drift reliable + transient
  // local.
  const YAML::Node sq = YAML::Load(topic["/swarm/states"][2]);
  ASSERT_TRUE(sq.IsSequence() && sq.size() >= 1) << topic["/swarm/states"][2];
  EXPECT_EQ(sq[0]["reliability"].as<int>(), 2);
  EXPECT_EQ(sq[0]["lifespan"]["nsec"].as<int64_t>(), 500000000);
  const YAML::Node dq = YAML::Load(topic["/swarm/drift"][2]);
  ASSERT_TRUE(dq.IsSequence() && dq.size() >= 1) << topic["/swarm/drift"][2];
  EXPECT_EQ(dq[0]["reliability"].as<int>(), 1);
  EXPECT_EQ(dq[0]["durability"].as<int>(), 1);

  // Counts: reliable frames all there; best-effort states on loopback (nearly) all.
  EXPECT_EQ(std::stoul(topic["/swarm/detections"][3]), frames);
  EXPECT_GE(std::stoul(topic["/swarm/states"][3]), sent_states.size() * 95 / 100);
  EXPECT_GT(std::stoul(topic["/swarm/drift"][3]), static_cast<unsigned long>(steps));

  // Payloads: byte for byte what the test published (encapsulation header included).
  size_t compared = 0, padded = 0;
  for (const auto& r : sqlite_rows(db,
                                   "SELECT hex(data) FROM messages JOIN topics ON messages.topic_id = topics.id WHERE "
                                   "topics.name = '/swarm/states' ORDER BY timestamp, messages.id;")) {
    std::vector<uint8_t> bytes;
    for (size_t k = 0; k + 1 < r[0].size(); k += 2)
      bytes.push_back(static_cast<uint8_t>(std::stoi(r[0].substr(k, 2), nullptr, 16)));
    DroneState s;
    ASSERT_TRUE(bag::decode_cdr(bytes, s));
    const auto it = sent_states.find({s.drone_id(), s.seq()});
    ASSERT_NE(it, sent_states.end()) << "a state nobody sent";
    // On the wire (and so in what an rmw_fastrtps subscriber hands rosbag2)
    // the serialized message is padded with zeros to a multiple of 4 bytes.
    std::vector<uint8_t> want = it->second;
    want.resize((want.size() + 3) / 4 * 4, 0);
    EXPECT_EQ(bytes, want) << "drone " << s.drone_id() << " seq " << s.seq() << ": " << bytes.size()
                           << " bytes recorded, " << it->second.size() << " serialized";
    padded += bytes.size() != it->second.size();
    ++compared;
  }
  EXPECT_GT(compared, 300u);
  std::printf("[record_test] %zu recorded states equal the published bytes (%zu with alignment padding)\n", compared,
              padded);
  sqlite3_close(db);

  // ---- metadata.yaml agrees with the db --------------------------------------
  const YAML::Node meta = YAML::LoadFile(bag_dir + "/metadata.yaml")["rosbag2_bagfile_information"];
  ASSERT_TRUE(meta.IsMap());
  const bag::BagReader reader(bag_dir);
  const auto from_db = reader.metadata_from_db();
  EXPECT_EQ(meta["version"].as<int>(), 5);
  EXPECT_EQ(meta["storage_identifier"].as<std::string>(), "sqlite3");
  EXPECT_EQ(meta["message_count"].as<uint64_t>(), from_db.message_count);
  EXPECT_EQ(meta["duration"]["nanoseconds"].as<int64_t>(), from_db.duration_ns);
  EXPECT_EQ(meta["starting_time"]["nanoseconds_since_epoch"].as<int64_t>(), from_db.starting_time_ns);
  for (const auto& t : meta["topics_with_message_count"])
    EXPECT_EQ(t["message_count"].as<std::string>(), topic[t["topic_metadata"]["name"].as<std::string>()][3])
        << t["topic_metadata"]["name"].as<std::string>();
  EXPECT_EQ(meta["relative_file_paths"][0].as<std::string>(), "flight_bag_0.db3");

  // ---- replay: the real filter on the recorded states and frames -------------
  const auto r = bag::replay_bag(reader, bag::load_replay_params(estimator_cfg));
  EXPECT_EQ(r.updates_applied, 2u * frames) << r.to_json().dump();
  EXPECT_EQ(r.detection_frames, frames);
  double diff = 0.0;
  ASSERT_EQ(live.drifts().size(), 3u);
  for (const auto& d : live.drifts())
    diff = std::max(diff, (r.drift.at(d.drone_id()) - Eigen::Vector3d(d.drift().x(), d.drift().y(), d.drift().z()))
                              .cwiseAbs()
                              .maxCoeff());
  EXPECT_LT(diff, 1e-6) << "replayed drift vs the live leader's last estimate";
  ASSERT_TRUE(r.comparison);
  EXPECT_LT(r.comparison->final_max_abs_diff, 1e-6);
  std::printf(
      "[record_test] %zu states, %zu frames, %llu drift estimates recorded; replay vs live: %.3g m "
      "(largest over the bag %.3g m)\n",
      compared, frames, static_cast<unsigned long long>(r.comparison->recorded_estimates), diff,
      r.comparison->max_abs_diff);

  // The CLI agrees (exit 0 within the tolerance, JSON on stdout).
  const size_t cli = group_.spawn("replay",
                                  {testing::swarmsight_binary(), "bag", "replay", bag_dir, "--config", estimator_cfg,
                                   "--json", "--tolerance", "1e-6"},
                                  {}, dir_ + "/replay.log");
  ASSERT_TRUE(testing::wait_until([&] { return exited(cli); }, 20s));
  EXPECT_EQ(group_.children()[cli].exit_code, 0) << testing::read_file(dir_ + "/replay.log");
  EXPECT_THAT(testing::read_file(dir_ + "/replay.log"), HasSubstr("\"updates_applied\":" + std::to_string(2 * frames)));
  // `swarmsight replay --bag` is the same replay.
  const size_t alias =
      group_.spawn("replay_bag", {testing::swarmsight_binary(), "replay", "--bag", bag_dir, "--config", estimator_cfg},
                   {}, dir_ + "/replay_bag.log");
  ASSERT_TRUE(testing::wait_until([&] { return exited(alias); }, 20s));
  EXPECT_EQ(group_.children()[alias].exit_code, 0) << testing::read_file(dir_ + "/replay_bag.log");
  const auto j = nlohmann::json::parse(testing::read_file(dir_ + "/replay_bag.log"));
  EXPECT_EQ(j["updates_applied"], 2 * frames);
  EXPECT_LT(j["recorded_drift"]["final_max_abs_diff_m"].get<double>(), 1e-6);
}

}  // namespace
}  // namespace swarmsight
