// MCAP storage: the file format (mcap.hpp) read back record by record, cut at
// every byte (a killed recorder), damaged; the bag writer's MCAP bags
// (metadata.yaml version 9, the rosbag2 metadata record, message definitions);
// and the bags real ROS 2 wrote (../shared/data/ros2_bags) read by BagReader
// with the counts and durations their metadata.yaml states.
#include "swarmsight/bag/mcap.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "swarmsight/bag/bag.hpp"
#include "swarmsight/bag/cdr.hpp"
#include "swarmsight/ros2/message_definitions.hpp"
#include "swarmsight/runtime/clock.hpp"

namespace swarmsight::bag {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string fresh(const std::string& tag) {
  const fs::path p = fs::temp_directory_path() / ("swarmsight_mcap_test_" + std::to_string(getpid()) + "_" + tag);
  fs::remove_all(p);
  return p.string();
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct Sent {
  uint16_t channel;
  uint64_t t;
  std::string bytes;
};

/// A file of `n` messages on two channels, small chunks so there are several.
std::vector<Sent> write_file(const std::string& path, mcap::Compression c, int n, uint64_t chunk_size = 600) {
  mcap::WriterOptions o;
  o.compression = c;
  o.chunk_size = chunk_size;
  mcap::Writer w(path, o);
  const uint16_t s = w.add_schema("std_msgs/msg/String", "ros2msg", "string data\n");
  const uint16_t a = w.add_channel(s, "/a", "cdr", {{"offered_qos_profiles", ""}});
  const uint16_t b = w.add_channel(s, "/b", "cdr", {});
  w.add_channel(s, "/never", "cdr", {});  // a topic without messages is still listed
  std::vector<Sent> sent;
  for (int i = 0; i < n; ++i) {
    std::string bytes = "payload " + std::to_string(i) + std::string(static_cast<size_t>(i % 7), 'x');
    const uint16_t ch = i % 3 ? a : b;
    const uint64_t t = 1000000000ull + 1000ull * i;
    w.write(ch, 0, t, t, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    sent.push_back({ch, t, bytes});
  }
  w.add_metadata("rosbag2", {{"serialized_metadata", "x: 1\n"}});
  w.close();
  return sent;
}

std::vector<Sent> read_all(mcap::Reader& r, mcap::ScanResult* res = nullptr) {
  std::vector<Sent> got;
  const auto s = r.scan([&](const mcap::Channel& ch, const mcap::Message& m) {
    got.push_back({ch.id, m.log_time, std::string(reinterpret_cast<const char*>(m.data), m.size)});
    return true;
  });
  if (res) *res = s;
  return got;
}

TEST(Mcap, Crc32IsTheIsoHdlcOne) {
  const std::string s = "123456789";
  EXPECT_EQ(mcap::crc32(reinterpret_cast<const uint8_t*>(s.data()), s.size()), 0xCBF43926u);
}

class McapCompression : public ::testing::TestWithParam<mcap::Compression> {};

TEST_P(McapCompression, WrittenMessagesReadBackInOrderWithSchemasChannelsAndMetadata) {
  const std::string path = fresh("rt") + ".mcap";
  const auto sent = write_file(path, GetParam(), 200);
  const std::string bytes = slurp(path);
  EXPECT_THAT(bytes, StartsWith(std::string("\x89MCAP0\r\n", 8)));
  EXPECT_EQ(bytes.substr(bytes.size() - 8), std::string("\x89MCAP0\r\n", 8));
  mcap::Reader r(path);
  EXPECT_EQ(r.profile(), "ros2");
  EXPECT_EQ(r.library(), "swarmsight");
  mcap::ScanResult res;
  const auto got = read_all(r, &res);
  EXPECT_TRUE(res.complete) << res.problem;
  EXPECT_FALSE(res.truncated);
  EXPECT_GT(res.chunks, 5u) << "600-byte chunks";
  ASSERT_EQ(got.size(), sent.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].channel, sent[i].channel);
    EXPECT_EQ(got[i].t, sent[i].t);
    EXPECT_EQ(got[i].bytes, sent[i].bytes);
  }
  ASSERT_EQ(r.schemas().size(), 1u);
  EXPECT_EQ(r.schemas().at(1).name, "std_msgs/msg/String");
  EXPECT_EQ(r.schemas().at(1).encoding, "ros2msg");
  EXPECT_EQ(r.schemas().at(1).data, "string data\n");
  ASSERT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.channels().at(3).topic, "/never");
  EXPECT_EQ(r.channels().at(1).metadata.count("offered_qos_profiles"), 1u);
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].first, "rosbag2");
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, McapCompression,
                         ::testing::Values(mcap::Compression::kZstd, mcap::Compression::kLz4, mcap::Compression::kNone),
                         [](const ::testing::TestParamInfo<mcap::Compression>& i) {
                           const std::string n = mcap::compression_name(i.param);
                           return n.empty() ? std::string("none") : n;
                         });

TEST(Mcap, ZstdChunksAreSmallerThanTheRecords) {
  const std::string a = fresh("z") + ".mcap", b = fresh("n") + ".mcap";
  write_file(a, mcap::Compression::kZstd, 500, 1 << 20);
  write_file(b, mcap::Compression::kNone, 500, 1 << 20);
  EXPECT_LT(fs::file_size(a), fs::file_size(b) / 2);
  fs::remove(a);
  fs::remove(b);
}

void check_every_cut(mcap::Compression c, size_t stride) {
  // A killed writer leaves a prefix of the file. Every prefix must read
  // without error, giving the messages of the chunks wholly inside it.
  const std::string path = fresh("cut") + ".mcap";
  const auto sent = write_file(path, c, 60, 300);
  const std::string bytes = slurp(path);
  mcap::Reader full(path);
  mcap::ScanResult fr;
  read_all(full, &fr);
  ASSERT_GE(fr.chunks, 4u);
  const std::string cut = fresh("cut_prefix") + ".mcap";
  std::set<size_t> counts;
  size_t last = 0;
  for (size_t n = 8 + 9 + 8 + 14; n < bytes.size(); n += stride) {  // past magic + Header("ros2", "swarmsight")
    if (n % 97 == 0) {  // now and then a real file of that length, not only the length limit
      std::ofstream f(cut, std::ios::binary | std::ios::trunc);
      f.write(bytes.data(), static_cast<std::streamsize>(n));
    }
    mcap::Reader r(n % 97 == 0 ? cut : path, n % 97 == 0 ? UINT64_MAX : n);
    mcap::ScanResult res;
    const auto got = read_all(r, &res);
    ASSERT_GE(got.size(), last) << "fewer messages from a longer prefix (" << n << " bytes)";
    last = got.size();
    for (size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i].bytes, sent[i].bytes) << n << " bytes, message " << i;
    counts.insert(got.size());
    if (!res.complete) {
      EXPECT_TRUE(res.truncated) << n << ": " << res.problem;
      EXPECT_LE(res.valid_bytes, n);
    }
  }
  // The counts seen are the chunk boundaries only: 0 and one per chunk.
  if (stride == 1) EXPECT_EQ(counts.size(), fr.chunks + 1);
  EXPECT_LE(counts.size(), fr.chunks + 1);
  EXPECT_EQ(*counts.rbegin(), sent.size());
  fs::remove(path);
  fs::remove(cut);
}

TEST(Mcap, AFileCutAtAnyByteReadsExactlyItsCompleteChunks) {
  check_every_cut(mcap::Compression::kNone, 1);
  check_every_cut(mcap::Compression::kZstd, 1);  // zstd frames cut short too
}

TEST(Mcap, ADamagedChunkStopsTheScanWithTheReasonAfterTheGoodOnes) {
  const std::string path = fresh("bad") + ".mcap";
  const auto sent = write_file(path, mcap::Compression::kNone, 60, 300);
  std::string bytes = slurp(path);
  // Flip a byte of the payload of message 40 (inside a later chunk).
  const size_t at = bytes.find(sent[40].bytes);
  ASSERT_NE(at, std::string::npos);
  bytes[at] ^= 0x5a;
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << bytes;
  }
  mcap::Reader r(path);
  mcap::ScanResult res;
  const auto got = read_all(r, &res);
  EXPECT_FALSE(res.complete);
  EXPECT_THAT(res.problem, HasSubstr("fails its CRC"));
  EXPECT_LT(got.size(), 40u);
  EXPECT_GT(got.size(), 0u);
  fs::remove(path);
}

TEST(Mcap, NotAnMcapFileIsAnErrorNamingTheFile) {
  const std::string path = fresh("junk") + ".mcap";
  {
    std::ofstream f(path);
    f << "hello, not mcap";
  }
  try {
    mcap::Reader r(path);
    FAIL() << "no error";
  } catch (const mcap::McapError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr("not an MCAP file"));
  }
  fs::remove(path);
}

// ---- the bag writer's MCAP storage ------------------------------------------

swarmsight_msgs::msg::DroneState state(uint32_t id, uint64_t seq) {
  swarmsight_msgs::msg::DroneState s;
  s.header().stamp(runtime::to_msg_time(10.0 + 0.05 * seq));
  s.header().frame_id("drone_" + std::to_string(id) + "/odom");
  s.drone_id(id);
  s.seq(seq);
  s.pose().position().x(1.0 + seq);
  s.pose().orientation().w(1.0);
  return s;
}

TEST(McapBag, WritesRosbag2JazzyLayoutWithDefinitionsAndReadsBack) {
  const std::string dir = fresh("bag") + "/flight";
  BagWriter w(dir, kStorageMcap);
  EXPECT_EQ(w.db_path(), dir + "/flight_0.mcap");
  QosProfile be;
  be.reliability = 2;
  be.lifespan_ns = 500000000;
  const int states = w.add_topic({"/swarm/states", "swarmsight_msgs/msg/DroneState", "cdr", offered_qos_yaml({be})});
  const int odom = w.add_topic({"/drone_1/odometry", "nav_msgs/msg/Odometry", "cdr", ""});
  const int unknown = w.add_topic({"/other", "other_pkg/msg/Thing", "cdr", ""});
  std::vector<std::vector<uint8_t>> sent;
  for (uint64_t k = 0; k < 50; ++k) {
    sent.push_back(encode_cdr(state(1 + k % 2, k)));
    w.write(states, 1000000000 + 1000000 * static_cast<int64_t>(k), sent.back().data(), sent.back().size());
    if (k % 10 == 0) w.flush();
  }
  nav_msgs::msg::Odometry o;
  o.header().frame_id("drone_1/odom");
  const auto ob = encode_cdr(o);
  w.write(odom, 1000000000 + 25000000, ob.data(), ob.size());  // out of log-time order
  const std::vector<uint8_t> junk = {0, 1, 0, 0, 42, 42, 42, 42};
  w.write(unknown, 1000000000 + 60000000, junk.data(), junk.size());
  const BagMetadata m = w.close();
  EXPECT_EQ(m.version, 9);
  EXPECT_EQ(m.storage_identifier, "mcap");

  // metadata.yaml: what Jazzy's rosbag2 writes for MCAP (version 9).
  const YAML::Node y = YAML::LoadFile(dir + "/metadata.yaml")["rosbag2_bagfile_information"];
  EXPECT_EQ(y["version"].as<int>(), 9);
  EXPECT_EQ(y["storage_identifier"].as<std::string>(), "mcap");
  EXPECT_EQ(y["ros_distro"].as<std::string>(), "jazzy");
  EXPECT_EQ(y["message_count"].as<uint64_t>(), 52u);
  EXPECT_EQ(y["duration"]["nanoseconds"].as<int64_t>(), 60000000);
  EXPECT_EQ(y["relative_file_paths"][0].as<std::string>(), "flight_0.mcap");
  EXPECT_EQ(y["files"][0]["message_count"].as<uint64_t>(), 52u);
  EXPECT_TRUE(y["custom_data"]);
  const YAML::Node t0 = y["topics_with_message_count"][0];
  EXPECT_EQ(t0["topic_metadata"]["name"].as<std::string>(), "/swarm/states");
  EXPECT_EQ(t0["message_count"].as<uint64_t>(), 50u);
  EXPECT_EQ(t0["topic_metadata"]["type_description_hash"].as<std::string>(), "");
  const YAML::Node q = t0["topic_metadata"]["offered_qos_profiles"];
  ASSERT_TRUE(q.IsSequence()) << "version 9 keeps the QoS as a YAML list";
  EXPECT_EQ(q[0]["reliability"].as<std::string>(), "best_effort");
  EXPECT_EQ(q[0]["durability"].as<std::string>(), "volatile");
  EXPECT_EQ(q[0]["history"].as<std::string>(), "keep_last");
  EXPECT_EQ(q[0]["liveliness"].as<std::string>(), "automatic");
  EXPECT_EQ(q[0]["lifespan"]["nsec"].as<int64_t>(), 500000000);
  EXPECT_EQ(q[0]["deadline"]["sec"].as<int64_t>(), 9223372036);

  // The file itself: schemas with the complete definitions, channel metadata, the rosbag2 record.
  mcap::Reader r(w.db_path());
  EXPECT_EQ(r.profile(), "ros2");
  mcap::ScanResult res;
  read_all(r, &res);
  EXPECT_TRUE(res.complete) << res.problem;
  EXPECT_GE(res.chunks, 5u) << "a chunk per flush";
  std::map<std::string, mcap::Schema> schemas;
  for (const auto& [id, s] : r.schemas()) schemas[s.name] = s;
  EXPECT_EQ(schemas.at("swarmsight_msgs/msg/DroneState").encoding, "ros2msg");
  EXPECT_EQ(schemas.at("swarmsight_msgs/msg/DroneState").data,
            *ros2::full_message_definition("swarmsight_msgs/msg/DroneState"));
  EXPECT_THAT(schemas.at("nav_msgs/msg/Odometry").data, HasSubstr("MSG: geometry_msgs/TwistWithCovariance\n"));
  EXPECT_EQ(schemas.at("other_pkg/msg/Thing").encoding, "") << "no definition known: named, empty";
  for (const auto& [id, ch] : r.channels()) {
    EXPECT_EQ(ch.message_encoding, "cdr");
    EXPECT_EQ(ch.metadata.count("offered_qos_profiles"), 1u) << ch.topic;
    EXPECT_EQ(ch.metadata.count("topic_type_hash"), 1u) << ch.topic;
  }
  EXPECT_THAT(r.channels().at(1).metadata.at("offered_qos_profiles"), HasSubstr("reliability: best_effort"));
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].first, "rosbag2");
  const YAML::Node sm = YAML::Load(r.metadata()[0].second.at("serialized_metadata"));
  EXPECT_EQ(sm["version"].as<int>(), 9);
  EXPECT_EQ(sm["message_count"].as<uint64_t>(), 52u);

  // BagReader: topics, counts, and rosbag2's order (by log time).
  const BagReader br(dir);
  EXPECT_EQ(br.storage_identifier(), "mcap");
  EXPECT_TRUE(br.incomplete_files().empty());
  const auto md = br.metadata_from_db();
  EXPECT_EQ(md.message_count, 52u);
  EXPECT_EQ(md.duration_ns, 60000000);
  ASSERT_EQ(br.topics().size(), 3u);
  EXPECT_EQ(br.topics()[2].topic.type, "other_pkg/msg/Thing");
  std::vector<std::string> order;
  size_t k = 0;
  br.for_each({}, [&](const BagMessage& msg) {
    order.push_back(msg.topic);
    if (msg.topic == "/swarm/states") EXPECT_EQ(msg.data, sent[k++]);
    return true;
  });
  ASSERT_EQ(order.size(), 52u);
  EXPECT_EQ(order[26], "/drone_1/odometry") << "sorted by log time: after the state at 25 ms";
  EXPECT_EQ(order.back(), "/other");

  // The same file through @mcap/core's indexed reader and Foxglove's decoder
  // (the record_npm_readers fixture installs them; skipped without npm).
  const std::string modules = std::string(SWARMSIGHT_BINARY_DIR) + "/npm_readers/node_modules";
  if (access("/usr/bin/node", X_OK) != 0 || !fs::exists(modules + "/@mcap/core")) {
    std::printf("[mcap_test] SKIP the @mcap/core check: node or %s/@mcap/core absent\n", modules.c_str());
  } else {
    const std::string out = dir + "/check.json";
    const std::string cmd = "NODE_PATH='" + modules + "' /usr/bin/node '" + std::string(SWARMSIGHT_SOURCE_DIR) +
                            "/tests/record/mcap_reader_check.js' '" + w.db_path() + "' /swarm/states > '" + out +
                            "' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(out);
    const YAML::Node j = YAML::Load(slurp(out));  // JSON is YAML
    EXPECT_EQ(j["header"]["profile"].as<std::string>(), "ros2");
    EXPECT_EQ(j["statistics"]["messageCount"].as<std::string>(), "52");
    EXPECT_EQ(j["statistics"]["chunkCount"].as<int>(), j["chunkIndexes"].as<int>());
    EXPECT_EQ(j["read"]["/swarm/states"].as<int>(), 50);
    EXPECT_EQ(j["decoded"]["/swarm/states"].as<int>(), 50);
    EXPECT_EQ(j["decoded"]["/drone_1/odometry"].as<int>(), 1);
    EXPECT_FALSE(j["decoded"]["/other"]) << "no definition: not decoded";
    EXPECT_EQ(j["read"]["/other"].as<int>(), 1);
    EXPECT_EQ(j["outOfOrder"].as<int>(), 0);
    EXPECT_EQ(j["decodeErrors"].size(), 0u) << slurp(out);
    EXPECT_EQ(j["messages"]["/swarm/states"][7]["seq"].as<std::string>(), "7");
    EXPECT_EQ(j["messages"]["/swarm/states"][7]["pose"]["position"]["x"].as<double>(), 8.0);
    EXPECT_EQ(j["messages"]["/swarm/states"][7]["header"]["frame_id"].as<std::string>(), "drone_2/odom");
  }
  fs::remove_all(fs::path(dir).parent_path());
}

TEST(McapBag, AKilledWritersBagWithoutMetadataYamlReadsItsFlushedChunks) {
  const std::string dir = fresh("killed") + "/k";
  std::string file;
  {
    BagWriter w(dir, kStorageMcap);
    file = w.db_path();
    const int s = w.add_topic({"/swarm/states", "swarmsight_msgs/msg/DroneState", "cdr", ""});
    for (uint64_t k = 0; k < 30; ++k) {
      const auto b = encode_cdr(state(1, k));
      w.write(s, 1000 + static_cast<int64_t>(k), b.data(), b.size());
      if (k == 19) w.flush();
    }
    // Simulate the kill: the file as it is now (20 flushed, 10 in memory), no close().
    fs::copy_file(file, file + ".cut");
  }
  fs::remove(file);
  fs::remove(fs::path(dir) / "metadata.yaml");
  fs::rename(file + ".cut", file);
  const BagReader br(dir);
  EXPECT_EQ(br.storage_identifier(), "mcap");
  EXPECT_FALSE(br.metadata());
  ASSERT_EQ(br.incomplete_files().size(), 1u);
  EXPECT_THAT(br.incomplete_files()[0], HasSubstr("did not close"));
  EXPECT_EQ(br.metadata_from_db().message_count, 20u);
  fs::remove_all(fs::path(dir).parent_path());
}

TEST(McapBag, UnknownStorageIsAnErrorNamingIt) {
  const std::string dir = fresh("unk");
  try {
    BagWriter w(dir, "rosbag1");
    FAIL();
  } catch (const BagError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'rosbag1' is not one of sqlite3, mcap"));
  }
}

// ---- bags real ROS 2 wrote --------------------------------------------------

std::string ros2_bags_dir() {
  if (const char* env = std::getenv("SWARMSIGHT_SHARED_DIR")) return std::string(env) + "/data/ros2_bags";
  return std::string(SWARMSIGHT_SOURCE_DIR) + "/../shared/data/ros2_bags";
}

TEST(Ros2Bags, EveryBagReadsWithTheCountsAndDurationItsMetadataStates) {
  const std::string root = ros2_bags_dir();
  if (!fs::exists(root)) GTEST_SKIP() << root << " is absent (the shared data set): nothing to read";
  size_t bags = 0;
  for (const char* name : {"sqlite3_talker", "mcap_talker", "sqlite3_cdr_test", "mcap_cdr_test"}) {
    SCOPED_TRACE(name);
    const BagReader r(root + "/" + name);
    ASSERT_TRUE(r.metadata());
    const BagMetadata& meta = *r.metadata();
    const BagMetadata files = r.metadata_from_db();
    EXPECT_EQ(r.storage_identifier(), meta.storage_identifier);
    EXPECT_TRUE(r.incomplete_files().empty());
    EXPECT_EQ(files.message_count, meta.message_count);
    EXPECT_EQ(files.duration_ns, meta.duration_ns);
    EXPECT_EQ(files.starting_time_ns, meta.starting_time_ns);
    for (const auto& t : meta.topics) {
      const auto it = std::find_if(files.topics.begin(), files.topics.end(),
                                   [&](const TopicCount& f) { return f.topic.name == t.topic.name; });
      if (t.message_count == 0 && it == files.topics.end()) continue;  // a topic with no channel/row
      ASSERT_NE(it, files.topics.end()) << t.topic.name;
      EXPECT_EQ(it->message_count, t.message_count) << t.topic.name;
      EXPECT_EQ(it->topic.type, t.topic.type) << t.topic.name;
    }
    // Messages of types we do not know come out as bytes.
    uint64_t n = 0;
    r.for_each({}, [&](const BagMessage& m) {
      EXPECT_GE(m.data.size(), 4u);
      ++n;
      return true;
    });
    EXPECT_EQ(n, meta.message_count);
    ++bags;
  }
  EXPECT_EQ(bags, 4u);
}

TEST(Ros2Bags, TheMcapTalkerCarriesRosbag2sSchemasAndQos) {
  const std::string root = ros2_bags_dir();
  if (!fs::exists(root)) GTEST_SKIP() << root << " is absent (the shared data set): nothing to read";
  mcap::Reader r(root + "/mcap_talker/talker.mcap");
  EXPECT_EQ(r.profile(), "ros2");
  mcap::ScanResult res;
  read_all(r, &res);
  EXPECT_TRUE(res.complete) << res.problem;
  std::set<std::string> names;
  for (const auto& [id, s] : r.schemas()) names.insert(s.name + " " + s.encoding);
  EXPECT_TRUE(names.count("std_msgs/msg/String ros2msg")) << ::testing::PrintToString(names);
}

}  // namespace
}  // namespace swarmsight::bag
