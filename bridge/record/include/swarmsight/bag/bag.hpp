#pragma once
// rosbag2 bags, written and read without ROS 2 (docs/recording.md), in
// either storage:
//  * MCAP (rosbag2's default since Iron): <dir>/<name>_0.mcap, the format in
//    mcap.hpp, with metadata.yaml version 9 (Jazzy's);
//  * sqlite3 (Humble's), described here.
//
// A sqlite3 bag is a folder <dir>/ with
//   <name>_0.db3   sqlite3, the rosbag2 schema version 3 (ROS 2 Humble's):
//                  schema(schema_version, ros_distro)
//                  metadata(id, metadata_version, metadata)      the metadata YAML again
//                  topics(id, name, type, serialization_format, offered_qos_profiles)
//                  messages(id, topic_id, timestamp, data)       timestamp = receive time [ns since epoch],
//                                                                data = the CDR payload with its 4-byte
//                                                                encapsulation header, as on the wire
//                  index timestamp_idx on messages(timestamp)
//   metadata.yaml  rosbag2_bagfile_information, metadata version 5 (Humble's)
// where <name> is the folder's own name, as `ros2 bag record -o <name>` does.
// Newer rosbag2 releases (Iron, Jazzy) read schema 3 and metadata 5: they
// branch on both versions when reading.
//
// Pure: sqlite3, the MCAP code and yaml-cpp only, no DDS; the caller hands in bytes.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace swarmsight::bag {
namespace mcap {
class Writer;
}

/// A bag that cannot be written or read (names the file and the reason).
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kSchemaVersion = 3;             ///< db3 schema written (rosbag2 in ROS 2 Humble)
inline constexpr int kMetadataVersion = 5;           ///< metadata.yaml version written (Humble)
inline constexpr const char* kRosDistro = "humble";  ///< the release whose layout is written
/// MCAP storage (mcap.hpp): metadata.yaml version 9 and the "rosbag2" metadata
/// record as ROS 2 Jazzy's rosbag2_storage_mcap writes them.
inline constexpr int kMcapMetadataVersion = 9;
inline constexpr const char* kMcapRosDistro = "jazzy";
inline constexpr const char* kStorageSqlite3 = "sqlite3";
inline constexpr const char* kStorageMcap = "mcap";

/// One QoS offer as rosbag2 stores it (rmw enum values; durations [ns], -1 = infinite).
struct QosProfile {
  int history = 1;  ///< rmw: 1 keep last, 2 keep all, 3 unknown
  int depth = 1;
  int reliability = 1;  ///< rmw: 1 reliable, 2 best effort
  int durability = 2;   ///< rmw: 1 transient local, 2 volatile
  int64_t deadline_ns = -1;
  int64_t lifespan_ns = -1;
  int liveliness = 1;  ///< rmw: 1 automatic
  int64_t liveliness_lease_duration_ns = -1;
};
/// The YAML text rosbag2 (metadata < 9) keeps in topics.offered_qos_profiles:
/// a sequence of maps with history/depth/reliability/durability/deadline{sec,nsec}/...
std::string offered_qos_yaml(const std::vector<QosProfile>& offers);
/// The same offers as metadata version 9 writes them (in metadata.yaml and in an
/// MCAP channel's "offered_qos_profiles"): enum names instead of numbers
/// (history keep_last/keep_all/unknown, reliability reliable/best_effort,
/// durability transient_local/volatile, liveliness automatic/manual_by_topic).
/// Takes offered_qos_yaml() text (or version-9 text, returned as is).
std::string offered_qos_yaml_v9(const std::string& offered_qos_yaml_text);

struct TopicInfo {
  std::string name;  ///< ROS name, "/swarm/states"
  std::string type;  ///< ROS type, "swarmsight_msgs/msg/DroneState"
  std::string serialization_format = "cdr";
  std::string offered_qos_profiles;  ///< offered_qos_yaml(...) ("" = unknown); as read: the file's text
  /// RIHS01 type hash (metadata >= 7, MCAP channel "topic_type_hash"); "" until
  /// swarmsight computes type hashes (docs/recording.md).
  std::string type_description_hash;
};

struct TopicCount {
  TopicInfo topic;
  uint64_t message_count = 0;
};

/// What metadata.yaml says (and what `swarmsight bag info` prints).
struct BagMetadata {
  int version = kMetadataVersion;
  std::string storage_identifier = "sqlite3";
  int64_t starting_time_ns = 0;  ///< first message's timestamp [ns since epoch]
  int64_t duration_ns = 0;       ///< last - first [ns]
  uint64_t message_count = 0;
  std::vector<TopicCount> topics;
  std::vector<std::string> relative_file_paths;
  std::string ros_distro;  ///< version >= 8 ("jazzy" in our MCAP bags)

  /// The rosbag2 YAML map (without the rosbag2_bagfile_information root key).
  std::string to_yaml_map() const;
  /// The whole metadata.yaml text.
  std::string to_file_text() const;
  /// Parses metadata.yaml; throws BagError naming `source` and the missing key.
  static BagMetadata from_file_text(const std::string& text, const std::string& source);

 private:
  static BagMetadata parse_metadata(const std::string& text, const std::string& source);
};

/// Writes one bag. Messages are buffered in a transaction and committed by
/// flush() (call it about once a second) and by close(); a killed process
/// loses at most the uncommitted tail, and the db3 stays readable
/// (`ros2 bag reindex` rebuilds a missing metadata.yaml). Not thread-safe:
/// the caller serialises calls.
class BagWriter {
 public:
  /// Creates folder `dir` (it must not exist, or be empty) and <dir>/<name>_0.db3
  /// (storage "sqlite3") or <dir>/<name>_0.mcap (storage "mcap": zstd chunks,
  /// message definitions of every known type, metadata version 9).
  explicit BagWriter(const std::string& dir, const std::string& storage = kStorageSqlite3);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// Registers a topic (once per name); returns its id. Throws on a second
  /// registration of the same name with another type.
  int add_topic(const TopicInfo& t);
  /// Changes a topic's offered QoS text (known only after discovery).
  void set_offered_qos(int topic_id, const std::string& yaml);
  /// One message: receive time [ns since epoch] and the serialized bytes.
  void write(int topic_id, int64_t timestamp_ns, const uint8_t* data, size_t size);
  void flush();
  /// Commits, writes the metadata table row and metadata.yaml. Idempotent.
  BagMetadata close();

  uint64_t count(int topic_id) const;
  uint64_t total() const { return total_; }
  /// The storage file (.db3 or .mcap).
  const std::string& db_path() const { return db_path_; }
  const std::string& dir() const { return dir_; }
  const std::string& storage() const { return storage_; }
  std::vector<TopicCount> topics() const;

 private:
  void exec(const char* sql);
  void begin();
  std::string dir_, db_path_, file_name_, storage_;
  std::unique_ptr<mcap::Writer> mcap_;            // storage "mcap"
  std::map<std::string, uint16_t> mcap_schemas_;  // ROS type -> schema id
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  bool in_tx_ = false, closed_ = false;
  struct Topic {
    TopicInfo info;
    uint64_t count = 0;
  };
  std::map<int, Topic> topics_;
  uint64_t total_ = 0;
  int64_t t_min_ = INT64_MAX, t_max_ = INT64_MIN;
};

/// One stored message.
struct BagMessage {
  int64_t timestamp_ns = 0;
  std::string topic;
  std::vector<uint8_t> data;
};

/// Reads a rosbag2 bag of either storage: sqlite3 (ours or one `ros2 bag record
/// -s sqlite3` made: schemas 1-4 use the columns read here) or MCAP (ours or
/// rosbag2_storage_mcap's; read by a linear scan, so a file cut by a killed
/// recorder is read up to its last complete chunk). Messages come in rosbag2's
/// read order: by timestamp, then by row id / position in the file.
class BagReader {
 public:
  /// `path`: the bag folder (metadata.yaml names the files; without one, every
  /// *.db3, or else every *.mcap, in it) or a single .db3 / .mcap file.
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::vector<TopicCount>& topics() const { return topics_; }
  /// metadata.yaml if the folder has one.
  const std::optional<BagMetadata>& metadata() const { return metadata_; }
  /// Metadata computed from the db3 files (counts, first/last timestamp).
  BagMetadata metadata_from_db() const;
  int schema_version() const { return schema_version_; }  ///< sqlite3 only
  const std::vector<std::string>& files() const { return files_; }
  const std::string& storage_identifier() const { return storage_; }
  /// MCAP: per file, why the scan stopped before the end ("" = the file is complete).
  const std::vector<std::string>& incomplete_files() const { return incomplete_; }

  /// Calls `fn` for every message (in the order above) whose topic is in
  /// `topics` (empty = all); stops early when fn returns false.
  void for_each(const std::vector<std::string>& topics, const std::function<bool(const BagMessage&)>& fn) const;

 private:
  void open_mcap();
  void open_files();  // the constructor's sqlite part (it closes what it opened on error)
  std::vector<std::string> files_;
  std::string storage_ = kStorageSqlite3;
  std::vector<std::string> incomplete_;
  std::vector<sqlite3*> dbs_;
  std::vector<TopicCount> topics_;
  std::optional<BagMetadata> metadata_;
  int schema_version_ = 0;
  std::map<std::string, std::pair<int64_t, int64_t>> time_range_;  // per topic: first, last
};

}  // namespace swarmsight::bag
