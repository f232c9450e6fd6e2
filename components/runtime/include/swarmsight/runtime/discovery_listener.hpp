#pragma once
// The container's participant listener: Fast DDS participant events as
// PeerEvents for the DiscoveryHub (discovery.hpp).
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "swarmsight/runtime/discovery.hpp"

namespace swarmsight::runtime {

class DiscoveryListener : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit DiscoveryListener(DiscoveryHub& hub) : hub_(hub) {}
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;

 private:
  DiscoveryHub& hub_;
};

}  // namespace swarmsight::runtime
