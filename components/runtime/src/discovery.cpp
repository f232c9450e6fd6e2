#include "swarmsight/runtime/discovery.hpp"

#include <sstream>

#include <fastdds/dds/domain/DomainParticipant.hpp>

namespace swarmsight::runtime {

using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;

void DiscoveryHub::subscribe(Callback cb) {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& [k, e] : live_) cb(e);
  callbacks_.push_back(std::move(cb));
}

std::map<std::string, ParticipantIdentity> DiscoveryHub::live_peers() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::map<std::string, ParticipantIdentity> out;
  for (const auto& [k, e] : live_)
    if (e.identity) out[k] = *e.identity;
  return out;
}

void DiscoveryHub::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                            ParticipantDiscoveryInfo&& info) {
  PeerEvent e;
  switch (info.status) {
    case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT: e.kind = PeerEvent::Kind::kDiscovered; break;
    case ParticipantDiscoveryInfo::REMOVED_PARTICIPANT: e.kind = PeerEvent::Kind::kRemoved; break;
    case ParticipantDiscoveryInfo::DROPPED_PARTICIPANT: e.kind = PeerEvent::Kind::kDropped; break;
    default: return;  // QoS changes and ignored participants carry no liveness news
  }
  std::ostringstream ss;
  ss << info.info.m_guid.guidPrefix;
  e.guid_prefix = ss.str();
  e.name = info.info.m_participantName.to_string();
  const auto& ud = info.info.m_userData;
  e.identity = decode_user_data(std::vector<uint8_t>(ud.begin(), ud.end()));
  std::vector<Callback> cbs;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (e.kind == PeerEvent::Kind::kDiscovered)
      live_[e.guid_prefix] = e;
    else
      live_.erase(e.guid_prefix);
    cbs = callbacks_;
  }
  for (auto& cb : cbs) cb(e);
}

}  // namespace swarmsight::runtime
