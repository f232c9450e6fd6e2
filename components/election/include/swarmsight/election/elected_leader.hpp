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

/// Written by leader_election, read by the other components on their own
/// executors: always through get() / set(), so id and term are one decision.
class ElectedLeader {
 public:
  struct View {
    std::optional<uint32_t> id;  ///< nullopt: no leader known
    uint64_t term = 0;
  };
  View get() const {
    std::lock_guard<std::mutex> l(mu_);
    return view_;
  }
  void set(std::optional<uint32_t> id, uint64_t term) {
    std::lock_guard<std::mutex> l(mu_);
    view_ = {id, term};
  }

 private:
  mutable std::mutex mu_;
  View view_;
};

}  // namespace swarmsight::election
