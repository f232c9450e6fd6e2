#pragma once
// Runtime-internal (DDS side): Fast DDS GUID types <-> the plain byte arrays
// the component API uses (GuidPrefix, EndpointGuid), so no header a component
// author includes needs Fast DDS. The one place these copies are written.
#include <cstring>
#include <sstream>
#include <string>

#include <fastdds/rtps/common/Guid.h>

#include "swarmsight/runtime/component.hpp"
#include "swarmsight/runtime/discovery.hpp"

namespace swarmsight::runtime {

inline GuidPrefix to_prefix_bytes(const eprosima::fastrtps::rtps::GuidPrefix_t& p) {
  static_assert(eprosima::fastrtps::rtps::GuidPrefix_t::size == std::tuple_size<GuidPrefix>::value,
                "a GUID prefix is 12 bytes");
  GuidPrefix out{};
  std::memcpy(out.data(), p.value, out.size());
  return out;
}

inline EndpointGuid to_endpoint_guid(const eprosima::fastrtps::rtps::GUID_t& g) {
  static_assert(eprosima::fastrtps::rtps::GuidPrefix_t::size + eprosima::fastrtps::rtps::EntityId_t::size ==
                    std::tuple_size<EndpointGuid>::value,
                "a GUID is 16 bytes");
  EndpointGuid out{};
  std::memcpy(out.data(), g.guidPrefix.value, eprosima::fastrtps::rtps::GuidPrefix_t::size);
  std::memcpy(out.data() + eprosima::fastrtps::rtps::GuidPrefix_t::size, g.entityId.value,
              eprosima::fastrtps::rtps::EntityId_t::size);
  return out;
}

inline eprosima::fastrtps::rtps::GUID_t to_rtps_guid(const EndpointGuid& b) {
  eprosima::fastrtps::rtps::GUID_t g;
  std::memcpy(g.guidPrefix.value, b.data(), eprosima::fastrtps::rtps::GuidPrefix_t::size);
  std::memcpy(g.entityId.value, b.data() + eprosima::fastrtps::rtps::GuidPrefix_t::size,
              eprosima::fastrtps::rtps::EntityId_t::size);
  return g;
}

/// Fast DDS's own text form of a prefix ("1.f.4c.…"), as logs and PeerEvent::guid_prefix show it.
inline std::string prefix_text(const eprosima::fastrtps::rtps::GuidPrefix_t& p) {
  std::ostringstream ss;
  ss << p;
  return ss.str();
}

}  // namespace swarmsight::runtime
