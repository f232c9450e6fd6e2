// `swarmsight bag info` and `swarmsight bag replay` on files that are not
// (whole) bags, as real processes (issue 17: a .db3 that is not a bag made
// them abort). Each must exit 2 with a message naming the file and what is
// wrong, never die on a signal or print a bag that is not there.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <fstream>
#include <random>

#include "swarmsight/bag/bag.hpp"
#include "swarmsight/bag/cdr.hpp"
#include "swarmsight/runtime/clock.hpp"
#include "swarmsight/runtime/process_group.hpp"
#include "test_support.hpp"

namespace swarmsight::bag {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

const fs::path& dir() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("swarmsight_bag_cli_test_" + std::to_string(getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// The files of the whole run go when it ends.
class RemoveDir : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(dir()); }
};
const auto* const kRemoveDir = ::testing::AddGlobalTestEnvironment(new RemoveDir);

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f << bytes;
}

/// A fresh sqlite file made by `sql`.
void sqlite_exec(const fs::path& p, const std::string& sql) {
  fs::remove(p);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(p.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  const std::string msg = err ? err : "";
  sqlite3_free(err);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << msg;
}

/// A real bag of `n` /swarm/states (one .db3 of several hundred kB).
fs::path real_bag(const std::string& name, int n) {
  const fs::path b = dir() / name;
  fs::remove_all(b);  // each parameter writes it again
  BagWriter w(b.string());
  const int topic = w.add_topic({"/swarm/states", "swarmsight_msgs/msg/DroneState", "cdr", ""});
  for (int k = 0; k < n; ++k) {
    swarmsight_msgs::msg::DroneState s;
    s.header().stamp(runtime::to_msg_time(100.0 + 0.05 * k));
    s.header().frame_id("drone_1/odom");
    s.drone_id(1);
    s.seq(static_cast<uint64_t>(k));
    s.pose().orientation().w(1.0);
    const auto bytes = encode_cdr(s);
    w.write(topic, 1700000000000000000LL + k * 50000000LL, bytes.data(), bytes.size());
  }
  w.close();
  return b / (name + "_0.db3");
}

/// A bag folder: a valid (empty) bag's .db3 and the given metadata.yaml.
fs::path folder_with_metadata(const std::string& name, const std::string& yaml) {
  const fs::path b = dir() / name;
  fs::remove_all(b);
  BagWriter(b.string()).close();
  write_bytes(b / "metadata.yaml", yaml);
  return b;
}

struct BadFile {
  std::string name;
  std::function<fs::path()> make;  ///< writes the file, returns its path
  std::string what;                ///< expected in the message besides the path
};

void PrintTo(const BadFile& b, std::ostream* os) { *os << b.name; }

std::vector<BadFile> bad_files() {
  return {
      {"random_bytes",
       [] {
         std::mt19937 rng(17);
         std::string s(64 * 1024, '\0');
         for (auto& c : s) c = static_cast<char>(rng());
         const fs::path p = dir() / "random.db3";
         write_bytes(p, s);
         return p;
       },
       "file is not a database"},
      {"empty_file",
       [] {
         const fs::path p = dir() / "empty.db3";
         write_bytes(p, "");
         return p;
       },
       "not a rosbag2 sqlite3 file (no topics/messages tables)"},
      {"sqlite_without_tables",
       [] {
         const fs::path p = dir() / "other.db3";
         sqlite_exec(p, "CREATE TABLE people(name TEXT, age INTEGER); INSERT INTO people VALUES ('a', 1);");
         return p;
       },
       "not a rosbag2 sqlite3 file (no topics/messages tables)"},
      {"wrong_schema",
       [] {
         const fs::path p = dir() / "schema.db3";
         sqlite_exec(p, "CREATE TABLE topics(id INTEGER PRIMARY KEY, label TEXT);"
                        "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, data BLOB);");
         return p;
       },
       "table 'topics' has no column 'name'"},
      {"truncated_bag",
       [] {
         const fs::path src = real_bag("whole", 4000);
         std::ifstream in(src, std::ios::binary);
         std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
         const fs::path p = dir() / "truncated.db3";
         write_bytes(p, bytes.substr(0, bytes.size() / 2));
         return p;
       },
       "malformed"},
      {"damaged_pages",
       [] {
         const fs::path src = real_bag("damaged", 4000);
         std::ifstream in(src, std::ios::binary);
         std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
         // The schema (page 1) intact, the b-tree pages after it overwritten.
         std::mt19937 rng(3);
         for (size_t k = 4096; k < bytes.size(); k += 97) bytes[k] = static_cast<char>(rng());
         const fs::path p = dir() / "damaged.db3";
         write_bytes(p, bytes);
         return p;
       },
       "malformed"},
      // A bag folder whose metadata.yaml is not rosbag2's: yaml-cpp threw
      // for keys looked up in scalars, uncaught: std::terminate (SIGABRT).
      {"metadata_scalar",
       [] { return folder_with_metadata("meta_scalar", "hello\n"); },
       "metadata.yaml: missing key 'rosbag2_bagfile_information' (not a YAML map)"},
      {"metadata_duration_scalar",
       [] {
         return folder_with_metadata(
             "meta_duration", "rosbag2_bagfile_information: {version: 5, storage_identifier: sqlite3, duration: 5}\n");
       },
       "metadata.yaml: not rosbag2 metadata: yaml-cpp: error at line 1, column"},
      {"metadata_topic_scalar",
       [] {
         return folder_with_metadata(
             "meta_topic",
             "rosbag2_bagfile_information: {version: 5, storage_identifier: sqlite3, duration: {nanoseconds: 1}, "
             "starting_time: {nanoseconds_since_epoch: 0}, message_count: 1, topics_with_message_count: [5], "
             "relative_file_paths: [x_0.db3]}\n");
       },
       "operator[] call on a scalar (key: \"topic_metadata\")"},
      {"metadata_path_outside_the_bag",
       [] {
         return folder_with_metadata(
             "meta_escape",
             "rosbag2_bagfile_information: {version: 5, storage_identifier: sqlite3, duration: {nanoseconds: 1}, "
             "starting_time: {nanoseconds_since_epoch: 0}, message_count: 1, topics_with_message_count: [], "
             "relative_file_paths: [../../etc/passwd]}\n");
       },
       "relative_file_paths entry '../../etc/passwd' is outside the bag folder"},
  };
}

class BagCli : public ::testing::TestWithParam<std::tuple<BadFile, std::string>> {
 protected:
  void TearDown() override { group_.stop_all(); }
  runtime::ProcessGroup group_;
};

TEST_P(BagCli, BadFileExitsTwoNamingTheFileAndTheProblem) {
  const auto& [bad, sub] = GetParam();
  const fs::path file = bad.make();
  const std::string log = (dir() / (bad.name + "_" + sub + ".log")).string();
  const size_t h = group_.spawn("bag", {testing::swarmsight_binary(), "bag", sub, file.string()}, {}, log);
  ASSERT_TRUE(testing::wait_until(
      [&] {
        group_.poll();
        return !group_.children()[h].running;
      },
      30s));
  const auto& c = group_.children()[h];
  const std::string out = testing::read_file(log);
  EXPECT_EQ(c.term_signal, 0) << runtime::describe_end(c) << "\n" << out;
  EXPECT_EQ(c.exit_code, 2) << out;
  EXPECT_THAT(out, HasSubstr("swarmsight bag: " + file.string()));
  EXPECT_THAT(out, HasSubstr(bad.what));
}

INSTANTIATE_TEST_SUITE_P(Files, BagCli, ::testing::Combine(::testing::ValuesIn(bad_files()),
                                                            ::testing::Values("info", "replay")),
                         [](const auto& info) {
                           return std::get<0>(info.param).name + "_" + std::get<1>(info.param);
                         });

TEST(BagCliWholeBag, TheUntruncatedBagReadsFine) {
  // The control for truncated_bag: the same bag whole is read to the end.
  const fs::path file = real_bag("control", 4000);
  const BagReader r(file.string());
  size_t n = 0;
  r.for_each({}, [&](const BagMessage&) { return ++n > 0; });
  EXPECT_EQ(n, 4000u);
}

}  // namespace
}  // namespace swarmsight::bag
