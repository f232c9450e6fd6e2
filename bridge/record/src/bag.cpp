#include "swarmsight/bag/bag.hpp"

#include <sqlite3.h>
#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "swarmsight/bag/mcap.hpp"
#include "swarmsight/ros2/message_definitions.hpp"

namespace swarmsight::bag {

namespace fs = std::filesystem;

namespace {

// rmw's "infinite" duration as rosbag2 (metadata < 9) writes it: {sec: 9223372036, nsec: 854775807}.
constexpr int64_t kInfiniteNs = INT64_MAX;

void emit_duration(YAML::Emitter& e, const char* key, int64_t ns) {
  const int64_t v = ns < 0 ? kInfiniteNs : ns;
  e << YAML::Key << key << YAML::Value << YAML::BeginMap << YAML::Key << "sec" << YAML::Value << v / 1000000000
    << YAML::Key << "nsec" << YAML::Value << v % 1000000000 << YAML::EndMap;
}

std::string sqlite_error(sqlite3* db, const std::string& what) {
  return what + ": " + (db ? sqlite3_errmsg(db) : "out of memory");
}

struct Stmt {
  sqlite3_stmt* s = nullptr;
  sqlite3* db_ = nullptr;
  std::string where_;
  Stmt(sqlite3* db, const std::string& sql, const std::string& where) : db_(db), where_(where) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK)
      throw BagError(sqlite_error(db, where + ": cannot prepare '" + sql + "'"));
  }
  ~Stmt() { sqlite3_finalize(s); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  /// true: a row; false: done. A damaged file (SQLITE_CORRUPT, a truncated
  /// page, I/O errors) throws instead of looking like the end of the table:
  /// a corrupted bag read as "0 topics" or half its messages says nothing.
  bool step() {
    const int rc = sqlite3_step(s);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw BagError(where_ + ": cannot read (" + sqlite3_errstr(rc) + ": " + sqlite3_errmsg(db_) +
                   "): the file is damaged or not a complete rosbag2 sqlite3 file");
  }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(s, col);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  int64_t i64(int col) const { return sqlite3_column_int64(s, col); }
};

bool table_has_column(sqlite3* db, const std::string& table, const std::string& column, const std::string& file) {
  Stmt st(db, "PRAGMA table_info(" + table + ");", file);
  while (st.step())
    if (st.text(1) == column) return true;
  return false;
}

bool table_exists(sqlite3* db, const std::string& table, const std::string& file) {
  Stmt st(db, "SELECT name FROM sqlite_master WHERE type='table' AND name='" + table + "';", file);
  return st.step();
}

template <class T>
T required(const YAML::Node& n, const char* key, const std::string& where) {
  const YAML::Node v = n[key];
  if (!v) throw BagError(where + ": missing key '" + key + "'");
  try {
    return v.as<T>();
  } catch (const YAML::Exception& e) {
    throw BagError(where + ": key '" + key + "' has the wrong type (" + e.what() + ")");
  }
}

}  // namespace

// ---------------------------------------------------------------------------
// QoS and metadata YAML
// ---------------------------------------------------------------------------

std::string offered_qos_yaml(const std::vector<QosProfile>& offers) {
  if (offers.empty()) return "";
  YAML::Emitter e;
  e << YAML::BeginSeq;
  for (const auto& q : offers) {
    e << YAML::BeginMap;
    e << YAML::Key << "history" << YAML::Value << q.history;
    e << YAML::Key << "depth" << YAML::Value << q.depth;
    e << YAML::Key << "reliability" << YAML::Value << q.reliability;
    e << YAML::Key << "durability" << YAML::Value << q.durability;
    emit_duration(e, "deadline", q.deadline_ns);
    emit_duration(e, "lifespan", q.lifespan_ns);
    e << YAML::Key << "liveliness" << YAML::Value << q.liveliness;
    emit_duration(e, "liveliness_lease_duration", q.liveliness_lease_duration_ns);
    e << YAML::Key << "avoid_ros_namespace_conventions" << YAML::Value << false;
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  return e.c_str();
}

namespace {
// rmw enum -> the names rmw_qos_*_policy_to_str gives (metadata version 9).
std::string enum_name(const YAML::Node& v, const std::vector<const char*>& names) {
  try {
    const int i = v.as<int>();
    if (i >= 0 && i < static_cast<int>(names.size()) && names[i]) return names[i];
    return "unknown";
  } catch (const YAML::Exception&) {
    return v.as<std::string>();  // already a name
  }
}

YAML::Node qos_v9_node(const std::string& text) {
  YAML::Node out(YAML::NodeType::Sequence);
  if (text.empty()) return out;
  const YAML::Node in = YAML::Load(text);
  if (!in.IsSequence()) return out;
  for (const auto& q : in) {
    YAML::Node n;
    n["history"] = enum_name(q["history"], {"system_default", "keep_last", "keep_all", "unknown"});
    n["depth"] = q["depth"];
    n["reliability"] =
        enum_name(q["reliability"], {"system_default", "reliable", "best_effort", "unknown", "best_available"});
    n["durability"] =
        enum_name(q["durability"], {"system_default", "transient_local", "volatile", "unknown", "best_available"});
    n["deadline"] = q["deadline"];
    n["lifespan"] = q["lifespan"];
    n["liveliness"] = enum_name(
        q["liveliness"], {"system_default", "automatic", nullptr, "manual_by_topic", "unknown", "best_available"});
    n["liveliness_lease_duration"] = q["liveliness_lease_duration"];
    n["avoid_ros_namespace_conventions"] = q["avoid_ros_namespace_conventions"];
    out.push_back(n);
  }
  return out;
}
}  // namespace

std::string offered_qos_yaml_v9(const std::string& text) {
  const YAML::Node n = qos_v9_node(text);
  if (n.size() == 0) return "";
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

namespace {
void emit_metadata_map(YAML::Emitter& e, const BagMetadata& m) {
  e << YAML::BeginMap;
  e << YAML::Key << "version" << YAML::Value << m.version;
  e << YAML::Key << "storage_identifier" << YAML::Value << m.storage_identifier;
  e << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds" << YAML::Value
    << m.duration_ns << YAML::EndMap;
  e << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds_since_epoch"
    << YAML::Value << m.starting_time_ns << YAML::EndMap;
  e << YAML::Key << "message_count" << YAML::Value << m.message_count;
  e << YAML::Key << "topics_with_message_count" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : m.topics) {
    e << YAML::BeginMap << YAML::Key << "topic_metadata" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << t.topic.name;
    e << YAML::Key << "type" << YAML::Value << t.topic.type;
    e << YAML::Key << "serialization_format" << YAML::Value << t.topic.serialization_format;
    if (m.version >= 9)  // a YAML list since Jazzy
      e << YAML::Key << "offered_qos_profiles" << YAML::Value << qos_v9_node(t.topic.offered_qos_profiles);
    else
      e << YAML::Key << "offered_qos_profiles" << YAML::Value << YAML::DoubleQuoted << t.topic.offered_qos_profiles;
    if (m.version >= 7)
      e << YAML::Key << "type_description_hash" << YAML::Value << YAML::DoubleQuoted << t.topic.type_description_hash;
    e << YAML::EndMap;
    e << YAML::Key << "message_count" << YAML::Value << t.message_count << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "compression_format" << YAML::Value << YAML::DoubleQuoted << "";
  e << YAML::Key << "compression_mode" << YAML::Value << YAML::DoubleQuoted << "";
  e << YAML::Key << "relative_file_paths" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : m.relative_file_paths) e << f;
  e << YAML::EndSeq;
  // Version 5: one entry per file (one file here: no splitting).
  e << YAML::Key << "files" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : m.relative_file_paths) {
    e << YAML::BeginMap << YAML::Key << "path" << YAML::Value << f;
    e << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds_since_epoch"
      << YAML::Value << m.starting_time_ns << YAML::EndMap;
    e << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds" << YAML::Value
      << m.duration_ns << YAML::EndMap;
    e << YAML::Key << "message_count" << YAML::Value << m.message_count << YAML::EndMap;
  }
  e << YAML::EndSeq;
  if (m.version >= 6) e << YAML::Key << "custom_data" << YAML::Value << YAML::Null;  // rosbag2: an empty map
  if (m.version >= 8) e << YAML::Key << "ros_distro" << YAML::Value << m.ros_distro;
  e << YAML::EndMap;
}
}  // namespace

std::string BagMetadata::to_yaml_map() const {
  YAML::Emitter e;
  emit_metadata_map(e, *this);
  return e.c_str();
}

std::string BagMetadata::to_file_text() const {
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value;
  emit_metadata_map(e, *this);
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

BagMetadata BagMetadata::from_file_text(const std::string& text, const std::string& source) {
  // yaml-cpp throws (BadSubscript) for a key looked up in a scalar, e.g. a
  // metadata.yaml that is just "hello" or has `duration: 5`: that escaped
  // `swarmsight bag` as an uncaught exception, i.e. std::terminate (SIGABRT).
  try {
    return parse_metadata(text, source);
  } catch (const YAML::Exception& e) {
    throw BagError(source + ": not rosbag2 metadata: " + e.what());
  }
}

BagMetadata BagMetadata::parse_metadata(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw BagError(source + ": invalid YAML: " + e.what());
  }
  if (!root.IsMap()) throw BagError(source + ": missing key 'rosbag2_bagfile_information' (not a YAML map)");
  const YAML::Node n = root["rosbag2_bagfile_information"];
  if (!n || !n.IsMap()) throw BagError(source + ": missing key 'rosbag2_bagfile_information'");
  BagMetadata m;
  m.version = required<int>(n, "version", source);
  m.storage_identifier = required<std::string>(n, "storage_identifier", source);
  m.duration_ns = required<int64_t>(n["duration"], "nanoseconds", source + ": duration");
  m.starting_time_ns = required<int64_t>(n["starting_time"], "nanoseconds_since_epoch", source + ": starting_time");
  m.message_count = required<uint64_t>(n, "message_count", source);
  const YAML::Node topics = n["topics_with_message_count"];
  if (!topics || !topics.IsSequence()) throw BagError(source + ": missing key 'topics_with_message_count'");
  for (size_t i = 0; i < topics.size(); ++i) {
    const std::string where = source + ": topics_with_message_count[" + std::to_string(i) + "]";
    const YAML::Node tm = topics[i]["topic_metadata"];
    if (!tm) throw BagError(where + ": missing key 'topic_metadata'");
    TopicCount t;
    t.topic.name = required<std::string>(tm, "name", where);
    t.topic.type = required<std::string>(tm, "type", where);
    t.topic.serialization_format = required<std::string>(tm, "serialization_format", where);
    if (m.version >= 9) {
      // A YAML list since version 9: kept as its YAML text.
      const YAML::Node q = tm["offered_qos_profiles"];
      if (!q) throw BagError(where + ": missing key 'offered_qos_profiles'");
      YAML::Emitter qe;
      qe << q;
      t.topic.offered_qos_profiles = q.IsSequence() && q.size() == 0 ? "" : qe.c_str();
    } else if (m.version >= 4) {
      t.topic.offered_qos_profiles = required<std::string>(tm, "offered_qos_profiles", where);
    }
    if (m.version >= 7 && tm["type_description_hash"])
      t.topic.type_description_hash = required<std::string>(tm, "type_description_hash", where);
    t.message_count = required<uint64_t>(topics[i], "message_count", where);
    m.topics.push_back(t);
  }
  m.relative_file_paths = required<std::vector<std::string>>(n, "relative_file_paths", source);
  if (m.version >= 8 && n["ros_distro"]) m.ros_distro = required<std::string>(n, "ros_distro", source);
  return m;
}

// ---------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------

BagWriter::BagWriter(const std::string& dir, const std::string& storage) : dir_(dir), storage_(storage) {
  if (storage_ != kStorageSqlite3 && storage_ != kStorageMcap)
    throw BagError(dir_ + ": storage '" + storage_ + "' is not one of sqlite3, mcap");
  std::error_code ec;
  if (fs::exists(dir_, ec)) {
    if (!fs::is_directory(dir_, ec)) throw BagError(dir_ + ": exists and is not a folder");
    if (!fs::is_empty(dir_, ec)) throw BagError(dir_ + ": bag folder exists and is not empty (choose another --out)");
  } else if (!fs::create_directories(dir_, ec)) {
    throw BagError(dir_ + ": cannot create the bag folder: " + ec.message());
  }
  std::string name = fs::path(dir_).lexically_normal().filename().string();
  if (name.empty()) name = fs::path(dir_).lexically_normal().parent_path().filename().string();
  if (name.empty() || name == "." || name == "..") name = "bag";
  file_name_ = name + (storage_ == kStorageMcap ? "_0.mcap" : "_0.db3");
  db_path_ = (fs::path(dir_) / file_name_).string();
  if (storage_ == kStorageMcap) {
    try {
      mcap_ = std::make_unique<mcap::Writer>(db_path_, mcap::WriterOptions{});
    } catch (const mcap::McapError& e) {
      throw BagError(e.what());
    }
    return;
  }
  if (sqlite3_open_v2(db_path_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string err = sqlite_error(db_, db_path_ + ": cannot create");
    sqlite3_close(db_);
    db_ = nullptr;
    throw BagError(err);
  }
  // rosbag2's write-optimised defaults: the journal in memory, no fsync per
  // commit (the recorder commits about once a second).
  exec("PRAGMA journal_mode=MEMORY;");
  exec("PRAGMA synchronous=OFF;");
  exec("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);");
  exec("CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);");
  exec(
      "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
      "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);");
  exec(
      "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, "
      "data BLOB NOT NULL);");
  exec("CREATE INDEX timestamp_idx ON messages (timestamp ASC);");
  exec(("INSERT INTO schema (schema_version, ros_distro) VALUES (" + std::to_string(kSchemaVersion) + ", '" +
        kRosDistro + "');")
           .c_str());
  if (sqlite3_prepare_v2(db_, "INSERT INTO messages (timestamp, topic_id, data) VALUES (?, ?, ?);", -1, &insert_,
                         nullptr) != SQLITE_OK)
    throw BagError(sqlite_error(db_, db_path_ + ": cannot prepare the message insert"));
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // A destructor must not throw; close() explicitly to see the error.
  }
  sqlite3_finalize(insert_);
  sqlite3_close(db_);
}

namespace {
std::map<std::string, std::string> channel_metadata(const TopicInfo& t) {
  // As rosbag2_storage_mcap: QoS in the current (version 9) form, and the type hash.
  return {{"offered_qos_profiles", offered_qos_yaml_v9(t.offered_qos_profiles)},
          {"topic_type_hash", t.type_description_hash}};
}
}  // namespace

void BagWriter::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = db_path_ + ": '" + sql + "': " + (err ? err : "?");
    sqlite3_free(err);
    throw BagError(msg);
  }
}

void BagWriter::begin() {
  if (in_tx_) return;
  exec("BEGIN TRANSACTION;");
  in_tx_ = true;
}

int BagWriter::add_topic(const TopicInfo& t) {
  for (const auto& [id, tp] : topics_)
    if (tp.info.name == t.name) {
      if (tp.info.type != t.type)
        throw BagError(db_path_ + ": topic " + t.name + " registered as " + tp.info.type + " and as " + t.type);
      return id;
    }
  if (closed_) throw BagError(db_path_ + ": bag is closed");
  if (mcap_) {
    auto sit = mcap_schemas_.find(t.type);
    if (sit == mcap_schemas_.end()) {
      // A type this build does not know (recorded from discovery): no definition, named.
      const auto def = ros2::full_message_definition(t.type);
      sit = mcap_schemas_.emplace(t.type, mcap_->add_schema(t.type, def ? "ros2msg" : "", def.value_or(""))).first;
    }
    const int id = mcap_->add_channel(sit->second, t.name, t.serialization_format, channel_metadata(t));
    topics_[id] = Topic{t, 0};
    return id;
  }
  Stmt st(db_, "INSERT INTO topics (name, type, serialization_format, offered_qos_profiles) VALUES (?, ?, ?, ?);",
          db_path_);
  sqlite3_bind_text(st.s, 1, t.name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st.s, 2, t.type.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st.s, 3, t.serialization_format.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st.s, 4, t.offered_qos_profiles.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(st.s) != SQLITE_DONE) throw BagError(sqlite_error(db_, db_path_ + ": cannot add topic " + t.name));
  const int id = static_cast<int>(sqlite3_last_insert_rowid(db_));
  topics_[id] = Topic{t, 0};
  return id;
}

void BagWriter::set_offered_qos(int topic_id, const std::string& yaml) {
  auto it = topics_.find(topic_id);
  if (it == topics_.end()) throw BagError(db_path_ + ": unknown topic id " + std::to_string(topic_id));
  if (it->second.info.offered_qos_profiles == yaml) return;
  if (mcap_) {
    // Once the channel record is in the file it stays (all copies must be
    // equal); metadata.yaml and the rosbag2 metadata record get the final offers.
    it->second.info.offered_qos_profiles = yaml;
    mcap_->set_channel_metadata(static_cast<uint16_t>(topic_id), channel_metadata(it->second.info));
    return;
  }
  Stmt st(db_, "UPDATE topics SET offered_qos_profiles = ? WHERE id = ?;", db_path_);
  sqlite3_bind_text(st.s, 1, yaml.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int(st.s, 2, topic_id);
  if (sqlite3_step(st.s) != SQLITE_DONE) throw BagError(sqlite_error(db_, db_path_ + ": cannot update QoS"));
  it->second.info.offered_qos_profiles = yaml;
}

void BagWriter::write(int topic_id, int64_t timestamp_ns, const uint8_t* data, size_t size) {
  auto it = topics_.find(topic_id);
  if (it == topics_.end()) throw BagError(db_path_ + ": unknown topic id " + std::to_string(topic_id));
  if (closed_) throw BagError(db_path_ + ": bag is closed");
  if (mcap_) {
    // rosbag2 stores the receive time as log and publish time, sequence 0.
    const auto t = static_cast<uint64_t>(std::max<int64_t>(timestamp_ns, 0));
    try {
      mcap_->write(static_cast<uint16_t>(topic_id), 0, t, t, data, size);
    } catch (const mcap::McapError& e) {
      throw BagError(e.what());
    }
  } else {
    begin();
    sqlite3_bind_int64(insert_, 1, timestamp_ns);
    sqlite3_bind_int(insert_, 2, topic_id);
    sqlite3_bind_blob64(insert_, 3, data, static_cast<sqlite3_uint64>(size), SQLITE_TRANSIENT);
    const int rc = sqlite3_step(insert_);
    sqlite3_reset(insert_);
    if (rc != SQLITE_DONE) throw BagError(sqlite_error(db_, db_path_ + ": cannot write a message"));
  }
  ++it->second.count;
  ++total_;
  t_min_ = std::min(t_min_, timestamp_ns);
  t_max_ = std::max(t_max_, timestamp_ns);
}

void BagWriter::flush() {
  if (mcap_) {
    if (closed_) return;
    try {
      mcap_->flush();
    } catch (const mcap::McapError& e) {
      throw BagError(e.what());
    }
    return;
  }
  if (!in_tx_) return;
  exec("COMMIT;");
  in_tx_ = false;
}

uint64_t BagWriter::count(int topic_id) const {
  auto it = topics_.find(topic_id);
  return it == topics_.end() ? 0 : it->second.count;
}

std::vector<TopicCount> BagWriter::topics() const {
  std::vector<TopicCount> v;
  for (const auto& [id, t] : topics_) v.push_back({t.info, t.count});
  return v;
}

BagMetadata BagWriter::close() {
  BagMetadata m;
  m.topics = topics();
  m.message_count = total_;
  m.starting_time_ns = total_ ? t_min_ : 0;
  m.duration_ns = total_ ? t_max_ - t_min_ : 0;
  m.relative_file_paths = {file_name_};
  if (mcap_) {
    m.version = kMcapMetadataVersion;
    m.storage_identifier = kStorageMcap;
    m.ros_distro = kMcapRosDistro;
  }
  if (closed_) return m;
  if (mcap_) {
    try {
      // rosbag2_storage_mcap's update_metadata(): the metadata YAML in the file too.
      mcap_->add_metadata("rosbag2", {{"serialized_metadata", m.to_yaml_map() + "\n"}});
      mcap_->close();
    } catch (const mcap::McapError& e) {
      throw BagError(e.what());
    }
  } else {
    flush();
    // rosbag2 (schema >= 3) also keeps the metadata in the db3, so a bag whose
    // metadata.yaml is lost still opens with its topics and QoS.
    Stmt st(db_, "INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?);", db_path_);
    const std::string map = m.to_yaml_map();
    sqlite3_bind_int(st.s, 1, m.version);
    sqlite3_bind_text(st.s, 2, map.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(st.s) != SQLITE_DONE) throw BagError(sqlite_error(db_, db_path_ + ": cannot write metadata"));
  }
  const std::string yaml_path = (fs::path(dir_) / "metadata.yaml").string();
  std::ofstream f(yaml_path);
  f << m.to_file_text();
  f.close();
  if (!f) throw BagError(yaml_path + ": cannot write: " + std::strerror(errno));
  closed_ = true;
  return m;
}

// ---------------------------------------------------------------------------
// Reader
// ---------------------------------------------------------------------------

BagReader::BagReader(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw BagError(path + ": no such bag (folder or .db3 file)");
  if (fs::is_directory(path, ec)) {
    const fs::path yaml = fs::path(path) / "metadata.yaml";
    if (fs::exists(yaml, ec)) {
      std::ifstream f(yaml);
      std::stringstream ss;
      ss << f.rdbuf();
      metadata_ = BagMetadata::from_file_text(ss.str(), yaml.string());
      if (metadata_->storage_identifier != kStorageSqlite3 && metadata_->storage_identifier != kStorageMcap)
        throw BagError(yaml.string() + ": storage_identifier '" + metadata_->storage_identifier +
                       "' is not sqlite3 or mcap (the storages read here)");
      storage_ = metadata_->storage_identifier;
      for (const auto& f : metadata_->relative_file_paths) {
        // A bag's files are inside its folder: no absolute paths, no "..".
        const fs::path rel(f);
        if (rel.is_absolute() || std::find(rel.begin(), rel.end(), fs::path("..")) != rel.end())
          throw BagError(yaml.string() + ": relative_file_paths entry '" + f + "' is outside the bag folder");
        // rosbag2 before Foxy wrote paths including the bag folder; accept both.
        fs::path p = fs::path(path) / f;
        if (!fs::exists(p, ec) && fs::exists(fs::path(path) / fs::path(f).filename(), ec))
          p = fs::path(path) / fs::path(f).filename();
        files_.push_back(p.string());
      }
    } else {
      // A folder without metadata.yaml (a killed recorder): its .db3 files, or else its .mcap files.
      for (const char* ext : {".db3", ".mcap"}) {
        for (const auto& e : fs::directory_iterator(path))
          if (e.path().extension() == ext) files_.push_back(e.path().string());
        if (!files_.empty()) {
          storage_ = std::string(ext) == ".mcap" ? kStorageMcap : kStorageSqlite3;
          break;
        }
      }
      std::sort(files_.begin(), files_.end());
    }
    if (files_.empty()) throw BagError(path + ": bag folder without .db3 or .mcap files");
  } else {
    files_.push_back(path);
    if (fs::path(path).extension() == ".mcap") storage_ = kStorageMcap;
  }
  if (storage_ == kStorageMcap) {
    open_mcap();
    return;
  }
  try {
    open_files();
  } catch (...) {
    // The destructor does not run for a throwing constructor.
    for (auto* db : dbs_) sqlite3_close(db);
    dbs_.clear();
    throw;
  }
}

void BagReader::open_files() {
  std::map<std::string, size_t> index;
  // A constructor that throws runs no destructor: close what is open, or
  // every refused file leaked its sqlite3 handle (found by
  // tests/fuzz/bag_reader_fuzz.cpp under LeakSanitizer).
  struct CloseOnThrow {
    std::vector<sqlite3*>& dbs;
    bool armed = true;
    ~CloseOnThrow() {
      if (!armed) return;
      for (auto* db : dbs) sqlite3_close(db);
      dbs.clear();
    }
  } guard{dbs_};
  for (const auto& f : files_) {
    sqlite3* db = nullptr;
    if (sqlite3_open_v2(f.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      const std::string err = sqlite_error(db, f + ": cannot open");
      sqlite3_close(db);
      throw BagError(err);
    }
    dbs_.push_back(db);
    if (!table_exists(db, "topics", f) || !table_exists(db, "messages", f))
      throw BagError(f + ": not a rosbag2 sqlite3 file (no topics/messages tables)");
    for (const auto& [table, column] : {std::pair<const char*, const char*>{"topics", "id"}, {"topics", "name"},
                                        {"topics", "type"}, {"topics", "serialization_format"},
                                        {"messages", "id"}, {"messages", "topic_id"}, {"messages", "timestamp"},
                                        {"messages", "data"}})
      if (!table_has_column(db, table, column, f))
        throw BagError(f + ": not a rosbag2 sqlite3 file (table '" + table + "' has no column '" + column + "')");
    if (table_exists(db, "schema", f)) {
      Stmt st(db, "SELECT schema_version FROM schema;", f);
      if (st.step()) schema_version_ = static_cast<int>(st.i64(0));
    } else {
      schema_version_ = table_has_column(db, "topics", "offered_qos_profiles", f) ? 2 : 1;
    }
    const bool qos = table_has_column(db, "topics", "offered_qos_profiles", f);
    Stmt st(db,
            std::string("SELECT topics.name, topics.type, topics.serialization_format, ") +
                (qos ? "topics.offered_qos_profiles" : "''") +
                ", COUNT(messages.id), MIN(messages.timestamp), MAX(messages.timestamp) FROM topics LEFT JOIN "
                "messages ON messages.topic_id = topics.id GROUP BY topics.id ORDER BY topics.id;",
            f);
    while (st.step()) {
      TopicCount t;
      t.topic.name = st.text(0);
      t.topic.type = st.text(1);
      t.topic.serialization_format = st.text(2);
      t.topic.offered_qos_profiles = st.text(3);
      t.message_count = static_cast<uint64_t>(st.i64(4));
      auto it = index.find(t.topic.name);
      if (it == index.end()) {
        index[t.topic.name] = topics_.size();
        topics_.push_back(t);
      } else {
        topics_[it->second].message_count += t.message_count;
      }
      if (t.message_count > 0) {
        auto& r = time_range_.try_emplace(t.topic.name, INT64_MAX, INT64_MIN).first->second;
        r.first = std::min(r.first, st.i64(5));
        r.second = std::max(r.second, st.i64(6));
      }
    }
  }
  guard.armed = false;
}

void BagReader::open_mcap() {
  std::map<std::string, size_t> index;
  for (const auto& f : files_) {
    std::error_code ec;
    if (!fs::exists(f, ec)) throw BagError(f + ": no such file (named by metadata.yaml)");
    try {
      mcap::Reader r(f);
      // Counts and time range by scanning every record (the summary is not
      // needed, so a file cut short is read up to its last complete chunk).
      std::map<uint16_t, std::pair<uint64_t, std::pair<int64_t, int64_t>>> per_channel;
      const auto res = r.scan([&](const mcap::Channel& ch, const mcap::Message& m) {
        auto& c = per_channel.try_emplace(ch.id, 0, std::make_pair(INT64_MAX, INT64_MIN)).first->second;
        ++c.first;
        c.second.first = std::min(c.second.first, static_cast<int64_t>(m.log_time));
        c.second.second = std::max(c.second.second, static_cast<int64_t>(m.log_time));
        return true;
      });
      if (!res.complete)
        incomplete_.push_back(f + ": " + res.problem + "; read " + std::to_string(res.messages) + " message(s) in " +
                              std::to_string(res.chunks) + " complete chunk(s), " + std::to_string(res.valid_bytes) +
                              " bytes");
      for (const auto& [id, ch] : r.channels()) {
        TopicCount t;
        t.topic.name = ch.topic;
        const auto sit = r.schemas().find(ch.schema_id);
        t.topic.type = sit == r.schemas().end() ? "" : sit->second.name;
        t.topic.serialization_format = ch.message_encoding;
        if (auto q = ch.metadata.find("offered_qos_profiles"); q != ch.metadata.end())
          t.topic.offered_qos_profiles = q->second;
        if (auto h = ch.metadata.find("topic_type_hash"); h != ch.metadata.end())
          t.topic.type_description_hash = h->second;
        const auto pc = per_channel.find(id);
        t.message_count = pc == per_channel.end() ? 0 : pc->second.first;
        auto it = index.find(t.topic.name);
        if (it == index.end()) {
          index[t.topic.name] = topics_.size();
          topics_.push_back(t);
        } else {
          topics_[it->second].message_count += t.message_count;
        }
        if (t.message_count > 0) {
          auto& tr = time_range_.try_emplace(t.topic.name, INT64_MAX, INT64_MIN).first->second;
          tr.first = std::min(tr.first, pc->second.second.first);
          tr.second = std::max(tr.second, pc->second.second.second);
        }
      }
    } catch (const mcap::McapError& e) {
      throw BagError(e.what());
    }
  }
}

BagReader::~BagReader() {
  for (auto* db : dbs_) sqlite3_close(db);
}

BagMetadata BagReader::metadata_from_db() const {
  BagMetadata m;
  m.topics = topics_;
  int64_t lo = INT64_MAX, hi = INT64_MIN;
  for (const auto& t : topics_) m.message_count += t.message_count;
  for (const auto& [name, r] : time_range_) {
    lo = std::min(lo, r.first);
    hi = std::max(hi, r.second);
  }
  m.starting_time_ns = m.message_count ? lo : 0;
  m.duration_ns = m.message_count ? hi - lo : 0;
  for (const auto& f : files_) m.relative_file_paths.push_back(fs::path(f).filename().string());
  m.storage_identifier = storage_;
  return m;
}

void BagReader::for_each(const std::vector<std::string>& topics,
                         const std::function<bool(const BagMessage&)>& fn) const {
  if (storage_ == kStorageMcap) {
    // The messages wanted, then rosbag2's order: by log time, ties in file order.
    std::vector<BagMessage> msgs;
    for (const auto& f : files_) {
      std::optional<mcap::Reader> r;
      try {
        r.emplace(f);
      } catch (const mcap::McapError& e) {
        throw BagError(e.what());
      }
      r->scan([&](const mcap::Channel& ch, const mcap::Message& m) {
        if (!topics.empty() && std::find(topics.begin(), topics.end(), ch.topic) == topics.end()) return true;
        msgs.push_back(BagMessage{static_cast<int64_t>(m.log_time), ch.topic, {m.data, m.data + m.size}});
        return true;
      });
    }
    std::stable_sort(msgs.begin(), msgs.end(),
                     [](const BagMessage& a, const BagMessage& b) { return a.timestamp_ns < b.timestamp_ns; });
    for (const auto& m : msgs)
      if (!fn(m)) return;
    return;
  }
  for (size_t k = 0; k < dbs_.size(); ++k) {
    std::string where;
    if (!topics.empty()) {
      where = " WHERE topics.name IN (";
      for (size_t i = 0; i < topics.size(); ++i) where += (i ? ",?" : "?");
      where += ")";
    }
    // rosbag2's read query: by timestamp, ties by row id.
    Stmt st(dbs_[k],
            "SELECT messages.timestamp, topics.name, messages.data FROM messages JOIN topics ON messages.topic_id = "
            "topics.id" +
                where + " ORDER BY messages.timestamp ASC, messages.id ASC;",
            files_[k]);
    for (size_t i = 0; i < topics.size(); ++i)
      sqlite3_bind_text(st.s, static_cast<int>(i + 1), topics[i].c_str(), -1, SQLITE_TRANSIENT);
    BagMessage m;
    while (st.step()) {
      m.timestamp_ns = st.i64(0);
      m.topic = st.text(1);
      const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(st.s, 2));
      const int n = sqlite3_column_bytes(st.s, 2);
      m.data.assign(p, p + n);
      if (!fn(m)) return;
    }
  }
}

}  // namespace swarmsight::bag
