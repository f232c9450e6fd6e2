#pragma once
// A hostile participant on the swarm's domain (docs/reliability.md, "Hostile
// peer"): it publishes garbage on every topic the containers read, with our
// own IDL types (it plays an attacker, not a format checker). Its own samples
// carry header.frame_id "hostile" so the test can tell them from the swarm's.
// Deterministic: one seeded generator, rounds in a fixed order.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>

#include "test_support.hpp"

namespace swarmsight::testing {

class HostilePeer {
 public:
  /// `drones`: the honest ids 0..drones-1 (per-drone topics are attacked for each).
  /// `as_drone`: nullopt = an outsider (USER_DATA role "tool"), so every sample
  /// claiming a drone is refused by the containers' sender binding; an id =
  /// an insider announcing that drone id (role "drone", cannot lead), as a
  /// drone with valid credentials gone rogue: it then speaks for itself
  /// (states, leader announcements, drift, snapshots, tasks, statuses carry
  /// its own id) and its values must be refused on their merits.
  HostilePeer(int drones, uint32_t seed, std::optional<uint32_t> as_drone = std::nullopt);
  ~HostilePeer();

  /// One round of every kind of garbage on every topic, at sim time `t` [s]
  /// (the swarm's clock, from /clock).
  void round(double t);
  /// States of random unknown ids at `rate_hz` for `seconds` of wall time (the flood).
  void flood_states(double t, double rate_hz, double seconds);
  /// `n` valid-looking states of new ids ≥ 1000 (to hit the drift estimator's id cap).
  void invent_drones(double t, int n);

  /// Samples written per topic (ROS name) and refused by DDS.
  const std::map<std::string, uint64_t>& written() const { return written_; }
  uint64_t refused() const { return refused_; }
  /// The newest /clock heard (nullopt-like: < 0 before any).
  double clock() const;

 private:
  struct Writers;
  void count(const std::string& topic, bool ok);

  int drones_;
  std::optional<uint32_t> as_drone_;
  std::mt19937_64 rng_;
  TestParticipant tp_;
  std::unique_ptr<Writers> w_;
  std::map<std::string, uint64_t> written_;
  uint64_t refused_ = 0;
  uint64_t seq_ = 0;
};

}  // namespace swarmsight::testing
