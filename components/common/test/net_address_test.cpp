// The one "ip:port" rule of DdsConfig.discovery_servers and --discovery-servers.
#include "swarmsight/common/net_address.hpp"

#include <gtest/gtest.h>

namespace swarmsight::common {
namespace {

TEST(Ipv4PortError, AcceptsDottedQuadAndPort) {
  EXPECT_EQ(ipv4_port_error("127.0.0.1:11811"), "");
  EXPECT_EQ(ipv4_port_error("10.0.0.255:1"), "");
  EXPECT_EQ(ipv4_port_error("192.168.1.2:65535"), "");
}

TEST(Ipv4PortError, SaysWhatIsWrong) {
  EXPECT_EQ(ipv4_port_error("127.0.0.1"), "no port");
  for (const char* ip : {"127.0.0.1.:1", "127.0.0:1", "127.0.0.256:1", "localhost:1", ":1", "1.2.3.4.5:1"})
    EXPECT_EQ(ipv4_port_error(ip), "an IPv4 address") << ip;
  for (const char* port : {"127.0.0.1:", "127.0.0.1:0", "127.0.0.1:65536", "127.0.0.1:11811x", "127.0.0.1:-1",
                           "127.0.0.1:+80", "127.0.0.1:999999"})
    EXPECT_EQ(ipv4_port_error(port), "port in [1, 65535]") << port;
}

}  // namespace
}  // namespace swarmsight::common
