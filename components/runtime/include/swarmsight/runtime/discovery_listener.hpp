#pragma once
// The container's participant listener: Fast DDS participant events as
// PeerEvents for the DiscoveryHub (discovery.hpp).
#include <mutex>
#include <set>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "swarmsight/runtime/discovery.hpp"

namespace swarmsight::runtime {

// Also the workaround of a race in Fast DDS 2.9.1 (upstream unchanged through
// 3.x): a remote participant's lease timer (event thread) that fires while
// the receive thread removes that participant (its "leaving" announcement)
// runs its check on the proxy just cleared and returned to the pool, and
// `PDP::check_remote_participant_liveliness` asserts (PDP.cpp:1140,
// SIGABRT; Debian keeps the assertions). It took one container of 101 down
// in each swarm100 stop, when 100 peers leave at once. Fast DDS calls this
// listener with the live proxy before it cancels the timer and clears the
// proxy (PDP.cpp:1041 → 1063/1067), and the late check skips a proxy whose
// `should_check_lease_duration` is false (PDP.cpp:1138): so a removed or
// dropped peer's flag is cleared here. The listener is detached a moment
// before the participant's event thread stops, so the container calls
// stop_lease_checks() then to clear the flag of every peer still known
// (proxies live in a pool until the participant is deleted; a reused one
// gets its flag set again by Fast DDS). docs/networking.md, "Stopping 100
// containers at once".
class DiscoveryListener : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit DiscoveryListener(DiscoveryHub& hub) : hub_(hub) {}
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;

  /// No more lease checks of the peers seen so far: call after detaching
  /// this listener and before deleting the participant.
  void stop_lease_checks();

 private:
  DiscoveryHub& hub_;
  std::mutex mu_;
  /// Proxies of the peers discovered (Fast DDS's pool: valid until the participant is deleted).
  std::set<eprosima::fastrtps::rtps::ParticipantProxyData*> proxies_;
};

}  // namespace swarmsight::runtime
