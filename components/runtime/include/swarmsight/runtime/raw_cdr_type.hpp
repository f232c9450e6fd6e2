#pragma once
// A pass-through DDS type support: it registers the DDS name of a real type,
// and a sample is that type's serialized payload (encapsulation + CDR) copied
// byte for byte. For code that moves samples without decoding them: the
// recorder and bag replay (rosbag2 stores CDR as it was on the wire) and the
// Foxglove bridge (its clients decode CDR themselves).
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

namespace swarmsight::runtime {

class RawCdrType : public eprosima::fastdds::dds::TopicDataType {
 public:
  using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;
  /// dds_name: e.g. swarmsight_msgs::msg::dds_::DroneState_; max_size: the real type's
  /// m_typeSize (what Fast DDS preallocates per sample).
  RawCdrType(const std::string& dds_name, uint32_t max_size) {
    setName(dds_name.c_str());
    m_typeSize = max_size;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, Payload* payload) override {
    const auto* v = static_cast<const std::vector<uint8_t>*>(data);
    if (payload->max_size < v->size()) payload->reserve(static_cast<uint32_t>(v->size()));
    std::memcpy(payload->data, v->data(), v->size());
    payload->length = static_cast<uint32_t>(v->size());
    return true;
  }
  bool deserialize(Payload* payload, void* data) override {
    static_cast<std::vector<uint8_t>*>(data)->assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<uint32_t>(static_cast<std::vector<uint8_t>*>(data)->size()); };
  }
  void* createData() override { return new std::vector<uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<uint8_t>*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override {
    return false;  // ROS topics are keyless
  }
};

}  // namespace swarmsight::runtime
