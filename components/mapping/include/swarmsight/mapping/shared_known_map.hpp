#pragma once
// The drone's known map as shared, through the container's Blackboard, between
// the local_mapper component (which owns it and inserts sensor data) and the
// observation_executor component (which runs the safety and visibility checks
// on it every tick). Both run on every drone in the same container; the map is
// far too large to send over DDS at the control rate.
//
// Locking: every access, insert or query, holds `mu`. KnownMap is not
// thread-safe even for queries (one reused ray buffer), and the two components
// may run on different executor threads. Inserts take milliseconds (a depth
// frame ~9 ms), so the executor's tick may wait that long; checks take ~30 µs.
#include <cstdint>
#include <mutex>

#include "swarmsight/mapping/known_map.hpp"

namespace swarmsight::mapping {

struct SharedKnownMap {
  explicit SharedKnownMap(const KnownMapParams& p = {}) : map(p) {}
  mutable std::mutex mu;
  KnownMap map;
  std::uint64_t inserts = 0;  ///< successful inserts so far (0: nothing known yet)
  double t_last_insert = 0.0; ///< [s] sensor stamp of the last successful insert
};

/// Blackboard name under which local_mapper shares its SharedKnownMap.
inline constexpr const char* kSharedKnownMap = "local_mapper.known_map";

}  // namespace swarmsight::mapping
