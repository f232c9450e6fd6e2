#pragma once
// A small buffer of recent images of one stream, keyed by exact header
// stamp, for pairing the depth and gray images of one stereo frame (they are
// published separately with the same stamp). Pure: time is an argument.
//
// The drone_detector component keeps one per stream. When an image arrives it
// first take()s the other stream's image with the same stamp; only if there
// is none yet does it put() its own copy here and wait. Entries leave by
// take() (paired), expire() (partner not seen within a timeout), or put()
// (a full buffer evicts the oldest arrival; a second image with the same
// stamp replaces the first).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

namespace swarmsight::perception {

template <class T>
class StampBuffer {
 public:
  struct Entry {
    int64_t stamp_ns = 0;    ///< header stamp [ns]
    double arrival_s = 0.0;  ///< [s] receive time on the caller's clock
    T value;
  };
  /// Why put() pushed an entry out.
  enum class Displacement : uint8_t { kEvicted, kReplaced };

  /// capacity >= 1 (smaller values are raised to 1).
  explicit StampBuffer(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  /// Removes and returns the entry with exactly this stamp, if any.
  std::optional<Entry> take(int64_t stamp_ns) {
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
      if (it->stamp_ns == stamp_ns) {
        Entry e = std::move(*it);
        entries_.erase(it);
        return e;
      }
    return std::nullopt;
  }

  /// Stores an entry. Returns the entry it pushed out: the previous one with
  /// the same stamp (kReplaced), or the oldest when the buffer was full (kEvicted).
  std::optional<std::pair<Entry, Displacement>> put(int64_t stamp_ns, double arrival_s, T value) {
    std::optional<std::pair<Entry, Displacement>> out;
    if (auto same = take(stamp_ns)) {
      out.emplace(std::move(*same), Displacement::kReplaced);
    } else if (entries_.size() >= capacity_) {
      out.emplace(std::move(entries_.front()), Displacement::kEvicted);
      entries_.pop_front();
    }
    entries_.push_back(Entry{stamp_ns, arrival_s, std::move(value)});
    return out;
  }

  /// Removes and returns (oldest first) the entries that arrived more than
  /// timeout_s before now_s.
  std::vector<Entry> expire(double now_s, double timeout_s) {
    std::vector<Entry> out;
    // Entries are in arrival order, so the expired ones are a prefix.
    while (!entries_.empty() && now_s - entries_.front().arrival_s > timeout_s) {
      out.push_back(std::move(entries_.front()));
      entries_.pop_front();
    }
    return out;
  }

  size_t size() const { return entries_.size(); }
  size_t capacity() const { return capacity_; }

 private:
  size_t capacity_;
  std::deque<Entry> entries_;  // arrival order
};

}  // namespace swarmsight::perception
