#pragma once
// A message <-> the bytes rosbag2 stores: the 4-byte encapsulation header
// (CDR little endian: 00 01 00 00) followed by the CDR body, exactly what the
// type's PubSubType writes into a Fast DDS SerializedPayload_t and what a
// ROS 2 reader receives as a serialized message.
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <cstring>
#include <exception>
#include <vector>

#include "swarmsight/msgs.hpp"

namespace swarmsight::bag {

template <class Msg>
std::vector<uint8_t> encode_cdr(const Msg& m) {
  typename msgs::Traits<Msg>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<Msg*>(&m))());
  if (!type.serialize(const_cast<Msg*>(&m), &payload)) return {};
  return {payload.data, payload.data + payload.length};
}

/// False (and `out` unspecified) for bytes that are not a valid `Msg`.
template <class Msg>
bool decode_cdr(const std::vector<uint8_t>& bytes, Msg& out) {
  if (bytes.size() < 4) return false;
  typename msgs::Traits<Msg>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<uint32_t>(bytes.size());
  try {
    return type.deserialize(&payload, &out);
  } catch (const std::exception&) {
    return false;  // fastcdr throws on a truncated buffer
  }
}

}  // namespace swarmsight::bag
