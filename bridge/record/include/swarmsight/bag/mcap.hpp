#pragma once
// MCAP files (https://mcap.dev/spec, format version 0), written and read
// without the mcap library: the subset rosbag2's MCAP storage plugin uses
// (docs/recording.md, "MCAP storage").
//
// Written layout:
//   magic, Header(profile "ros2", library "swarmsight")
//   Chunk* (each: the Schema and Channel records first used in it, then its
//           Messages in write order; compressed with zstd or lz4 frame, or not; CRC32 of the
//           uncompressed records) followed by one Message Index per channel
//   Schema / Channel records of topics that never had a message, Metadata "rosbag2"
//   DataEnd
//   summary: Schema*, Channel*, Statistics, Chunk Index*, Metadata Index*
//   Summary Offset per group, Footer, magic
//
// Crash safety: a chunk and its message indexes are built in memory and
// handed to the kernel with one write(2) when the chunk is full or on
// flush(); nothing else is written until close(). A process killed between
// two flushes leaves every earlier chunk whole in the file (the page cache
// survives the process); the file lacks DataEnd, summary and footer, so an
// indexed reader refuses it, and Reader::scan() — which reads records from the
// start and needs no summary — returns every message of every complete chunk
// and stops at the first incomplete or damaged record.
//
// Pure: POSIX file I/O, libzstd, liblz4; no DDS.
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace swarmsight::bag::mcap {

class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Compression { kNone, kZstd, kLz4 };
/// "" / "zstd" / "lz4": the chunk's compression string.
const char* compression_name(Compression c);

/// CRC-32 (ISO-HDLC, the one MCAP and zlib use) of `n` bytes, continuing `crc`.
uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc = 0);

struct Schema {
  uint16_t id = 0;
  std::string name;      ///< "nav_msgs/msg/Odometry"
  std::string encoding;  ///< "ros2msg", or "" when no definition is known
  std::string data;      ///< the complete definition
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  ///< "cdr"
  std::map<std::string, std::string> metadata;
};

struct WriterOptions {
  Compression compression = Compression::kZstd;
  int zstd_level = 1;                ///< zstd's fastest good level (recording must keep up)
  uint64_t chunk_size = 768 * 1024;  ///< [bytes] uncompressed; a chunk closes when it reaches this (mcap's default)
  std::string profile = "ros2";
  std::string library = "swarmsight";
};

/// Writes one MCAP file. Not thread-safe: the caller serialises calls.
class Writer {
 public:
  /// Creates `path` (must not exist) and writes magic + Header.
  Writer(const std::string& path, WriterOptions opts);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Registers a schema (id 1, 2, ...); its record heads the first chunk that uses it.
  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// Registers a channel (id 1, 2, ...).
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata);
  /// Changes a channel's metadata until its record is written (at the flush of
  /// the chunk of its first message); false and no change after, because all
  /// copies of a Channel record must be identical.
  bool set_channel_metadata(uint16_t channel_id, const std::map<std::string, std::string>& metadata);
  bool channel_written(uint16_t channel_id) const;
  /// One message [log_time, publish_time: ns since epoch].
  void write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time, const uint8_t* data,
             size_t size);
  /// Writes the open chunk (if it has messages) with its message indexes, in one write(2).
  void flush();
  /// A Metadata record (written at close, before DataEnd).
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& entries);
  /// flush, DataEnd, summary, footer. Idempotent.
  void close();

  uint64_t message_count() const { return message_count_; }
  uint32_t chunk_count() const { return chunk_count_; }
  const std::string& path() const { return path_; }

 private:
  struct ChunkIndex {
    uint64_t start_time, end_time, offset, length, index_length, compressed_size, uncompressed_size;
    std::map<uint16_t, uint64_t> index_offsets;
  };
  void put(const std::string& bytes);
  void put_record_to_chunk(const std::string& rec, bool is_message, uint16_t channel_id, uint64_t log_time);

  std::string path_;
  WriterOptions opts_;
  int fd_ = -1;
  uint64_t offset_ = 0;  // bytes in the file so far
  bool closed_ = false;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::map<uint16_t, bool> schema_written_, channel_written_;
  // The open chunk: records (uncompressed) and per channel (log_time, offset in records).
  std::string chunk_;
  std::vector<uint16_t> chunk_new_channels_;  // first used in the open chunk: their records head it at flush
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  uint64_t chunk_start_ = UINT64_MAX, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> metadata_;
  uint64_t message_count_ = 0;
  uint32_t chunk_count_ = 0;
  uint64_t t_min_ = UINT64_MAX, t_max_ = 0;
  std::map<uint16_t, uint64_t> channel_counts_;
};

struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  const uint8_t* data = nullptr;  ///< valid during the callback only
  size_t size = 0;
};

/// What a linear scan found.
struct ScanResult {
  bool complete = false;     ///< DataEnd (or Footer) reached: the file was closed properly
  bool truncated = false;    ///< the file ends inside a record (a killed writer)
  std::string problem;       ///< why the scan stopped early ("" if complete)
  uint64_t valid_bytes = 0;  ///< bytes up to the end of the last whole record read
  uint64_t messages = 0;
  uint64_t chunks = 0;
};

/// Reads an MCAP file from the start, record by record (no summary needed).
class Reader {
 public:
  /// Opens `path` and reads magic + Header; throws McapError naming the file.
  /// `length`: read the file as if it ended there (tests cut a file at every
  /// byte this way without rewriting it); default: its real size.
  explicit Reader(const std::string& path, uint64_t length = UINT64_MAX);

  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }

  /// Calls `fn` for every message in file order (a chunk's messages only once
  /// the whole chunk was read, decompressed and its CRC checked); stops early
  /// when fn returns false. Schemas, channels and metadata records seen are
  /// kept. Never throws for damaged content: the result says where it stopped.
  ScanResult scan(const std::function<bool(const Channel&, const Message&)>& fn);

  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  const std::vector<std::pair<std::string, std::map<std::string, std::string>>>& metadata() const { return metadata_; }

 private:
  bool records(const uint8_t* p, size_t n, bool in_chunk, ScanResult& r,
               const std::function<bool(const Channel&, const Message&)>& fn, bool& stop);
  std::string path_, profile_, library_;
  uint64_t length_ = UINT64_MAX;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> metadata_;
};

}  // namespace swarmsight::bag::mcap
