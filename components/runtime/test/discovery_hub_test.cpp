// DiscoveryHub without DDS: events in as the container's listener makes them.
#include <vector>

#include <gtest/gtest.h>

#include "swarmsight/runtime/discovery.hpp"

namespace swarmsight::runtime {
namespace {

PeerEvent event(PeerEvent::Kind kind, uint8_t last_byte, std::optional<uint32_t> drone) {
  PeerEvent e;
  e.kind = kind;
  e.prefix.fill(1);
  e.prefix.back() = last_byte;
  e.guid_prefix = "1.1.1.1.1.1.1.1.1.1.1." + std::to_string(last_byte);
  e.name = drone ? "drone_" + std::to_string(*drone) : "ros_node";
  if (drone) e.identity = ParticipantIdentity{*drone, true, "drone"};
  return e;
}

GuidPrefix prefix(uint8_t last_byte) {
  GuidPrefix p;
  p.fill(1);
  p.back() = last_byte;
  return p;
}

constexpr double kLease = 2.0;  // [s]

TEST(DiscoveryHub, IdentityIsLookedUpByTheTwelveBytesOfTheSendersPrefix) {
  DiscoveryHub hub;
  hub.handle(event(PeerEvent::Kind::kDiscovered, 7, 3), false, kLease);
  hub.handle(event(PeerEvent::Kind::kDiscovered, 8, std::nullopt), false, kLease);  // not swarmsight
  const auto who = hub.identity_of(prefix(7));
  ASSERT_TRUE(who);
  EXPECT_EQ(who->drone_id, 3u);
  EXPECT_EQ(who->role, "drone");
  EXPECT_FALSE(hub.identity_of(prefix(8)));  // live but announces no identity
  EXPECT_FALSE(hub.identity_of(prefix(9)));  // never seen
  const auto live = hub.live_peers();
  ASSERT_EQ(live.size(), 1u);  // swarmsight peers only, keyed by the text form
  EXPECT_EQ(live.begin()->first, "1.1.1.1.1.1.1.1.1.1.1.7");
}

TEST(DiscoveryHub, RemovedPeerIsForgottenAndRefreshIsNotNewsForSubscribers) {
  DiscoveryHub hub;
  std::vector<PeerEvent::Kind> seen;
  hub.subscribe([&](const PeerEvent& e) { seen.push_back(e.kind); });
  hub.handle(event(PeerEvent::Kind::kDiscovered, 7, 3), false, kLease);
  hub.handle(event(PeerEvent::Kind::kDiscovered, 7, 3), true, kLease);  // a later announcement
  hub.handle(event(PeerEvent::Kind::kRemoved, 7, 3), false, kLease);
  EXPECT_EQ(seen, (std::vector<PeerEvent::Kind>{PeerEvent::Kind::kDiscovered, PeerEvent::Kind::kRemoved}));
  EXPECT_FALSE(hub.identity_of(prefix(7)));
}

TEST(DiscoveryHub, DroppedSoonerThanALeaseAfterDiscoveryBelongsToThePreviousIncarnation) {
  DiscoveryHub hub;
  hub.handle(event(PeerEvent::Kind::kDiscovered, 7, 3), false, kLease);
  hub.handle(event(PeerEvent::Kind::kDropped, 7, 3), false, kLease);  // within the 2 s lease: stale
  EXPECT_TRUE(hub.identity_of(prefix(7)));
  hub.handle(event(PeerEvent::Kind::kDropped, 7, 3), false, 0.0);  // a whole (zero) lease later: genuine
  EXPECT_FALSE(hub.identity_of(prefix(7)));
}

TEST(DiscoveryHub, SubscribeReplaysLivePeersAndCloseStopsDelivery) {
  DiscoveryHub hub;
  hub.handle(event(PeerEvent::Kind::kDiscovered, 7, 3), false, kLease);
  int calls = 0;
  hub.subscribe([&](const PeerEvent&) { ++calls; });
  EXPECT_EQ(calls, 1);  // the replay of drone 3
  hub.close();
  hub.handle(event(PeerEvent::Kind::kDiscovered, 9, 4), false, kLease);
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(hub.identity_of(prefix(9)));  // the hub still tracks peers after close
}

}  // namespace
}  // namespace swarmsight::runtime
