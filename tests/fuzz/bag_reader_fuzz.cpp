// Fuzz harness: the rosbag2 sqlite3 reader of `swarmsight bag info|replay`
// (bridge/record/src/bag.cpp BagReader), reading a bag someone handed over.
// Two kinds of input, chosen by the first byte:
//  * raw: the bytes are the .db3 file (sqlite3's own parser; mostly "not a
//    database", plus whatever the mutator makes of the seed bags);
//  * built: a valid sqlite3 file with the rosbag2 tables (or some missing,
//    or without the offered_qos_profiles column), rows from the fuzz bytes
//    (any names, types, timestamps over the whole int64 range, topic ids that
//    refer to nothing, any blobs) and optionally a metadata.yaml with any text.
// The reader must throw BagError with a message or read the bag; info
// (metadata_from_db) and a full for_each must not crash.
#include <sqlite3.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_input.hpp"
#include "swarmsight/bag/bag.hpp"

namespace fs = std::filesystem;
using swarmsight::fuzz::FuzzInput;

namespace {

void exec(sqlite3* db, const std::string& sql) { sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr); }

void build_db(FuzzInput& in, const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) {
    sqlite3_close(db);
    return;
  }
  const std::uint8_t layout = in.u8();
  if (layout & 1) exec(db, "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);");
  if (layout & 2)
    exec(db, "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
             "serialization_format TEXT NOT NULL" +
                 std::string(layout & 4 ? ", offered_qos_profiles TEXT NOT NULL" : "") + ");");
  if (layout & 8)
    exec(db, "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
             "data BLOB NOT NULL);");
  if (layout & 1) {
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db, "INSERT INTO schema VALUES(?, 'humble');", -1, &s, nullptr);
    sqlite3_bind_int64(s, 1, in.flag() ? in.raw<std::int64_t>() : 3);
    sqlite3_step(s);
    sqlite3_finalize(s);
  }
  const int topics = in.range<int>(0, 4);
  for (int i = 0; i < topics; ++i) {
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db, layout & 4 ? "INSERT INTO topics VALUES(?, ?, ?, ?, ?);" : "INSERT INTO topics VALUES(?, ?, ?, ?);",
                       -1, &s, nullptr);
    sqlite3_bind_int64(s, 1, in.flag() ? in.raw<std::int64_t>() : i + 1);
    const std::string name = in.flag() ? "/swarm/states" : in.string(16);
    const std::string type = in.flag() ? "swarmsight_msgs/msg/DroneState" : in.string(16);
    const std::string fmt = in.flag() ? "cdr" : in.string(4);
    const std::string qos = in.string(64);
    sqlite3_bind_text(s, 2, name.data(), static_cast<int>(name.size()), SQLITE_TRANSIENT);
    sqlite3_bind_text(s, 3, type.data(), static_cast<int>(type.size()), SQLITE_TRANSIENT);
    sqlite3_bind_text(s, 4, fmt.data(), static_cast<int>(fmt.size()), SQLITE_TRANSIENT);
    if (layout & 4) sqlite3_bind_text(s, 5, qos.data(), static_cast<int>(qos.size()), SQLITE_TRANSIENT);
    sqlite3_step(s);
    sqlite3_finalize(s);
  }
  const int messages = in.range<int>(0, 16);
  for (int i = 0; i < messages; ++i) {
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?, ?, ?);", -1, &s, nullptr);
    sqlite3_bind_int64(s, 1, in.flag() ? in.raw<std::int64_t>() : in.range<int>(0, 4));
    sqlite3_bind_int64(s, 2, in.flag() ? in.raw<std::int64_t>() : 1700000000000000000LL + i);
    const std::string blob = in.string(64);
    if (in.u8() % 8 == 0)
      sqlite3_bind_null(s, 3);
    else
      sqlite3_bind_blob(s, 3, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
    sqlite3_step(s);
    sqlite3_finalize(s);
  }
  sqlite3_close(db);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = fs::temp_directory_path() / ("swarmsight_fuzz_bag_" + std::to_string(getpid()));
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  const std::string db = (dir / "fuzz_0.db3").string();
  FuzzInput in(data, size);
  const std::uint8_t mode = in.u8();
  std::string open_path = db;
  if (mode % 2 == 0) {
    const auto bytes = in.rest();
    std::ofstream(db, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
  } else {
    const bool folder = (mode & 2) != 0;
    const bool with_yaml = (mode & 4) != 0;
    std::string yaml;
    if (with_yaml) yaml = in.string(512);
    build_db(in, db);
    if (folder) {
      open_path = dir.string();
      if (with_yaml) std::ofstream(dir / "metadata.yaml") << yaml;
    }
  }
  try {
    swarmsight::bag::BagReader reader(open_path);
    const auto m = reader.metadata_from_db();
    (void)m.to_file_text();
    std::uint64_t n = 0;
    reader.for_each({}, [&](const swarmsight::bag::BagMessage& msg) {
      n += msg.data.size();
      return true;
    });
    if (!reader.topics().empty()) reader.for_each({reader.topics().front().topic.name}, [](const auto&) { return true; });
  } catch (const swarmsight::bag::BagError& e) {
    if (std::string(e.what()).empty()) __builtin_trap();
  }
  fs::remove_all(dir, ec);
  return 0;
}
