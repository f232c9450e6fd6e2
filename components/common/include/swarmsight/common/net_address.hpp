#pragma once
// One rule for "ip:port" text (a Discovery Server's address): the container's
// DdsConfig and the launcher's --discovery-servers check it the same way.
#include <string>

namespace swarmsight::common {

/// "" when `s` is "a.b.c.d:port" with a dotted-quad IPv4 address (inet_pton's
/// rule: four decimal octets, nothing else) and a decimal port in [1, 65535];
/// otherwise why not ("no port", "an IPv4 address", "port in [1, 65535]").
std::string ipv4_port_error(const std::string& s);

}  // namespace swarmsight::common
