#include "swarmsight/runtime/discovery.hpp"

#include <chrono>
#include <map>
#include <mutex>

#include <fastdds/dds/domain/DomainParticipant.hpp>

#include "guid_bytes.hpp"
#include "swarmsight/runtime/discovery_listener.hpp"

namespace swarmsight::runtime {

using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
using eprosima::fastrtps::rtps::ParticipantProxyData;

void DiscoveryHub::subscribe(Callback cb) {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& [k, e] : live_) cb(e);
  callbacks_.push_back(std::move(cb));
}

std::map<std::string, ParticipantIdentity> DiscoveryHub::live_peers() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::map<std::string, ParticipantIdentity> out;
  for (const auto& [k, e] : live_)
    if (e.identity) out[e.guid_prefix] = *e.identity;
  return out;
}

std::optional<ParticipantIdentity> DiscoveryHub::identity_of(const GuidPrefix& prefix) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = live_.find(prefix);
  if (it == live_.end()) return std::nullopt;
  return it->second.identity;
}

void DiscoveryListener::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                                 ParticipantDiscoveryInfo&& info) {
  PeerEvent e;
  bool refresh = false;
  switch (info.status) {
    case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
      e.kind = PeerEvent::Kind::kDiscovered;
      break;
    case ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
      e.kind = PeerEvent::Kind::kRemoved;
      break;
    case ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
      e.kind = PeerEvent::Kind::kDropped;
      break;
    // Fast DDS reports each later announcement of a known participant as a
    // QoS change. It is proof of life: a peer whose lease expired while its
    // process was starved (2 s lease, a loaded host) and that announced again
    // at once can get its DROPPED callback (lease thread) after the new
    // DISCOVERED one (receive thread); the next announcement repairs it.
    case ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT:
      e.kind = PeerEvent::Kind::kDiscovered;
      refresh = true;
      break;
    default:
      return;  // ignored participants carry no liveness news
  }
  {
    // The Fast DDS 2.9.1 lease race (discovery_listener.hpp): `info.info` is
    // the live proxy; a peer that leaves or expired gets no more lease checks.
    auto* proxy = const_cast<ParticipantProxyData*>(&info.info);
    std::lock_guard<std::mutex> lock(mu_);
    if (e.kind == PeerEvent::Kind::kDiscovered) {
      proxies_.insert(proxy);
    } else {
      proxy->should_check_lease_duration = false;
      proxies_.erase(proxy);
    }
  }
  e.prefix = to_prefix_bytes(info.info.m_guid.guidPrefix);
  e.guid_prefix = prefix_text(info.info.m_guid.guidPrefix);
  e.name = info.info.m_participantName.to_string();
  const auto& ud = info.info.m_userData;
  e.identity = decode_user_data(std::vector<uint8_t>(ud.begin(), ud.end()));
  const auto& lease = info.info.m_leaseDuration;  // the peer's own lease, as it announced it
  hub_.handle(std::move(e), refresh, lease.seconds + lease.nanosec * 1e-9);
}

void DiscoveryListener::stop_lease_checks() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto* proxy : proxies_) proxy->should_check_lease_duration = false;
  proxies_.clear();
}

void DiscoveryHub::handle(PeerEvent e, bool refresh, double peer_lease_s) {
  std::vector<Callback> cbs;
  {
    std::lock_guard<std::mutex> lock(mu_);
    // A genuine lease expiry needs a whole lease of silence after the message
    // that discovered the peer. A DROPPED sooner than that after its
    // DISCOVERED belongs to the previous incarnation: on a loaded host Fast DDS
    // 2.9 can deliver the lease thread's DROPPED after the receive thread's
    // new DISCOVERED (both for the same GUID), which would erase a live peer
    // for good (seen with 48 containers at load ~30). Ignore it.
    const auto now = std::chrono::steady_clock::now();
    if (e.kind == PeerEvent::Kind::kDiscovered && !refresh) discovered_at_[e.prefix] = now;
    if (e.kind == PeerEvent::Kind::kDropped) {
      const auto it = discovered_at_.find(e.prefix);
      if (it != discovered_at_.end() && now - it->second < std::chrono::duration<double>(peer_lease_s)) return;
    }
    const bool known = live_.count(e.prefix) > 0;
    if (e.kind == PeerEvent::Kind::kDiscovered)
      live_[e.prefix] = e;
    else
      live_.erase(e.prefix);
    if (refresh && known) return;  // nothing new for the subscribers
    cbs = callbacks_;
  }
  std::lock_guard<std::mutex> dispatch(dispatch_mu_);
  // close() may have run since the copy: deliver only while still open.
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (callbacks_.empty()) return;
  }
  for (auto& cb : cbs) cb(e);
}

void DiscoveryHub::close() {
  std::lock_guard<std::mutex> dispatch(dispatch_mu_);
  std::lock_guard<std::mutex> lock(mu_);
  callbacks_.clear();
}

}  // namespace swarmsight::runtime
