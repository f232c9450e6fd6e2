#pragma once
// The leader this container's leader_election follows, shared on the
// container's blackboard (docs/security.md, section 4): the localization
// corrector takes drift estimates, and the observation executor tasks, only
// from it, so a drone that is not the elected leader (e.g. a rogue one
// announcing "leader 5" with a huge seq) can neither capture the correction
// nor turn the cameras. Pure data, no DDS.
#include <cstdint>
#include <mutex>
#include <optional>

namespace swarmsight::election {

inline constexpr const char* kElectedLeader = "leader_election.leader";

struct ElectedLeader {
  mutable std::mutex mu;
  std::optional<uint32_t> id;  ///< nullopt: no leader known
  uint64_t term = 0;
};

}  // namespace swarmsight::election
