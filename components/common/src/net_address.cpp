#include "swarmsight/common/net_address.hpp"

#include <arpa/inet.h>

namespace swarmsight::common {

std::string ipv4_port_error(const std::string& s) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos) return "no port";
  const std::string ip = s.substr(0, colon);
  in_addr tmp{};
  if (inet_pton(AF_INET, ip.c_str(), &tmp) != 1) return "an IPv4 address";
  const std::string port = s.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos)
    return "port in [1, 65535]";
  const long p = std::stol(port);
  if (p < 1 || p > 65535) return "port in [1, 65535]";
  return "";
}

}  // namespace swarmsight::common
