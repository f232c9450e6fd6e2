// StatusThrottle: which /swarm/status messages carry news, so that a radio
// carries the rest at a slow heartbeat (issue 18, wire budget).
//
// A container looks at every component's status each `status_period_s`.
// With a heartbeat (`status_heartbeat_s` > 0) a component's status is sent
// only when it is news, or when `heartbeat_s` passed since it was last sent:
//
//   * the first status of a component;
//   * `active` changed (leadership moved);
//   * the list of counter names changed (a new drop reason, a new endpoint);
//   * some counter *started or stopped changing*: it changed since the last
//     look and had not changed at the look before, or the reverse.
//
// The last rule needs no list of which counters are levels (leader_id, term,
// matched endpoints, pending frames) and which are tallies (updates applied,
// states published): a level changes rarely, so each change is news; a tally
// that grows every period is news when it starts (the first drift accepted,
// the first gate rejection) and when it stops (no drift accepted any more,
// the detections ended), and otherwise rides on the heartbeat. A counter that
// changes every other look is news at every look: such a component costs what
// it cost without the throttle, never more. The summary text is not compared
// (it carries times and running figures).
//
// Pure logic (no DDS), one instance per container, called from its status
// timer only (not thread-safe).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace swarmsight::runtime {

class StatusThrottle {
 public:
  using Counters = std::vector<std::pair<std::string, uint64_t>>;

  /// heartbeat_s = 0: every look sends (no throttle).
  explicit StatusThrottle(double heartbeat_s = 0.0) : heartbeat_s_(heartbeat_s) {}

  /// Looks at the status of `key` (a component's instance name) at time
  /// `now_s` [s, the container's clock]; true = send it now. Remembers what it
  /// saw either way, and what was sent when it returns true.
  bool should_send(const std::string& key, double now_s, bool active, const Counters& counters);

  double heartbeat_s() const { return heartbeat_s_; }
  uint64_t sent() const { return sent_; }          ///< statuses this throttle let through
  uint64_t withheld() const { return withheld_; }  ///< statuses it held back (no news, heartbeat not due)

 private:
  struct Seen {
    bool active = false;
    std::vector<std::string> names;
    std::vector<uint64_t> values;  ///< at the last look
    std::vector<bool> moving;      ///< changed between the two looks before the last
    double sent_at_s = 0.0;
  };

  double heartbeat_s_;
  std::map<std::string, Seen> seen_;
  uint64_t sent_ = 0;
  uint64_t withheld_ = 0;
};

}  // namespace swarmsight::runtime
