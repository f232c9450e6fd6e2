#pragma once
// One DDS Topic object per name and participant (DDS allows no more), shared
// by every component and service of a container. Runtime-internal: components
// reach it only through Component::create_publisher / create_subscription.
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace swarmsight::runtime {

class TopicCache {
 public:
  explicit TopicCache(eprosima::fastdds::dds::DomainParticipant* p) : participant_(p) {}
  ~TopicCache();
  /// Registers the type if needed and returns the topic; throws
  /// std::runtime_error if the name is already used with another type.
  eprosima::fastdds::dds::Topic* get(const std::string& dds_name, eprosima::fastdds::dds::TypeSupport type);
  eprosima::fastdds::dds::DomainParticipant* participant() const { return participant_; }

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_;
  std::mutex mu_;
  std::vector<eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace swarmsight::runtime
