// The bag format against what rosbag2 (Humble's sqlite3 storage, metadata
// version 5) reads: table layout, its own read queries, the metadata YAML keys
// its decoder requires, and CDR payloads that deserialize back.
#include "swarmsight/bag/bag.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "sqlite_rows.hpp"
#include "swarmsight/bag/cdr.hpp"
#include "swarmsight/runtime/clock.hpp"

namespace swarmsight::bag {
namespace {

namespace fs = std::filesystem;
using swarmsight::testing::sqlite_rows;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::string fresh_dir(const std::string& tag) {
  const fs::path p = fs::temp_directory_path() / ("swarmsight_bag_test_" + std::to_string(getpid()) + "_" + tag);
  fs::remove_all(p);
  return p.string();
}

swarmsight_msgs::msg::DroneState state(uint32_t id, uint64_t seq, double t) {
  swarmsight_msgs::msg::DroneState s;
  s.header().stamp(runtime::to_msg_time(t));
  s.header().frame_id("drone_" + std::to_string(id) + "/odom");
  s.drone_id(id);
  s.seq(seq);
  s.pose().position().x(1.0 + seq);
  s.pose().position().y(-2.5);
  s.pose().position().z(0.75);
  s.pose().orientation().w(1.0);
  s.velocity().x(0.5);
  s.yaw(0.25);
  s.flight_yaw(-0.125);
  s.can_lead(id % 2 == 0);
  return s;
}

std::vector<std::string> columns(sqlite3* db, const std::string& table) {
  std::vector<std::string> out;
  for (const auto& r : sqlite_rows(db, "PRAGMA table_info(" + table + ");")) out.push_back(r[1] + " " + r[2]);
  return out;
}

struct Written {
  std::string dir;
  std::vector<std::vector<uint8_t>> states;  // payloads in write order
};

Written write_sample_bag(const std::string& tag) {
  Written w;
  w.dir = fresh_dir(tag);
  BagWriter bw(w.dir);
  const int states = bw.add_topic({"/swarm/states", "swarmsight_msgs/msg/DroneState", "cdr",
                                   offered_qos_yaml({QosProfile{1, 1, 2, 2, -1, 500000000, 1, -1}})});
  const int drift = bw.add_topic({"/swarm/drift", "swarmsight_msgs/msg/DriftEstimate", "cdr", ""});
  bw.add_topic({"/swarm/leader", "swarmsight_msgs/msg/LeaderState", "cdr", ""});  // no messages
  const int64_t t0 = 1700000000123456789LL;
  for (uint64_t k = 0; k < 5; ++k) {
    w.states.push_back(encode_cdr(state(static_cast<uint32_t>(k % 2 + 1), k, 100.0 + 0.05 * k)));
    bw.write(states, t0 + static_cast<int64_t>(k) * 50000000, w.states.back().data(), w.states.back().size());
  }
  swarmsight_msgs::msg::DriftEstimate d;
  d.leader_id(2);
  d.seq(1);
  const auto bytes = encode_cdr(d);
  bw.write(drift, t0 + 10, bytes.data(), bytes.size());
  bw.flush();
  bw.write(drift, t0 + 300000000, bytes.data(), bytes.size());
  bw.close();
  return w;
}

TEST(BagWriter, WritesRosbag2HumbleTablesAndRosbag2ReadQueriesWork) {
  const auto w = write_sample_bag("schema");
  const std::string db_path = w.dir + "/" + fs::path(w.dir).filename().string() + "_0.db3";
  ASSERT_TRUE(fs::exists(db_path)) << db_path;
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);

  // Exactly rosbag2's CREATE TABLE columns (sqlite_storage.cpp, schema 3).
  EXPECT_THAT(columns(db, "schema"), ElementsAre("schema_version INTEGER", "ros_distro TEXT"));
  EXPECT_THAT(columns(db, "metadata"), ElementsAre("id INTEGER", "metadata_version INTEGER", "metadata TEXT"));
  EXPECT_THAT(columns(db, "topics"), ElementsAre("id INTEGER", "name TEXT", "type TEXT", "serialization_format TEXT",
                                                 "offered_qos_profiles TEXT"));
  EXPECT_THAT(columns(db, "messages"), ElementsAre("id INTEGER", "topic_id INTEGER", "timestamp INTEGER", "data BLOB"));
  EXPECT_EQ(sqlite_rows(db, "SELECT name FROM sqlite_master WHERE type='index' AND name='timestamp_idx';").size(), 1u);
  EXPECT_EQ(sqlite_rows(db, "SELECT schema_version, ros_distro FROM schema;"),
            (std::vector<std::vector<std::string>>{{"3", "humble"}}));

  // rosbag2's reader query (prepare_for_reading) and its metadata query (read_metadata).
  const auto msgs = sqlite_rows(db,
                                "SELECT data, timestamp, topics.name, messages.id FROM messages JOIN topics ON "
                                "messages.topic_id = topics.id WHERE (((timestamp = 0) AND (messages.id >= 0)) OR "
                                "(timestamp > 0)) ORDER BY messages.timestamp ASC, messages.id ASC;");
  ASSERT_EQ(msgs.size(), 7u);
  EXPECT_EQ(msgs[0][2], "/swarm/states");
  EXPECT_EQ(msgs[1][2], "/swarm/drift");  // t0 + 10 ns sorts before the second state
  const auto counts =
      sqlite_rows(db,
                  "SELECT messages.topic_id, name, type, serialization_format, COUNT(messages.id), "
                  "MIN(messages.timestamp), MAX(messages.timestamp), offered_qos_profiles FROM messages "
                  "JOIN topics on topics.id = messages.topic_id GROUP BY topics.name;");
  ASSERT_EQ(counts.size(), 2u);
  for (const auto& r : counts) {
    if (r[1] == "/swarm/states") {
      EXPECT_EQ(r[2], "swarmsight_msgs/msg/DroneState");
      EXPECT_EQ(r[3], "cdr");
      EXPECT_EQ(r[4], "5");
    } else {
      EXPECT_EQ(r[1], "/swarm/drift");
      EXPECT_EQ(r[4], "2");
    }
  }
  // The metadata row (rosbag2 >= schema 3 decodes it when metadata.yaml is gone).
  const auto meta = sqlite_rows(db, "SELECT metadata_version, metadata FROM metadata ORDER BY id;");
  ASSERT_EQ(meta.size(), 1u);
  EXPECT_EQ(meta[0][0], "5");
  const YAML::Node m = YAML::Load(meta[0][1]);
  EXPECT_EQ(m["message_count"].as<uint64_t>(), 7u);
  sqlite3_close(db);
}

TEST(BagWriter, MetadataYamlHasEveryKeyRosbag2Version5DecodesAndMatchesTheDb) {
  const auto w = write_sample_bag("metadata");
  const YAML::Node root = YAML::LoadFile(w.dir + "/metadata.yaml");
  const YAML::Node n = root["rosbag2_bagfile_information"];
  ASSERT_TRUE(n.IsMap());
  // rosbag2_storage/yaml.hpp convert<BagMetadata>::decode for version 5.
  EXPECT_EQ(n["version"].as<int>(), 5);
  EXPECT_EQ(n["storage_identifier"].as<std::string>(), "sqlite3");
  EXPECT_EQ(n["duration"]["nanoseconds"].as<uint64_t>(), 300000000u);
  EXPECT_EQ(n["starting_time"]["nanoseconds_since_epoch"].as<uint64_t>(), 1700000000123456789ULL);
  EXPECT_EQ(n["message_count"].as<uint64_t>(), 7u);
  EXPECT_EQ(n["compression_format"].as<std::string>(), "");
  EXPECT_EQ(n["compression_mode"].as<std::string>(), "");
  const std::string file = fs::path(w.dir).filename().string() + "_0.db3";
  EXPECT_EQ(n["relative_file_paths"].as<std::vector<std::string>>(), std::vector<std::string>{file});
  ASSERT_EQ(n["files"].size(), 1u);
  EXPECT_EQ(n["files"][0]["path"].as<std::string>(), file);
  EXPECT_EQ(n["files"][0]["message_count"].as<uint64_t>(), 7u);
  EXPECT_EQ(n["files"][0]["duration"]["nanoseconds"].as<uint64_t>(), 300000000u);
  EXPECT_EQ(n["files"][0]["starting_time"]["nanoseconds_since_epoch"].as<uint64_t>(), 1700000000123456789ULL);
  ASSERT_EQ(n["topics_with_message_count"].size(), 3u);
  std::map<std::string, uint64_t> counts;
  for (const auto& t : n["topics_with_message_count"]) {
    const auto tm = t["topic_metadata"];
    counts[tm["name"].as<std::string>()] = t["message_count"].as<uint64_t>();
    EXPECT_EQ(tm["serialization_format"].as<std::string>(), "cdr");
    EXPECT_THAT(tm["type"].as<std::string>(), HasSubstr("swarmsight_msgs/msg/"));
    (void)tm["offered_qos_profiles"].as<std::string>();  // required (a string) from version 4 on
  }
  EXPECT_EQ(counts, (std::map<std::string, uint64_t>{{"/swarm/states", 5}, {"/swarm/drift", 2}, {"/swarm/leader", 0}}));

  // Our reader agrees with the file and with the db.
  const BagReader r(w.dir);
  ASSERT_TRUE(r.metadata());
  EXPECT_EQ(r.metadata()->message_count, r.metadata_from_db().message_count);
  EXPECT_EQ(r.metadata_from_db().duration_ns, 300000000);
  EXPECT_EQ(r.schema_version(), 3);
}

TEST(BagWriter, OfferedQosIsTheYamlSequenceRosbag2Decodes) {
  const std::string y = offered_qos_yaml({QosProfile{1, 1, 2, 2, -1, 500000000, 1, -1}, QosProfile{}});
  const YAML::Node n = YAML::Load(y);
  ASSERT_TRUE(n.IsSequence());
  ASSERT_EQ(n.size(), 2u);
  EXPECT_EQ(n[0]["history"].as<int>(), 1);
  EXPECT_EQ(n[0]["depth"].as<int>(), 1);
  EXPECT_EQ(n[0]["reliability"].as<int>(), 2);
  EXPECT_EQ(n[0]["durability"].as<int>(), 2);
  EXPECT_EQ(n[0]["deadline"]["sec"].as<uint64_t>(), 9223372036u);  // rmw's infinite
  EXPECT_EQ(n[0]["deadline"]["nsec"].as<uint64_t>(), 854775807u);
  EXPECT_EQ(n[0]["lifespan"]["sec"].as<uint64_t>(), 0u);
  EXPECT_EQ(n[0]["lifespan"]["nsec"].as<uint64_t>(), 500000000u);
  EXPECT_EQ(n[0]["liveliness"].as<int>(), 1);
  EXPECT_EQ(n[0]["liveliness_lease_duration"]["sec"].as<uint64_t>(), 9223372036u);
  EXPECT_FALSE(n[0]["avoid_ros_namespace_conventions"].as<bool>());
  EXPECT_EQ(n[1]["reliability"].as<int>(), 1);
  EXPECT_EQ(offered_qos_yaml({}), "");
}

TEST(BagReader, PayloadsAreTheCdrBytesWithEncapsulationAndDeserializeBack) {
  const auto w = write_sample_bag("payload");
  const BagReader r(w.dir);
  std::vector<std::vector<uint8_t>> got;
  r.for_each({"/swarm/states"}, [&](const BagMessage& m) {
    got.push_back(m.data);
    return true;
  });
  ASSERT_EQ(got, w.states);
  // CDR little endian encapsulation, as rmw_fastrtps hands a serialized message to rosbag2.
  EXPECT_THAT(std::vector<uint8_t>(got[0].begin(), got[0].begin() + 4), ElementsAre(0x00, 0x01, 0x00, 0x00));
  swarmsight_msgs::msg::DroneState back;
  ASSERT_TRUE(decode_cdr(got[3], back));
  EXPECT_EQ(back, state(2, 3, 100.15));
  EXPECT_FALSE(decode_cdr(std::vector<uint8_t>(got[3].begin(), got[3].begin() + 10), back)) << "truncated";
}

TEST(BagReader, ReadsAFolderWithoutMetadataYamlAndASingleDb3) {
  const auto w = write_sample_bag("nometa");
  fs::remove(w.dir + "/metadata.yaml");
  const BagReader r(w.dir);
  EXPECT_FALSE(r.metadata());
  EXPECT_EQ(r.metadata_from_db().message_count, 7u);
  const BagReader single(r.files().at(0));
  EXPECT_EQ(single.topics().size(), 3u);
  size_t n = 0;
  single.for_each({}, [&](const BagMessage&) { return ++n < 3; });
  EXPECT_EQ(n, 3u) << "for_each stops when the callback returns false";
}

TEST(BagErrors, NameTheFileAndTheProblem) {
  const std::string dir = fresh_dir("errors");
  EXPECT_THAT([&] { BagReader r(dir + "/nope"); }, ::testing::ThrowsMessage<BagError>(HasSubstr("no such bag")));
  fs::create_directories(dir + "/full");
  std::ofstream(dir + "/full/x") << "x";
  EXPECT_THAT([&] { BagWriter w(dir + "/full"); }, ::testing::ThrowsMessage<BagError>(HasSubstr("not empty")));
  std::ofstream(dir + "/full/fake.db3") << "this is not sqlite";
  EXPECT_THAT([&] { BagReader r(dir + "/full"); }, ::testing::ThrowsMessage<BagError>(HasSubstr("fake.db3")));
  fs::create_directories(dir + "/badmeta");
  std::ofstream(dir + "/badmeta/metadata.yaml") << "rosbag2_bagfile_information: {version: 5}\n";
  EXPECT_THAT([&] { BagReader r(dir + "/badmeta"); },
              ::testing::ThrowsMessage<BagError>(HasSubstr("missing key 'storage_identifier'")));
  BagWriter w(dir + "/dup");
  w.add_topic({"/a", "std_msgs/msg/String", "cdr", ""});
  EXPECT_THAT(
      [&] {
        w.add_topic({"/a", "std_msgs/msg/Header", "cdr", ""});
      },
      ::testing::ThrowsMessage<BagError>(HasSubstr("registered as std_msgs/msg/String")));
}

}  // namespace
}  // namespace swarmsight::bag

namespace swarmsight::bag {
namespace {

// The recorder writes every sample from DDS threads under one mutex: the bag
// must take far more than a swarm sends (100 drones x 20 Hz states = 2000/s).
TEST(BagErrors, AMetadataFileOfAnotherShapeIsABagErrorNotAYamlException) {
  // Found by tests/fuzz/bag_reader_fuzz.cpp: a scalar metadata.yaml (or a
  // scalar where a map belongs) threw YAML::BadSubscript out of `bag info`.
  for (const char* text : {"just text", "rosbag2_bagfile_information: {version: 5, duration: 3}",
                           "rosbag2_bagfile_information: {topics_with_message_count: [7]}"})
    EXPECT_THAT([&] { BagMetadata::from_file_text(text, "metadata.yaml"); },
                ::testing::ThrowsMessage<BagError>(HasSubstr("metadata.yaml")))
        << text;
}

TEST(BagWriter, WritesTensOfThousandsOfStateSizedMessagesPerSecond) {
  const std::string dir = fresh_dir("throughput");
  BagWriter w(dir);
  const int id = w.add_topic({"/swarm/states", "swarmsight_msgs/msg/DroneState", "cdr", ""});
  const auto bytes = encode_cdr(state(1, 1, 100.0));
  const int n = 50000;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < n; ++k) {
    w.write(id, 1700000000000000000LL + k * 1000LL, bytes.data(), bytes.size());
    if (k % 5000 == 4999) w.flush();  // the recorder commits about once a second
  }
  w.close();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[bag_test] %d messages of %zu bytes in %.3f s: %.0f msg/s\n", n, bytes.size(), s, n / s);
  EXPECT_GT(n / s, 20000.0);
  EXPECT_EQ(BagReader(dir).metadata_from_db().message_count, static_cast<uint64_t>(n));
}

}  // namespace
}  // namespace swarmsight::bag
