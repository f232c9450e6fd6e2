#pragma once
// Pure bookkeeping of what a drone hears of the swarm (no DDS): per peer the
// message count, rate, sequence gaps (lost on the radio), reordering, stale or
// invalid states, and liveness (a peer silent for `dead_after_s` is lost; it
// rejoins when heard again). Time is passed in.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace swarmsight::monitoring {

struct PeerStats {
  uint64_t received = 0;
  uint64_t lost = 0;        ///< sequence numbers never seen
  uint64_t reordered = 0;   ///< arrived after a newer one
  uint64_t duplicates = 0;
  uint64_t restarts = 0;    ///< sequence went back to 1: the peer restarted
  double first_rx = 0.0;
  double last_rx = 0.0;
  uint64_t last_seq = 0;
  bool alive = true;
  uint64_t rejoins = 0;
  double rate_hz(double now) const {
    return received > 1 && last_rx > first_rx ? (received - 1) / (last_rx - first_rx) : 0.0;
  }
};

enum class StateVerdict { kOk, kStale, kInvalid, kUnexpected, kReordered, kDuplicate };

class SwarmMonitor {
 public:
  /// expected: ids that should be present (empty = any id is accepted).
  SwarmMonitor(std::vector<uint32_t> expected, double dead_after_s, double max_age_s)
      : expected_(std::move(expected)), dead_after_s_(dead_after_s), max_age_s_(max_age_s) {}

  /// One received state: sender id, its seq, its stamp [s], whether its numbers
  /// are finite, and the receive time [s].
  StateVerdict on_state(uint32_t id, uint64_t seq, double stamp, bool finite, double now);

  /// Marks peers silent for dead_after_s as lost; returns the ids that just died.
  std::vector<uint32_t> check_liveness(double now);

  const std::map<uint32_t, PeerStats>& peers() const { return peers_; }
  std::vector<uint32_t> alive(double now) const;
  /// "3 peers: drone_1 98 msgs 19.8 Hz lost 0; ..." (for logs and summaries).
  std::string summary(double now) const;

 private:
  std::vector<uint32_t> expected_;
  double dead_after_s_;
  double max_age_s_;
  std::map<uint32_t, PeerStats> peers_;
};

}  // namespace swarmsight::monitoring
