#include "swarmsight/sim/start_gate.hpp"

#include "swarmsight/common/topic_names.hpp"

namespace swarmsight::sim {

void StartGate::on_status(const StatusRecord& r) {
  Seen& s = seen_[{r.drone_id, r.component}];
  s.active = r.active;
  for (const auto& [name, value] : r.counters) s.counters[name] = value;
}

std::optional<uint64_t> StartGate::counter(uint32_t id, const std::string& comp, const std::string& name) const {
  const auto it = seen_.find({id, comp});
  if (it == seen_.end()) return std::nullopt;
  const auto c = it->second.counters.find(name);
  if (c == it->second.counters.end()) return std::nullopt;
  return c->second;
}

bool StartGate::swarm_ready(std::string& missing) const {
  missing.clear();
  if (cfg_.mode == "vio" || !cfg_.wait_for_swarm) return true;
  const uint32_t n = cfg_.drones;
  auto at_least = [&](uint32_t id, const char* comp, const std::string& name, uint64_t want) {
    const auto v = counter(id, comp, name);
    if (v && *v >= want) return true;
    missing += "drone_" + std::to_string(id) + " " + comp + " " + name + " " + (v ? std::to_string(*v) : "?") + "/" +
               std::to_string(want) + "; ";
    return false;
  };
  // One leader and term, agreed by every drone.
  std::optional<std::pair<uint64_t, uint64_t>> agreed;  // (leader_id, term)
  bool one_leader = true;
  for (uint32_t i = 0; i < n; ++i) {
    const auto has = counter(i, "leader_election", "has_leader");
    const auto id = counter(i, "leader_election", "leader_id");
    const auto term = counter(i, "leader_election", "term");
    if (!has || !*has || !id || !term) {
      missing += "drone_" + std::to_string(i) + " has no leader; ";
      one_leader = false;
      continue;
    }
    if (!agreed) agreed = {*id, *term};
    if (*agreed != std::make_pair(*id, *term)) {
      missing += "drones disagree on the leader; ";
      one_leader = false;
    }
  }
  if (!one_leader || !agreed) return false;
  const auto leader = static_cast<uint32_t>(agreed->first);
  const auto lit = seen_.find({leader, "drift_estimator"});
  if (lit == seen_.end() || !lit->second.active) {
    missing += "drone_" + std::to_string(leader) + " drift_estimator not active yet; ";
    return false;
  }
  namespace t = swarmsight::topics;
  const uint64_t detection_writers = cfg_.rendered ? n : 1;
  bool ok = at_least(leader, "drift_estimator", "filter_drones", n);
  ok = at_least(leader, "drift_estimator", std::string("matched_writers:") + t::kStates, n) && ok;
  ok = at_least(leader, "drift_estimator", std::string("matched_writers:") + t::kDetections, detection_writers) && ok;
  ok = at_least(leader, "drift_estimator", std::string("matched_readers:") + t::kDrift, n) && ok;
  for (uint32_t i = 0; i < n; ++i) ok = at_least(i, "localization_corrector", "drifts_accepted", 1) && ok;
  if (cfg_.mode == "active") {
    ok = at_least(leader, "yaw_planner", std::string("matched_readers:") + t::kObservationTasks, n) && ok;
    ok = at_least(leader, "yaw_planner", std::string("matched_writers:") + t::kTaskStatus, n) && ok;
    for (uint32_t i = 0; i < n; ++i) {
      ok = at_least(i, "observation_executor", std::string("matched_writers:") + t::kObservationTasks, 1) && ok;
      ok = at_least(i, "observation_executor", std::string("matched_readers:") + t::kTaskStatus, 1) && ok;
    }
  }
  return ok;
}

StartGate::Verdict StartGate::evaluate(double wall_s, bool readers_ready, std::string& why) {
  if (!started_) {
    started_ = true;
    wall0_ = wall_s;
  }
  why.clear();
  if (readers_ready && swarm_ready(why)) return Verdict::kOperational;
  if (!readers_ready) why = "the simulator's readers have not all matched";
  if (wall_s - wall0_ > cfg_.timeout_s) return Verdict::kTimedOut;
  return Verdict::kWaiting;
}

}  // namespace swarmsight::sim
