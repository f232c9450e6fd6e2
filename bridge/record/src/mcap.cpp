#include "swarmsight/bag/mcap.hpp"

#include <fcntl.h>
#include <lz4frame.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>

namespace swarmsight::bag::mcap {

namespace {

constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// ---- little-endian serialization -------------------------------------------
template <class T>
void le(std::string& s, T v) {
  for (size_t i = 0; i < sizeof(T); ++i) s.push_back(static_cast<char>((static_cast<uint64_t>(v) >> (8 * i)) & 0xff));
}
void str(std::string& s, const std::string& v) {
  le<uint32_t>(s, static_cast<uint32_t>(v.size()));
  s += v;
}
void str_map(std::string& s, const std::map<std::string, std::string>& m) {
  std::string body;
  for (const auto& [k, v] : m) str(body, k), str(body, v);
  le<uint32_t>(s, static_cast<uint32_t>(body.size()));
  s += body;
}
std::string record(uint8_t op, const std::string& content) {
  std::string r;
  r.push_back(static_cast<char>(op));
  le<uint64_t>(r, content.size());
  return r + content;
}
std::string schema_record(const Schema& s) {
  std::string c;
  le<uint16_t>(c, s.id);
  str(c, s.name);
  str(c, s.encoding);
  str(c, s.data);  // uint32 length-prefixed bytes
  return record(kSchema, c);
}
std::string channel_record(const Channel& ch) {
  std::string c;
  le<uint16_t>(c, ch.id);
  le<uint16_t>(c, ch.schema_id);
  str(c, ch.topic);
  str(c, ch.message_encoding);
  str_map(c, ch.metadata);
  return record(kChannel, c);
}

// ---- parsing ------------------------------------------------------------------
struct Cursor {
  const uint8_t* p;
  size_t n;
  bool ok = true;
  template <class T>
  T get() {
    if (n < sizeof(T)) {
      ok = false;
      return 0;
    }
    uint64_t v = 0;
    for (size_t i = 0; i < sizeof(T); ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
    p += sizeof(T), n -= sizeof(T);
    return static_cast<T>(v);
  }
  std::string bytes(uint64_t len) {
    if (n < len) {
      ok = false;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(p), len);
    p += len, n -= len;
    return s;
  }
  std::string string() { return bytes(get<uint32_t>()); }
  std::map<std::string, std::string> string_map() {
    const uint32_t len = get<uint32_t>();
    if (!ok || n < len) {
      ok = false;
      return {};
    }
    Cursor sub{p, len};
    std::map<std::string, std::string> m;
    while (sub.ok && sub.n > 0) {
      std::string k = sub.string();
      std::string v = sub.string();
      if (sub.ok) m[k] = v;
    }
    ok = sub.ok;
    p += len, n -= len;
    return m;
  }
};

const std::array<uint32_t, 256>& crc_table() {
  static const std::array<uint32_t, 256> t = [] {
    std::array<uint32_t, 256> out{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      out[i] = c;
    }
    return out;
  }();
  return t;
}

}  // namespace

const char* compression_name(Compression c) {
  switch (c) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";
}

uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc) {
  const auto& t = crc_table();
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) crc = t[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

// ---------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------

Writer::Writer(const std::string& path, WriterOptions opts) : path_(path), opts_(std::move(opts)) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) throw McapError(path_ + ": cannot create: " + std::strerror(errno));
  std::string h;
  str(h, opts_.profile);
  str(h, opts_.library);
  put(std::string(kMagic, 8) + record(kHeader, h));
}

Writer::~Writer() {
  try {
    close();
  } catch (const std::exception&) {
    // A destructor must not throw; close() explicitly to see the error.
  }
  if (fd_ >= 0) ::close(fd_);
}

void Writer::put(const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw McapError(path_ + ": write failed: " + std::strerror(errno));
    }
    done += static_cast<size_t>(w);
  }
  offset_ += bytes.size();
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (closed_) throw McapError(path_ + ": closed");
  const auto id = static_cast<uint16_t>(schemas_.size() + 1);
  schemas_[id] = Schema{id, name, encoding, data};
  schema_written_[id] = false;
  return id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                             const std::map<std::string, std::string>& metadata) {
  if (closed_) throw McapError(path_ + ": closed");
  if (schema_id != 0 && !schemas_.count(schema_id))
    throw McapError(path_ + ": channel " + topic + " refers to unknown schema " + std::to_string(schema_id));
  if (channels_.size() >= 65535) throw McapError(path_ + ": more than 65535 channels");
  const auto id = static_cast<uint16_t>(channels_.size() + 1);
  channels_[id] = Channel{id, schema_id, topic, message_encoding, metadata};
  channel_written_[id] = false;
  return id;
}

bool Writer::set_channel_metadata(uint16_t channel_id, const std::map<std::string, std::string>& metadata) {
  auto it = channels_.find(channel_id);
  if (it == channels_.end()) throw McapError(path_ + ": unknown channel " + std::to_string(channel_id));
  if (channel_written_[channel_id]) return it->second.metadata == metadata;
  it->second.metadata = metadata;
  return true;
}

bool Writer::channel_written(uint16_t channel_id) const {
  auto it = channel_written_.find(channel_id);
  return it != channel_written_.end() && it->second;
}

void Writer::put_record_to_chunk(const std::string& rec, bool is_message, uint16_t channel_id, uint64_t log_time) {
  if (is_message) {
    chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
    chunk_start_ = std::min(chunk_start_, log_time);
    chunk_end_ = std::max(chunk_end_, log_time);
    chunk_has_messages_ = true;
  }
  chunk_ += rec;
}

void Writer::write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                   const uint8_t* data, size_t size) {
  if (closed_) throw McapError(path_ + ": closed");
  auto it = channels_.find(channel_id);
  if (it == channels_.end()) throw McapError(path_ + ": unknown channel " + std::to_string(channel_id));
  // The channel (and its schema) go at the head of the chunk of its first
  // message, written at flush(): so every chunk decodes with what precedes it,
  // and metadata set until then (QoS learnt from discovery) is in the record.
  if (!channel_written_[channel_id] &&
      std::find(chunk_new_channels_.begin(), chunk_new_channels_.end(), channel_id) == chunk_new_channels_.end())
    chunk_new_channels_.push_back(channel_id);
  std::string c;
  c.reserve(22 + size);
  le<uint16_t>(c, channel_id);
  le<uint32_t>(c, sequence);
  le<uint64_t>(c, log_time);
  le<uint64_t>(c, publish_time);
  c.append(reinterpret_cast<const char*>(data), size);
  put_record_to_chunk(record(kMessage, c), true, channel_id, log_time);
  ++message_count_;
  ++channel_counts_[channel_id];
  t_min_ = std::min(t_min_, log_time);
  t_max_ = std::max(t_max_, log_time);
  if (chunk_.size() >= opts_.chunk_size) flush();
}

void Writer::flush() {
  if (closed_ || chunk_.empty()) return;
  std::string head;
  for (uint16_t id : chunk_new_channels_) {
    const Channel& ch = channels_.at(id);
    if (ch.schema_id != 0 && !schema_written_[ch.schema_id]) {
      head += schema_record(schemas_.at(ch.schema_id));
      schema_written_[ch.schema_id] = true;
    }
    head += channel_record(ch);
    channel_written_[id] = true;
  }
  chunk_new_channels_.clear();
  if (!head.empty()) {
    chunk_.insert(0, head);
    for (auto& [ch, entries] : chunk_index_)
      for (auto& e : entries) e.second += head.size();
  }
  const auto* raw = reinterpret_cast<const uint8_t*>(chunk_.data());
  std::string compressed;
  switch (opts_.compression) {
    case Compression::kZstd: {
      compressed.resize(ZSTD_compressBound(chunk_.size()));
      const size_t n =
          ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), opts_.zstd_level);
      if (ZSTD_isError(n)) throw McapError(path_ + ": zstd: " + ZSTD_getErrorName(n));
      compressed.resize(n);
      break;
    }
    case Compression::kLz4: {
      LZ4F_preferences_t prefs = LZ4F_INIT_PREFERENCES;
      compressed.resize(LZ4F_compressFrameBound(chunk_.size(), &prefs));
      const size_t n = LZ4F_compressFrame(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), &prefs);
      if (LZ4F_isError(n)) throw McapError(path_ + ": lz4: " + LZ4F_getErrorName(n));
      compressed.resize(n);
      break;
    }
    case Compression::kNone:
      compressed = chunk_;
      break;
  }
  const bool any = chunk_has_messages_;
  std::string c;
  le<uint64_t>(c, any ? chunk_start_ : 0);
  le<uint64_t>(c, any ? chunk_end_ : 0);
  le<uint64_t>(c, chunk_.size());
  le<uint32_t>(c, crc32(raw, chunk_.size()));
  str(c, compression_name(opts_.compression));
  le<uint64_t>(c, compressed.size());
  c += compressed;
  std::string out = record(kChunk, c);
  ChunkIndex ci{any ? chunk_start_ : 0, any ? chunk_end_ : 0, offset_, out.size(), 0,
                compressed.size(),      chunk_.size(),        {}};
  for (const auto& [ch, entries] : chunk_index_) {
    std::string m;
    le<uint16_t>(m, ch);
    le<uint32_t>(m, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) le<uint64_t>(m, t), le<uint64_t>(m, off);
    ci.index_offsets[ch] = offset_ + out.size();
    const std::string rec = record(kMessageIndex, m);
    ci.index_length += rec.size();
    out += rec;
  }
  put(out);  // the chunk and its indexes in one write(2)
  chunk_indexes_.push_back(ci);
  ++chunk_count_;
  chunk_.clear();
  chunk_index_.clear();
  chunk_start_ = UINT64_MAX;
  chunk_end_ = 0;
  chunk_has_messages_ = false;
}

void Writer::add_metadata(const std::string& name, const std::map<std::string, std::string>& entries) {
  if (closed_) throw McapError(path_ + ": closed");
  metadata_.emplace_back(name, entries);
}

void Writer::close() {
  if (closed_) return;
  flush();
  // Topics without a message: their schema and channel in the data section too,
  // so a reader that scans without the summary lists them.
  std::string tail;
  for (const auto& [id, ch] : channels_) {
    if (channel_written_[id]) continue;
    if (ch.schema_id != 0 && !schema_written_[ch.schema_id]) {
      tail += schema_record(schemas_.at(ch.schema_id));
      schema_written_[ch.schema_id] = true;
    }
    tail += channel_record(ch);
    channel_written_[id] = true;
  }
  std::vector<std::pair<uint64_t, uint64_t>> meta_pos;  // offset, length
  for (const auto& [name, entries] : metadata_) {
    std::string c;
    str(c, name);
    str_map(c, entries);
    const std::string rec = record(kMetadata, c);
    meta_pos.emplace_back(offset_ + tail.size(), rec.size());
    tail += rec;
  }
  put(tail);
  {
    std::string c;
    le<uint32_t>(c, 0);  // data section CRC not computed (0 = not available)
    put(record(kDataEnd, c));
  }

  // ---- summary ----
  const uint64_t summary_start = offset_;
  std::string summary;
  std::vector<std::tuple<uint8_t, uint64_t, uint64_t>> groups;  // opcode, start, length
  auto group = [&](uint8_t op, const std::string& recs) {
    if (recs.empty()) return;
    groups.emplace_back(op, summary_start + summary.size(), recs.size());
    summary += recs;
  };
  std::string g;
  for (const auto& [id, s] : schemas_) g += schema_record(s);
  group(kSchema, g);
  g.clear();
  for (const auto& [id, ch] : channels_) g += channel_record(ch);
  group(kChannel, g);
  {
    std::string c;
    le<uint64_t>(c, message_count_);
    le<uint16_t>(c, static_cast<uint16_t>(schemas_.size()));
    le<uint32_t>(c, static_cast<uint32_t>(channels_.size()));
    le<uint32_t>(c, 0);  // attachments
    le<uint32_t>(c, static_cast<uint32_t>(metadata_.size()));
    le<uint32_t>(c, chunk_count_);
    le<uint64_t>(c, message_count_ ? t_min_ : 0);
    le<uint64_t>(c, message_count_ ? t_max_ : 0);
    std::string counts;
    for (const auto& [id, ch] : channels_) {
      le<uint16_t>(counts, id);
      auto it = channel_counts_.find(id);
      le<uint64_t>(counts, it == channel_counts_.end() ? 0 : it->second);
    }
    le<uint32_t>(c, static_cast<uint32_t>(counts.size()));
    c += counts;
    group(kStatistics, record(kStatistics, c));
  }
  g.clear();
  for (const auto& ci : chunk_indexes_) {
    std::string c;
    le<uint64_t>(c, ci.start_time);
    le<uint64_t>(c, ci.end_time);
    le<uint64_t>(c, ci.offset);
    le<uint64_t>(c, ci.length);
    std::string offs;
    for (const auto& [ch, off] : ci.index_offsets) le<uint16_t>(offs, ch), le<uint64_t>(offs, off);
    le<uint32_t>(c, static_cast<uint32_t>(offs.size()));
    c += offs;
    le<uint64_t>(c, ci.index_length);
    str(c, compression_name(opts_.compression));
    le<uint64_t>(c, ci.compressed_size);
    le<uint64_t>(c, ci.uncompressed_size);
    g += record(kChunkIndex, c);
  }
  group(kChunkIndex, g);
  g.clear();
  for (size_t i = 0; i < metadata_.size(); ++i) {
    std::string c;
    le<uint64_t>(c, meta_pos[i].first);
    le<uint64_t>(c, meta_pos[i].second);
    str(c, metadata_[i].first);
    g += record(kMetadataIndex, c);
  }
  group(kMetadataIndex, g);
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& [op, start, len] : groups) {
    std::string c;
    le<uint8_t>(c, op);
    le<uint64_t>(c, start);
    le<uint64_t>(c, len);
    summary += record(kSummaryOffset, c);
  }
  // Footer; its CRC covers the summary through summary_offset_start.
  std::string footer;
  footer.push_back(static_cast<char>(kFooter));
  le<uint64_t>(footer, 20);
  le<uint64_t>(footer, summary_start);
  le<uint64_t>(footer, summary_offset_start);
  std::string crc_input = summary + footer;
  le<uint32_t>(footer, crc32(reinterpret_cast<const uint8_t*>(crc_input.data()), crc_input.size()));
  put(summary + footer + std::string(kMagic, 8));
  closed_ = true;
  // No fsync: like rosbag2, the file is left to the page cache (a sync per bag
  // close took seconds on a loaded disk).
}

// ---------------------------------------------------------------------------
// Reader
// ---------------------------------------------------------------------------

Reader::Reader(const std::string& path, uint64_t length) : path_(path), length_(length) {
  std::ifstream f(path_, std::ios::binary);
  if (!f) throw McapError(path_ + ": cannot open");
  f.seekg(0, std::ios::end);
  length_ = std::min<uint64_t>(length_, static_cast<uint64_t>(f.tellg()));
  f.seekg(0);
  if (length_ < 8 + 9) throw McapError(path_ + ": not an MCAP file (too short)");
  char magic[8];
  if (!f.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0)
    throw McapError(path_ + ": not an MCAP file (no magic \\x89MCAP0\\r\\n)");
  uint8_t op = 0;
  char lenb[8];
  if (!f.read(reinterpret_cast<char*>(&op), 1) || !f.read(lenb, 8) || op != kHeader)
    throw McapError(path_ + ": the file does not start with a Header record");
  Cursor lc{reinterpret_cast<const uint8_t*>(lenb), 8};
  const uint64_t len = lc.get<uint64_t>();
  if (len > (1u << 20)) throw McapError(path_ + ": Header record of " + std::to_string(len) + " bytes");
  std::string body(len, '\0');
  if (17 + len > length_ || !f.read(body.data(), static_cast<std::streamsize>(len)))
    throw McapError(path_ + ": truncated Header");
  Cursor c{reinterpret_cast<const uint8_t*>(body.data()), body.size()};
  profile_ = c.string();
  library_ = c.string();
  if (!c.ok) throw McapError(path_ + ": malformed Header");
}

bool Reader::records(const uint8_t* p, size_t n, bool in_chunk, ScanResult& r,
                     const std::function<bool(const Channel&, const Message&)>& fn, bool& stop) {
  Cursor c{p, n};
  while (c.n > 0 && !stop) {
    const uint8_t op = c.get<uint8_t>();
    const uint64_t len = c.get<uint64_t>();
    if (!c.ok || c.n < len) {
      r.problem = "chunk holds a record cut short";
      return false;
    }
    Cursor rc{c.p, static_cast<size_t>(len)};
    c.p += len, c.n -= len;
    if (op == kSchema) {
      Schema s;
      s.id = rc.get<uint16_t>();
      s.name = rc.string();
      s.encoding = rc.string();
      s.data = rc.string();
      if (rc.ok && s.id != 0) schemas_[s.id] = s;
    } else if (op == kChannel) {
      Channel ch;
      ch.id = rc.get<uint16_t>();
      ch.schema_id = rc.get<uint16_t>();
      ch.topic = rc.string();
      ch.message_encoding = rc.string();
      ch.metadata = rc.string_map();
      if (rc.ok) channels_[ch.id] = ch;
    } else if (op == kMessage) {
      Message m;
      m.channel_id = rc.get<uint16_t>();
      m.sequence = rc.get<uint32_t>();
      m.log_time = rc.get<uint64_t>();
      m.publish_time = rc.get<uint64_t>();
      if (!rc.ok) {
        r.problem = "malformed Message record";
        return false;
      }
      m.data = rc.p;
      m.size = rc.n;
      auto it = channels_.find(m.channel_id);
      if (it == channels_.end()) {
        r.problem = "a message on channel " + std::to_string(m.channel_id) + " before its Channel record";
        return false;
      }
      ++r.messages;
      if (!fn(it->second, m)) stop = true;
    } else if (op == kMetadata && !in_chunk) {
      std::string name = rc.string();
      auto entries = rc.string_map();
      if (rc.ok) metadata_.emplace_back(name, entries);
    }
    // Other records (indexes, attachments, private ones) carry nothing the scan needs.
  }
  return true;
}

ScanResult Reader::scan(const std::function<bool(const Channel&, const Message&)>& fn) {
  ScanResult r;
  schemas_.clear();
  channels_.clear();
  metadata_.clear();
  std::ifstream f(path_, std::ios::binary);
  if (!f) {
    r.problem = "cannot open";
    return r;
  }
  f.seekg(0, std::ios::end);
  const uint64_t size = std::min<uint64_t>(length_, static_cast<uint64_t>(f.tellg()));
  f.seekg(8);
  uint64_t pos = 8;
  bool stop = false;
  std::string body, raw;
  while (!stop) {
    r.valid_bytes = pos;
    if (pos == size) {
      r.truncated = true;
      r.problem = "the file ends without DataEnd/Footer (the writer did not close it)";
      return r;
    }
    if (size - pos < 9) {
      r.truncated = true;
      r.problem = "the file ends inside a record header at byte " + std::to_string(pos);
      return r;
    }
    uint8_t hdr[9];
    f.read(reinterpret_cast<char*>(hdr), 9);
    Cursor hc{hdr + 1, 8};
    const uint8_t op = hdr[0];
    const uint64_t len = hc.get<uint64_t>();
    if (len > size - pos - 9) {
      r.truncated = true;
      char opcode[8];
      std::snprintf(opcode, sizeof opcode, "0x%02X", op);
      r.problem = std::string("the file ends inside a record (opcode ") + opcode + ", " + std::to_string(len) +
                  " bytes) at byte " + std::to_string(pos);
      return r;
    }
    body.resize(len);
    if (!f.read(body.data(), static_cast<std::streamsize>(len))) {
      r.problem = "read error at byte " + std::to_string(pos);
      return r;
    }
    const auto* b = reinterpret_cast<const uint8_t*>(body.data());
    if (op == kDataEnd || op == kFooter) {
      r.valid_bytes = pos + 9 + len;
      r.complete = true;
      return r;
    }
    if (op == kChunk) {
      Cursor c{b, body.size()};
      c.get<uint64_t>();  // start
      c.get<uint64_t>();  // end
      const uint64_t usize = c.get<uint64_t>();
      const uint32_t crc = c.get<uint32_t>();
      const std::string comp = c.string();
      const uint64_t csize = c.get<uint64_t>();
      if (!c.ok || c.n < csize) {
        r.problem = "malformed Chunk at byte " + std::to_string(pos);
        return r;
      }
      if (comp.empty()) {
        raw.assign(reinterpret_cast<const char*>(c.p), csize);
      } else if (comp == "zstd") {
        raw.resize(usize);
        const size_t n = ZSTD_decompress(raw.data(), usize, c.p, csize);
        if (ZSTD_isError(n) || n != usize) {
          r.problem = "zstd chunk at byte " + std::to_string(pos) + " does not decompress";
          return r;
        }
      } else if (comp == "lz4") {
        raw.resize(usize);
        LZ4F_dctx* ctx = nullptr;
        LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION);
        std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> guard(ctx, &LZ4F_freeDecompressionContext);
        size_t out_n = usize, in_n = csize;
        const size_t rc = LZ4F_decompress(ctx, raw.data(), &out_n, c.p, &in_n, nullptr);
        if (LZ4F_isError(rc) || out_n != usize) {
          r.problem = "lz4 chunk at byte " + std::to_string(pos) + " does not decompress";
          return r;
        }
      } else {
        r.problem = "chunk compression '" + comp + "' is not supported (zstd, lz4, none are)";
        return r;
      }
      if (crc != 0 && crc32(reinterpret_cast<const uint8_t*>(raw.data()), raw.size()) != crc) {
        r.problem = "chunk at byte " + std::to_string(pos) + " fails its CRC";
        return r;
      }
      ++r.chunks;
      if (!records(reinterpret_cast<const uint8_t*>(raw.data()), raw.size(), true, r, fn, stop)) return r;
    } else {
      std::string framed;
      framed.push_back(static_cast<char>(op));
      le<uint64_t>(framed, len);
      framed += body;
      if (!records(reinterpret_cast<const uint8_t*>(framed.data()), framed.size(), false, r, fn, stop)) return r;
    }
    pos += 9 + len;
  }
  r.valid_bytes = pos;
  return r;
}

}  // namespace swarmsight::bag::mcap
