#pragma once
// Parameters of the foxglove_bridge component (docs/ros2.md, "Foxglove").
#include <string>

#include "swarmsight/common/params.hpp"

namespace swarmsight::foxglove {

struct FoxgloveBridgeParams {
  std::string address = "127.0.0.1";  ///< listening address: loopback unless asked otherwise
  int port = 8765;                    ///< TCP port; 0 = any free port (logged), for tests
  int drones = 1;                     ///< /drone_<i>/odometry served for i in [0, drones)
  int max_clients = 4;                ///< more connections are refused with an error status
  int queue_frames = 256;             ///< per-client send queue bound [frames]; the oldest go first
  int queue_bytes = 8 << 20;          ///< per-client send queue bound [B]

  template <class V>
  void visit(V& v) {
    v("address", address, "", "listening IPv4/IPv6 address (127.0.0.1: this host only)");
    v("port", port, "1", "TCP port of the WebSocket server; 0 picks a free one and logs it", params::range(0, 65535));
    v("drones", drones, "1", "corrected odometry /drone_<i>/odometry forwarded for i < drones", params::range(0, 64));
    v("max_clients", max_clients, "1", "bound on connected clients", params::range(1, 64));
    v("queue_frames", queue_frames, "1", "per-client send queue bound in frames (drop oldest)",
      params::range(1, 1 << 20));
    v("queue_bytes", queue_bytes, "B", "per-client send queue bound in bytes (drop oldest)",
      params::range(1 << 16, 1 << 30));
  }
};

}  // namespace swarmsight::foxglove
