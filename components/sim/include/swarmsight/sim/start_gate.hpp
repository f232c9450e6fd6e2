#pragma once
// The simulator's start gate (docs/simulation.md, "The start gate"): the
// flight begins only when the swarm is operational, judged from the
// components' /swarm/status records — one leader and term agreed by every
// drone, that leader's drift_estimator active with every drone in its filter
// and its state / detection writers and drift readers matched, every
// localization_corrector with an accepted drift, and in active mode the
// planner and executors matched on both task topics. Over a lossy link
// discovery takes seconds; starting before it completes would measure
// discovery, not the method.
//
// Pure: status records and wall times go in, a verdict comes out; the
// world_sim component feeds it from DDS.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace swarmsight::sim {

/// One component's /swarm/status sample, as the gate needs it.
struct StatusRecord {
  uint32_t drone_id = 0;
  std::string component;  ///< component instance name, e.g. "drift_estimator"
  bool active = false;
  std::vector<std::pair<std::string, uint64_t>> counters;  ///< counters and matched_* endpoint counts
  double stamp_s = 0.0;  ///< [s] the status's header stamp (the container's clock: sim time in a launch)
};

struct StartGateConfig {
  uint32_t drones = 0;             ///< [1] swarm size
  std::string mode = "active";     ///< vio | passive | active
  bool rendered = false;           ///< detections from n drone_detectors (else one writer: world_sim)
  bool wait_for_swarm = true;      ///< false: operational as soon as the readers matched
  double timeout_s = 60.0;         ///< [s] wall time before the gate gives up
};

class StartGate {
 public:
  enum class Verdict { kWaiting, kOperational, kTimedOut };

  explicit StartGate(StartGateConfig cfg) : cfg_(std::move(cfg)) {}

  /// Keeps the newest record per (drone, component); counters are replaced
  /// key by key (a record need not repeat every counter).
  void on_status(const StatusRecord& r);

  /// The last counter `name` of drone `id`'s component `comp` (nullopt: never seen).
  std::optional<uint64_t> counter(uint32_t id, const std::string& comp, const std::string& name) const;

  /// True when the swarm is operational; otherwise `missing` says what is
  /// still awaited ("drone_2 has no leader; ..."). Always true in vio mode or
  /// without wait_for_swarm.
  bool swarm_ready(std::string& missing) const;

  /// One evaluation at wall time `wall_s`: `readers_ready` is whether every
  /// per-drone reader of the simulator's outputs has matched. The first call
  /// starts the timeout. `why` gets what is missing (waiting / timed out).
  Verdict evaluate(double wall_s, bool readers_ready, std::string& why);

  /// [s] wall time since the first evaluate() (0 before it).
  double waited(double wall_s) const { return started_ ? wall_s - wall0_ : 0.0; }

 private:
  struct Seen {
    bool active = false;
    std::map<std::string, uint64_t> counters;
  };
  StartGateConfig cfg_;
  std::map<std::pair<uint32_t, std::string>, Seen> seen_;
  bool started_ = false;
  double wall0_ = 0.0;
};

}  // namespace swarmsight::sim
