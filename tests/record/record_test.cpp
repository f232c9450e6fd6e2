// `swarmsight record` against a live swarm: a drift_estimator container (the
// leader), the test flying three drones over DDS (states, detection frames,
// odometry), and the recorder as its own process, stopped with SIGINT. Then
// the bag is checked the way rosbag2 reads it (sqlite3 tables, metadata.yaml
// counts, offered QoS) and byte for byte against what was published, and
// `swarmsight bag replay` must give the live leader's drift.
#include <signal.h>
#include <sqlite3.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "container_test.hpp"
#include "node_client.hpp"
#include "sqlite_rows.hpp"
#include "swarmsight/bag/bag.hpp"
#include "swarmsight/bag/bag_replay.hpp"
#include "swarmsight/bag/cdr.hpp"
#include "swarmsight/bag/mcap.hpp"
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

// The independent readers installed by the record_npm_readers fixture (npm ci).
std::string npm_modules() { return std::string(SWARMSIGHT_BINARY_DIR) + "/npm_readers/node_modules"; }
using testing::last_json;
using testing::node_binary;

visualization_msgs::msg::MarkerArray marker_array(int k) {
  visualization_msgs::msg::MarkerArray a;
  for (int i = 0; i < 2; ++i) {
    visualization_msgs::msg::Marker m;
    m.header().frame_id("swarm/odom");
    m.header().stamp(runtime::to_msg_time(100.0 + k));
    m.ns(i == 0 ? "ellipses" : "tasks");
    m.id(k * 10 + i);
    m.type(i == 0 ? 2 : 0);  // SPHERE, ARROW
    m.action(0);
    m.pose().position().x(0.5 * k);
    m.pose().position().y(-1.25 * i);
    m.pose().orientation().w(1.0);
    m.scale().x(0.3 + 0.01 * k);
    m.scale().y(0.2);
    m.scale().z(0.1);
    m.color().r(0.25f);
    m.color().a(0.75f);
    m.lifetime().sec(1);
    m.lifetime().nanosec(500000000u);
    m.frame_locked(i == 1);
    m.text("pair " + std::to_string(k));
    if (i == 1) {
      geometry_msgs::msg::Point p0, p1;
      p1.x(1.0 + k);
      p1.z(-0.5);
      m.points({p0, p1});
    }
    a.markers().push_back(m);
  }
  return a;
}

TEST_F(Record, ALiveSwarmIsRecordedAsARosbag2BagAndReplaysToTheLeadersDrift) {
  const Flight f;
  const std::string estimator_cfg = write_config(
      "estimator.yaml",
      "container: {leader: on, status_period_s: 0.5}\ncomponents:\n  - component: drift_estimator\n"
      "    params: {q_distance: [0.004, 0.004, 0.001], q_time: [1.0e-5, 1.0e-5, 1.0e-6], drift_rate_hz: 50}\n");
  start_drone(kLeaderId, estimator_cfg);
  // Two recorders of the same flight: sqlite3 (Humble layout) and MCAP (the default).
  const std::string bag_dir = dir_ + "/flight_bag";
  const size_t rec =
      group_.spawn("record", {testing::swarmsight_binary(), "record", "--storage", "sqlite3", "--out", bag_dir}, {},
                   dir_ + "/record.log");
  auto rec_log = [&] {
    return testing::read_file(dir_ + "/record.log") + testing::read_file(dir_ + "/record_mcap.log");
  };
  const std::string mcap_dir = dir_ + "/flight_mcap";
  const size_t rec_mcap = group_.spawn(
      "record_mcap",
      {testing::swarmsight_binary(), "record", "--out", mcap_dir, "--topics",
       "/swarm/states,/swarm/detections,/swarm/observation_tasks,/swarm/task_status,/swarm/drift,/swarm/leader,"
       "/swarm/markers,/drone_*/odometry"},
      {}, dir_ + "/record_mcap.log");

  testing::TestParticipant tp;
  testing::Injector<DroneState> states(tp, runtime::topics::kStates, QosPreset::kState);
  testing::Injector<DetectionArray> dets(tp, runtime::topics::kDetections, QosPreset::kEvent);
  testing::Injector<nav_msgs::msg::Odometry> odom(tp, "/drone_1/odometry", QosPreset::kViz);
  testing::Injector<visualization_msgs::msg::MarkerArray> markers(tp, runtime::topics::kMarkers, QosPreset::kViz);
  testing::Probe<DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  // The leader and both recorders listen before the flight starts.
  ASSERT_TRUE(
      testing::wait_until([&] { return states.matched() >= 3 && dets.matched() >= 3 && markers.matched() >= 1; }, 20s))
      << "matched states " << states.matched() << ", detections " << dets.matched() << "\n"
      << rec_log() << log_of(kLeaderId);

  // The flight: 120 steps of 20 Hz states, a frame every 10 steps; each step
  // waits for a new drift estimate (the leader publishes them at 50 Hz), which
  // paces the flight at about real time and lets the recorder discover
  // /drone_1/odometry (a glob in its default list) on the way.
  std::map<std::pair<uint32_t, uint64_t>, std::vector<uint8_t>> sent_states;
  std::map<uint64_t, std::vector<uint8_t>> sent_frames;
  std::map<int64_t, nav_msgs::msg::Odometry> sent_odom;  // by header stamp [ns]
  std::vector<visualization_msgs::msg::MarkerArray> sent_markers;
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
    o.child_frame_id("drone_1/base_link");
    o.pose().pose().position().x(f.p_vio(1, t).x());
    o.pose().pose().position().y(f.p_vio(1, t).y());
    o.pose().pose().orientation().z(std::sin(0.01 * k));
    o.pose().pose().orientation().w(std::cos(0.01 * k));
    for (size_t c = 0; c < 36; ++c) o.pose().covariance()[c] = c % 7 == 0 ? 0.01 * (1 + k) : 0.0;
    o.twist().twist().linear().x(1.0);
    o.twist().twist().angular().z(-0.05 * k);
    sent_odom[o.header().stamp().sec() * 1000000000LL + o.header().stamp().nanosec()] = o;
    odom.publish(o);
    if (k % 10 == 5) {
      sent_markers.push_back(marker_array(k));
      markers.publish(sent_markers.back());
    }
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
  // Drift goes out only with news or as the 1 s refresh (DriftSendPolicy): two more
  // messages mean a whole refresh after anything still pending.
  const size_t frames = sent_frames.size();
  const size_t n_before = drift.samples().size();
  ASSERT_TRUE(drift.wait_for([&](const auto& v) { return v.size() > n_before + 2; }, 5s));
  const DriftEstimate live = drift.samples().back();

  group_.signal(rec, SIGINT);
  group_.signal(rec_mcap, SIGINT);
  ASSERT_TRUE(testing::wait_until([&] { return exited(rec) && exited(rec_mcap); }, 20s)) << rec_log();
  EXPECT_EQ(group_.children()[rec].exit_code, 0) << rec_log();
  EXPECT_EQ(group_.children()[rec_mcap].exit_code, 0) << rec_log();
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

  // ---- the MCAP bag of the same flight ----------------------------------------
  const bag::BagReader mreader(mcap_dir);
  EXPECT_EQ(mreader.storage_identifier(), "mcap");
  EXPECT_TRUE(mreader.incomplete_files().empty()) << ::testing::PrintToString(mreader.incomplete_files());
  const auto mfiles = mreader.metadata_from_db();
  ASSERT_TRUE(mreader.metadata());
  const bag::BagMetadata& mmeta = *mreader.metadata();
  EXPECT_EQ(mmeta.version, 9);
  EXPECT_EQ(mmeta.message_count, mfiles.message_count);
  EXPECT_EQ(mmeta.duration_ns, mfiles.duration_ns);
  std::map<std::string, uint64_t> mcount;
  for (const auto& t : mfiles.topics) mcount[t.topic.name] = t.message_count;
  EXPECT_EQ(mcount["/swarm/detections"], frames);
  EXPECT_EQ(mcount["/swarm/markers"], sent_markers.size());
  EXPECT_GE(mcount["/swarm/states"], sent_states.size() * 95 / 100);
  EXPECT_GT(mcount["/drone_1/odometry"], 0u);
  // The replay of the MCAP bag agrees with the live leader as the sqlite3 one does.
  const auto mr = bag::replay_bag(mreader, bag::load_replay_params(estimator_cfg));
  EXPECT_EQ(mr.updates_applied, 2u * frames) << mr.to_json().dump();
  double mdiff = 0.0;
  for (const auto& d : live.drifts())
    mdiff = std::max(mdiff, (mr.drift.at(d.drone_id()) - Eigen::Vector3d(d.drift().x(), d.drift().y(), d.drift().z()))
                                .cwiseAbs()
                                .maxCoeff());
  EXPECT_LT(mdiff, 1e-6) << "MCAP replay vs the live leader's last estimate";
  ASSERT_TRUE(mr.comparison);
  EXPECT_LT(mr.comparison->final_max_abs_diff, 1e-6);
  std::printf("[record_test] MCAP bag: %llu messages, replay vs live %.3g m (largest over the bag %.3g m)\n",
              static_cast<unsigned long long>(mfiles.message_count), mdiff, mr.comparison->max_abs_diff);
  const size_t mcli = group_.spawn("replay_mcap",
                                   {testing::swarmsight_binary(), "bag", "replay", mcap_dir, "--config", estimator_cfg,
                                    "--json", "--tolerance", "1e-6"},
                                   {}, dir_ + "/replay_mcap.log");
  ASSERT_TRUE(testing::wait_until([&] { return exited(mcli); }, 20s));
  EXPECT_EQ(group_.children()[mcli].exit_code, 0) << testing::read_file(dir_ + "/replay_mcap.log");

  // ---- the MCAP file read by readers nobody here wrote --------------------------
  const std::string node = node_binary();
  if (node.empty() || !std::filesystem::exists(npm_modules() + "/@mcap/core")) {
    std::printf("[record_test] SKIP independent MCAP reader check: node or %s/@mcap/core absent (npm not installed)\n",
                npm_modules().c_str());
    return;
  }
  const size_t js = group_.spawn("mcap_reader_check",
                                 {node, std::string(SWARMSIGHT_SOURCE_DIR) + "/tests/record/mcap_reader_check.js",
                                  mcap_dir + "/flight_mcap_0.mcap", "/drone_1/odometry", "/swarm/markers"},
                                 {"NODE_PATH=" + npm_modules()}, dir_ + "/mcap_reader_check.log");
  ASSERT_TRUE(testing::wait_until([&] { return exited(js); }, 60s));
  const std::string js_log = testing::read_file(dir_ + "/mcap_reader_check.log");
  ASSERT_EQ(group_.children()[js].exit_code, 0) << js_log;
  const nlohmann::json fx = last_json(js_log);
  ASSERT_TRUE(fx.is_object()) << js_log;
  EXPECT_EQ(fx["header"]["profile"], "ros2");
  EXPECT_EQ(fx["statistics"]["messageCount"], std::to_string(mfiles.message_count));
  EXPECT_EQ(fx["chunkIndexes"], fx["statistics"]["chunkCount"]);
  EXPECT_GE(fx["chunkIndexes"].get<int>(), 2) << "a chunk per second of flight";
  EXPECT_EQ(fx["chunkCompression"], nlohmann::json::array({"zstd"}));
  EXPECT_EQ(fx["outOfOrder"], 0) << "the indexed reader yields log-time order";
  EXPECT_EQ(fx["decodeErrors"], nlohmann::json::array()) << fx["decodeErrors"].dump();
  EXPECT_EQ(fx["metadataIndexes"], nlohmann::json::array({"rosbag2"}));
  for (const auto& [topic, n] : mcount) {
    EXPECT_EQ(fx["statistics"]["channelMessageCounts"].value(topic, std::string("0")), std::to_string(n)) << topic;
    EXPECT_EQ(fx["read"].value(topic, 0u), n) << topic << " through the chunk and message indexes";
    EXPECT_EQ(fx["decoded"].value(topic, 0u), n) << topic << " decoded with the schema in the file";
  }
  for (const auto& ch : fx["channels"]) {
    EXPECT_EQ(ch["messageEncoding"], "cdr");
    EXPECT_TRUE(ch["metadata"].contains("offered_qos_profiles")) << ch.dump();
  }
  // Odometry: every decoded message equals the one published with its stamp.
  size_t odom_checked = 0;
  for (const auto& v : fx["messages"]["/drone_1/odometry"]) {
    const int64_t stamp =
        v["header"]["stamp"]["sec"].get<int64_t>() * 1000000000LL + v["header"]["stamp"]["nanosec"].get<int64_t>();
    const auto it = sent_odom.find(stamp);
    ASSERT_NE(it, sent_odom.end()) << "an odometry nobody sent: " << v.dump();
    const auto& o = it->second;
    EXPECT_EQ(v["header"]["frame_id"], o.header().frame_id());
    EXPECT_EQ(v["child_frame_id"], o.child_frame_id());
    EXPECT_EQ(v["pose"]["pose"]["position"]["x"].get<double>(), o.pose().pose().position().x());
    EXPECT_EQ(v["pose"]["pose"]["position"]["y"].get<double>(), o.pose().pose().position().y());
    EXPECT_EQ(v["pose"]["pose"]["orientation"]["z"].get<double>(), o.pose().pose().orientation().z());
    EXPECT_EQ(v["pose"]["pose"]["orientation"]["w"].get<double>(), o.pose().pose().orientation().w());
    ASSERT_EQ(v["pose"]["covariance"].size(), 36u);
    for (size_t c = 0; c < 36; ++c) EXPECT_EQ(v["pose"]["covariance"][c].get<double>(), o.pose().covariance()[c]);
    EXPECT_EQ(v["twist"]["twist"]["linear"]["x"].get<double>(), o.twist().twist().linear().x());
    EXPECT_EQ(v["twist"]["twist"]["angular"]["z"].get<double>(), o.twist().twist().angular().z());
    ++odom_checked;
  }
  EXPECT_EQ(odom_checked, mcount["/drone_1/odometry"]);
  // MarkerArray: all of them, in order, field for field.
  const auto& got_markers = fx["messages"]["/swarm/markers"];
  ASSERT_EQ(got_markers.size(), sent_markers.size());
  for (size_t a = 0; a < sent_markers.size(); ++a) {
    ASSERT_EQ(got_markers[a]["markers"].size(), sent_markers[a].markers().size());
    for (size_t i = 0; i < sent_markers[a].markers().size(); ++i) {
      const auto& m = sent_markers[a].markers()[i];
      const auto& v = got_markers[a]["markers"][i];
      EXPECT_EQ(v["header"]["frame_id"], m.header().frame_id());
      EXPECT_EQ(v["ns"], m.ns());
      EXPECT_EQ(v["id"], m.id());
      EXPECT_EQ(v["type"], m.type());
      EXPECT_EQ(v["action"], m.action());
      EXPECT_EQ(v["pose"]["position"]["x"].get<double>(), m.pose().position().x());
      EXPECT_EQ(v["pose"]["position"]["y"].get<double>(), m.pose().position().y());
      EXPECT_EQ(v["scale"]["x"].get<double>(), m.scale().x());
      EXPECT_EQ(v["color"]["r"].get<float>(), m.color().r());
      EXPECT_EQ(v["color"]["a"].get<float>(), m.color().a());
      EXPECT_EQ(v["lifetime"]["sec"], m.lifetime().sec());
      EXPECT_EQ(v["lifetime"]["nanosec"], m.lifetime().nanosec());
      EXPECT_EQ(v["frame_locked"], m.frame_locked());
      EXPECT_EQ(v["text"], m.text());
      ASSERT_EQ(v["points"].size(), m.points().size());
      for (size_t p = 0; p < m.points().size(); ++p) {
        EXPECT_EQ(v["points"][p]["x"].get<double>(), m.points()[p].x());
        EXPECT_EQ(v["points"][p]["z"].get<double>(), m.points()[p].z());
      }
    }
  }
  std::printf(
      "[record_test] @mcap/core indexed reader: %s messages in %d zstd chunks, every one decoded with the file's "
      "schemas; %zu odometry and %zu marker arrays equal what was published\n",
      fx["statistics"]["messageCount"].get<std::string>().c_str(), fx["chunkIndexes"].get<int>(), odom_checked,
      sent_markers.size());
}

TEST_F(Record, AnMcapBagOfASigkilledRecorderReadsUpToItsLastFlushedChunk) {
  const std::string bag_dir = dir_ + "/killed";
  const size_t rec =
      group_.spawn("record", {testing::swarmsight_binary(), "record", "--out", bag_dir}, {}, dir_ + "/record.log");
  auto rec_log = [&] { return testing::read_file(dir_ + "/record.log"); };
  testing::TestParticipant tp;
  testing::Injector<DroneState> states(tp, runtime::topics::kStates, QosPreset::kState);
  ASSERT_TRUE(testing::wait_until([&] { return states.matched() >= 1; }, 20s)) << rec_log();
  const Flight f;
  std::map<std::pair<uint32_t, uint64_t>, std::vector<uint8_t>> sent;
  // Publish at 20 Hz for 2 s (a sensor's rate, not a synchronisation: a
  // burst would overrun the recorder's keep-last reader), so the bag gets
  // chunks from two or more flushes; then stop.
  auto next = std::chrono::steady_clock::now();
  for (int k = 0; k < 40; ++k) {
    for (int i = 0; i < Flight::kN; ++i) {
      const DroneState s = f.state(i, f.t0 + k * f.dt, static_cast<uint64_t>(k));
      sent[{s.drone_id(), s.seq()}] = bag::encode_cdr(s);
      states.publish(s);
    }
    next += 50ms;
    std::this_thread::sleep_until(next);
  }
  // Every message is in the file once two progress lines in a row show the
  // same total: each line follows a flush, and the total no longer grows.
  const std::regex progress(R"(\[record\] \d+ s, (\d+) msgs)");
  uint64_t flushed = 0;
  ASSERT_TRUE(testing::wait_until(
      [&] {
        std::vector<uint64_t> totals;
        const std::string l = rec_log();
        for (auto it = std::sregex_iterator(l.begin(), l.end(), progress); it != std::sregex_iterator(); ++it)
          totals.push_back(std::stoull((*it)[1]));
        if (totals.size() < 2 || totals.back() == 0 || totals.back() != totals[totals.size() - 2]) return false;
        flushed = totals.back();
        return true;
      },
      10s))
      << rec_log();
  group_.signal(rec, SIGKILL);
  ASSERT_TRUE(testing::wait_until([&] { return exited(rec); }, 10s));
  EXPECT_FALSE(std::filesystem::exists(bag_dir + "/metadata.yaml")) << "killed: no metadata.yaml";

  const bag::BagReader r(bag_dir);
  EXPECT_EQ(r.storage_identifier(), "mcap");
  ASSERT_EQ(r.incomplete_files().size(), 1u);
  EXPECT_THAT(r.incomplete_files()[0], HasSubstr("did not close"));
  const auto m = r.metadata_from_db();
  EXPECT_EQ(m.message_count, flushed) << "every message of every flushed chunk, nothing else";
  EXPECT_GT(flushed, sent.size() / 2) << "most best-effort states reach a recorder on loopback";
  size_t equal = 0;
  r.for_each({runtime::topics::kStates}, [&](const bag::BagMessage& msg) {
    DroneState s;
    EXPECT_TRUE(bag::decode_cdr(msg.data, s));
    const auto it = sent.find({s.drone_id(), s.seq()});
    EXPECT_NE(it, sent.end());
    if (it != sent.end()) {
      std::vector<uint8_t> want = it->second;
      want.resize((want.size() + 3) / 4 * 4, 0);
      equal += msg.data == want;
    }
    return true;
  });
  EXPECT_EQ(equal, flushed);
  // `bag info` lists it, with the note; `bag replay` runs on it.
  const size_t info =
      group_.spawn("info", {testing::swarmsight_binary(), "bag", "info", bag_dir}, {}, dir_ + "/info.log");
  ASSERT_TRUE(testing::wait_until([&] { return exited(info); }, 20s));
  const std::string info_log = testing::read_file(dir_ + "/info.log");
  EXPECT_EQ(group_.children()[info].exit_code, 0) << info_log;
  EXPECT_THAT(info_log, HasSubstr("Messages:          " + std::to_string(flushed)));
  EXPECT_THAT(info_log, HasSubstr("read up to its last complete chunk"));
  const size_t rp = group_.spawn("replay", {testing::swarmsight_binary(), "bag", "replay", bag_dir, "--json"}, {},
                                 dir_ + "/replay.log");
  ASSERT_TRUE(testing::wait_until([&] { return exited(rp); }, 20s));
  EXPECT_EQ(group_.children()[rp].exit_code, 0) << testing::read_file(dir_ + "/replay.log");
  EXPECT_EQ(last_json(testing::read_file(dir_ + "/replay.log"))["states"], flushed);
  std::printf("[record_test] SIGKILLed MCAP recorder: %llu of %zu published states read back from its chunks\n",
              static_cast<unsigned long long>(flushed), sent.size());
}

}  // namespace
}  // namespace swarmsight

namespace swarmsight {
namespace {

std::string ros2_bags_dir() {
  if (const char* env = std::getenv("SWARMSIGHT_SHARED_DIR")) return std::string(env) + "/data/ros2_bags";
  return std::string(SWARMSIGHT_SOURCE_DIR) + "/../shared/data/ros2_bags";
}

TEST_F(Record, BagInfoPrintsEveryRealRos2BagAsItsMetadataStates) {
  const std::string root = ros2_bags_dir();
  if (!std::filesystem::exists(root)) GTEST_SKIP() << root << " is absent (the shared data set): nothing to read";
  for (const char* name : {"sqlite3_talker", "mcap_talker", "sqlite3_cdr_test", "mcap_cdr_test"}) {
    SCOPED_TRACE(name);
    const std::string bag = root + "/" + name;
    const size_t h =
        group_.spawn(name, {testing::swarmsight_binary(), "bag", "info", bag}, {}, dir_ + "/" + name + ".log");
    ASSERT_TRUE(testing::wait_until([&] { return exited(h); }, 20s));
    const std::string out = testing::read_file(dir_ + "/" + name + ".log");
    ASSERT_EQ(group_.children()[h].exit_code, 0) << out;
    // The expectation straight from metadata.yaml (yaml-cpp, not our parser).
    const YAML::Node m = YAML::LoadFile(bag + "/metadata.yaml")["rosbag2_bagfile_information"];
    EXPECT_THAT(out, HasSubstr("Storage id:        " + m["storage_identifier"].as<std::string>()));
    EXPECT_THAT(out, HasSubstr("Messages:          " + m["message_count"].as<std::string>() + "\n"));
    char dur[64];
    std::snprintf(dur, sizeof dur, "Duration:          %.9f s", m["duration"]["nanoseconds"].as<int64_t>() * 1e-9);
    EXPECT_THAT(out, HasSubstr(dur));
    for (const auto& t : m["topics_with_message_count"]) {
      const std::string topic = t["topic_metadata"]["name"].as<std::string>();
      const std::regex line("Topic: " + topic + " +\\| Type: " + t["topic_metadata"]["type"].as<std::string>() +
                            " +\\| Count: " + t["message_count"].as<std::string>() + " ");
      EXPECT_TRUE(std::regex_search(out, line)) << topic << "\n" << out;
    }
    EXPECT_THAT(out, ::testing::Not(HasSubstr("Note:"))) << "the files agree with the metadata";
  }
}

}  // namespace
}  // namespace swarmsight
