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
  Stmt(sqlite3* db, const std::string& sql, const std::string& where) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK)
      throw BagError(sqlite_error(db, where + ": cannot prepare '" + sql + "'"));
  }
  ~Stmt() { sqlite3_finalize(s); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  bool step() { return sqlite3_step(s) == SQLITE_ROW; }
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
    e << YAML::Key << "offered_qos_profiles" << YAML::Value << YAML::DoubleQuoted << t.topic.offered_qos_profiles;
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

namespace {
// from_file_text's parser. yaml-cpp throws (BadSubscript, BadConversion) when a
// node has another shape than the one asked for (metadata.yaml that is a
// scalar, a scalar 'duration', ...); from_file_text turns that into a BagError.
BagMetadata parse_metadata(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw BagError(source + ": invalid YAML: " + e.what());
  }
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
    if (m.version >= 4) t.topic.offered_qos_profiles = required<std::string>(tm, "offered_qos_profiles", where);
    t.message_count = required<uint64_t>(topics[i], "message_count", where);
    m.topics.push_back(t);
  }
  m.relative_file_paths = required<std::vector<std::string>>(n, "relative_file_paths", source);
  return m;
}
}  // namespace

BagMetadata BagMetadata::from_file_text(const std::string& text, const std::string& source) {
  try {
    return parse_metadata(text, source);
  } catch (const YAML::Exception& e) {
    // Found by tests/fuzz/bag_reader_fuzz.cpp: the exception escaped `bag info`.
    throw BagError(source + ": not a rosbag2 metadata file: " + e.what());
  }
}

// ---------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------

BagWriter::BagWriter(const std::string& dir) : dir_(dir) {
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
  file_name_ = name + "_0.db3";
  db_path_ = (fs::path(dir_) / file_name_).string();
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
  begin();
  sqlite3_bind_int64(insert_, 1, timestamp_ns);
  sqlite3_bind_int(insert_, 2, topic_id);
  sqlite3_bind_blob64(insert_, 3, data, static_cast<sqlite3_uint64>(size), SQLITE_TRANSIENT);
  const int rc = sqlite3_step(insert_);
  sqlite3_reset(insert_);
  if (rc != SQLITE_DONE) throw BagError(sqlite_error(db_, db_path_ + ": cannot write a message"));
  ++it->second.count;
  ++total_;
  t_min_ = std::min(t_min_, timestamp_ns);
  t_max_ = std::max(t_max_, timestamp_ns);
}

void BagWriter::flush() {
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
  if (closed_) return m;
  flush();
  // rosbag2 (schema >= 3) also keeps the metadata in the db3, so a bag whose
  // metadata.yaml is lost still opens with its topics and QoS.
  Stmt st(db_, "INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?);", db_path_);
  const std::string map = m.to_yaml_map();
  sqlite3_bind_int(st.s, 1, m.version);
  sqlite3_bind_text(st.s, 2, map.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(st.s) != SQLITE_DONE) throw BagError(sqlite_error(db_, db_path_ + ": cannot write metadata"));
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
      if (metadata_->storage_identifier != "sqlite3")
        throw BagError(yaml.string() + ": storage_identifier '" + metadata_->storage_identifier +
                       "' is not sqlite3 (only sqlite3 bags are read here)");
      for (const auto& f : metadata_->relative_file_paths) {
        // rosbag2 before Foxy wrote paths including the bag folder; accept both.
        fs::path p = fs::path(path) / f;
        if (!fs::exists(p, ec) && fs::exists(fs::path(path) / fs::path(f).filename(), ec))
          p = fs::path(path) / fs::path(f).filename();
        files_.push_back(p.string());
      }
    } else {
      for (const auto& e : fs::directory_iterator(path))
        if (e.path().extension() == ".db3") files_.push_back(e.path().string());
      std::sort(files_.begin(), files_.end());
    }
    if (files_.empty()) throw BagError(path + ": bag folder without .db3 files");
  } else {
    files_.push_back(path);
  }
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
  return m;
}

void BagReader::for_each(const std::vector<std::string>& topics,
                         const std::function<bool(const BagMessage&)>& fn) const {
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
