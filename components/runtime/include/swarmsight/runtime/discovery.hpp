#pragma once
// Participant discovery as events for components (leader election, the swarm
// monitor of dead peers). The container installs one DDS participant listener
// (discovery_listener.hpp) that turns Fast DDS's participant events into
// PeerEvents and fans them out through this hub; the identity of a swarmsight
// peer comes from its USER_DATA (participant_identity.hpp). No Fast DDS here:
// the component API includes this header.
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "swarmsight/runtime/participant_identity.hpp"

namespace swarmsight::runtime {

/// A DDS participant's GUID prefix (12 bytes), without Fast DDS's type.
using GuidPrefix = std::array<uint8_t, 12>;

struct PeerEvent {
  enum class Kind { kDiscovered, kRemoved, kDropped };  ///< removed = left cleanly; dropped = lease expired
  Kind kind;
  GuidPrefix prefix{};                      ///< unique per participant: the hub's key
  std::string guid_prefix;                  ///< the same prefix in text form (logs, election)
  std::string name;                         ///< participant name ("drone_3")
  std::optional<ParticipantIdentity> identity;  ///< nullopt: not a swarmsight participant (e.g. a ROS 2 node)
};

class DiscoveryHub {
 public:
  using Callback = std::function<void(const PeerEvent&)>;
  /// Registers a callback; it is called on a Fast DDS thread (post to your
  /// executor). Existing live peers are replayed to it first.
  void subscribe(Callback cb);
  /// Drops every callback and waits for any call in flight: after it returns
  /// no callback runs again. The container calls it before destroying the
  /// components whose callbacks these are (Fast DDS keeps delivering
  /// discovery events while the participant is torn down).
  void close();
  /// Live swarmsight peers (not including this participant), by guid prefix text.
  std::map<std::string, ParticipantIdentity> live_peers() const;
  /// The identity a live peer announces (nullopt: unknown or not swarmsight).
  /// Called for every received sample when senders are bound: a map lookup
  /// by the 12 bytes, nothing formatted.
  std::optional<ParticipantIdentity> identity_of(const GuidPrefix& prefix) const;

  /// One participant event from DDS (the container's listener calls it).
  /// `refresh`: a later announcement of a known participant (proof of life,
  /// nothing new for subscribers). `peer_lease_s`: the lease the peer
  /// announced, which decides whether a DROPPED is genuine (see the .cpp).
  void handle(PeerEvent e, bool refresh, double peer_lease_s);

 private:
  mutable std::mutex mu_;
  std::mutex dispatch_mu_;  ///< held while callbacks run, so close() can wait for them
  std::vector<Callback> callbacks_;
  std::map<GuidPrefix, PeerEvent> live_;
  /// When each peer was last (re)discovered, guarded by mu_.
  std::map<GuidPrefix, std::chrono::steady_clock::time_point> discovered_at_;
};

}  // namespace swarmsight::runtime
