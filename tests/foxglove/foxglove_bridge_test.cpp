// foxglove_bridge in a real container process, read by Foxglove's own client
// (@foxglove/ws-protocol, pinned in package-lock.json, installed by the
// foxglove_npm_clients fixture) which decodes with @foxglove/rosmsg2-serialization
// using only the advertised schemas (foxglove_client_check.js).
//
// A DDS test participant publishes corrected odometry, MarkerArrays (each with
// a 4000-point LINE_LIST, ~100 kB, so a client that never reads fills its
// socket buffers within seconds), DroneStates and /clock (the container is on
// sim time). The script measures the first client's odometry rate alone and
// while a second client, subscribed to everything, never reads; a third
// client beyond max_clients = 2 must be refused.
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <regex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "container_test.hpp"
#include "node_client.hpp"

namespace swarmsight::testing {
namespace {

using namespace std::chrono_literals;
using runtime::QosPreset;
namespace vm = visualization_msgs::msg;

constexpr double kRateHz = 50.0;  ///< [Hz] publish rate of every topic

std::string npm_modules() { return std::string(SWARMSIGHT_BINARY_DIR) + "/npm_foxglove/node_modules"; }

nav_msgs::msg::Odometry odometry(int k) {
  nav_msgs::msg::Odometry o;
  o.header().stamp().sec(k);
  o.header().frame_id("swarm/odom");
  o.child_frame_id("drone_0/base_link");
  o.pose().pose().position().x(0.5 * k);
  o.pose().pose().position().y(1.25);
  o.pose().pose().orientation().w(1.0);
  o.pose().covariance()[0] = 0.04;
  o.twist().twist().linear().x(2.0);
  return o;
}

vm::MarkerArray markers(int k) {
  vm::MarkerArray a;
  vm::Marker m;
  m.header().frame_id("swarm/odom");
  m.ns("fg_test");
  m.id(k);
  m.pose().position().x(k);
  m.pose().orientation().w(1.0);
  a.markers().push_back(m);
  vm::Marker lines;
  lines.header().frame_id("swarm/odom");
  lines.ns("fg_test_lines");
  lines.type(vm::Marker_Constants::LINE_LIST);
  for (int i = 0; i < 4000; ++i) {
    geometry_msgs::msg::Point p;
    p.x(i);
    p.y(2.0 * i);
    p.z(3.0 * i);
    lines.points().push_back(p);
  }
  a.markers().push_back(lines);
  return a;
}

class FoxgloveBridgeDds : public ContainerTest {};

TEST_F(FoxgloveBridgeDds, FoxgloveClientDecodesForwardedCdrAndASlowClientDoesNotSlowIt) {
  const std::string node = node_binary();
  if (node.empty() || !std::filesystem::exists(npm_modules() + "/@foxglove/ws-protocol"))
    GTEST_SKIP() << "node or " << npm_modules() << "/@foxglove/ws-protocol absent (npm not installed)";
  const auto cfg = write_config("foxglove.yaml", R"(
container: {leader: "off", status_period_s: 0, role: tool, use_sim_time: true}
components:
  - component: foxglove_bridge
    params: {port: 0, drones: 1, max_clients: 2, queue_frames: 64, queue_bytes: 1048576}
)");
  TestParticipant tp;
  Injector<nav_msgs::msg::Odometry> odom(tp, "/drone_0/odometry", QosPreset::kViz);
  Injector<vm::MarkerArray> viz(tp, "/swarm/markers", QosPreset::kViz);
  Injector<swarmsight_msgs::msg::DroneState> states(tp, "/swarm/states", QosPreset::kState);
  Injector<rosgraph_msgs::msg::Clock> clock(tp, "/clock", QosPreset::kClock);
  start_drone(0, cfg);
  // Publishing from the start: on sim time the container may wait for /clock.
  std::atomic<bool> stop{false};
  std::atomic<int> published{0};
  struct Joiner {
    std::atomic<bool>& stop;
    std::thread& t;
    ~Joiner() {
      stop = true;
      if (t.joinable()) t.join();
    }
  };
  std::thread pub([&] {
    // Pacing a publisher at a fixed rate (not synchronisation).
    auto next = std::chrono::steady_clock::now();
    for (int k = 1; !stop; ++k) {
      rosgraph_msgs::msg::Clock c;
      const int64_t ns = 1000'000'000'000LL + static_cast<int64_t>(k * 1e9 / kRateHz);  // sim time from 1000 s
      c.clock().sec(static_cast<int32_t>(ns / 1'000'000'000));
      c.clock().nanosec(static_cast<uint32_t>(ns % 1'000'000'000));
      clock.publish(c);
      odom.publish(odometry(k));
      viz.publish(markers(k));
      swarmsight_msgs::msg::DroneState s;
      s.drone_id(0);
      s.pose().orientation().w(1.0);
      states.publish(s);
      published = k;
      next += std::chrono::microseconds(static_cast<int64_t>(1e6 / kRateHz));
      std::this_thread::sleep_until(next);
    }
  });
  Joiner joiner{stop, pub};

  // Port 0: the bridge logs the one it got.
  int port = 0;
  const std::regex serving(R"(serving foxglove\.websocket\.v1 on ws://127\.0\.0\.1:(\d+))");
  ASSERT_TRUE(wait_until(
      [&] {
        std::smatch m;
        const std::string log = log_of(0);
        if (!std::regex_search(log, m, serving)) return false;
        port = std::stoi(m[1].str());
        return true;
      },
      15s))
      << log_of(0);
  ASSERT_TRUE(wait_until([&] { return odom.matched() == 1 && viz.matched() == 1 && clock.matched() >= 1; }, 15s))
      << log_of(0);

  const std::string url = "ws://127.0.0.1:" + std::to_string(port);
  const size_t js = group_.spawn(
      "foxglove_client_check",
      {node, std::string(SWARMSIGHT_SOURCE_DIR) + "/tests/foxglove/foxglove_client_check.js", url, "20", "3"},
      {"NODE_PATH=" + npm_modules()}, dir_ + "/foxglove_client_check.log");
  const bool exited = wait_until(
      [&] {
        group_.poll();
        return !group_.children()[js].running;
      },
      60s);
  stop = true;
  pub.join();
  const std::string js_log = read_file(dir_ + "/foxglove_client_check.log");
  ASSERT_TRUE(exited) << js_log;
  ASSERT_EQ(group_.children()[js].exit_code, 0) << js_log;
  const nlohmann::json r = last_json(js_log);
  ASSERT_TRUE(r.is_object() && !r.contains("fatal")) << js_log;

  EXPECT_EQ(r["errors"], nlohmann::json::array()) << r["errors"].dump(1);
  EXPECT_EQ(r["subprotocol"], "foxglove.websocket.v1");
  EXPECT_EQ(r["serverInfo"]["capabilities"], nlohmann::json::array({"time"})) << "sim time: time frames announced";
  for (const char* t : {"/drone_0/odometry", "/swarm/markers", "/swarm/states", "/clock"}) {
    ASSERT_TRUE(r["channels"].contains(t)) << t << " not advertised: " << r["channels"].dump();
    EXPECT_EQ(r["channels"][t]["encoding"], "cdr");
    EXPECT_EQ(r["channels"][t]["schemaEncoding"], "ros2msg");
  }
  EXPECT_EQ(r["channels"]["/drone_0/odometry"]["schemaName"], "nav_msgs/msg/Odometry");
  EXPECT_FALSE(r["channels"].contains("/tf")) << "advertised only while a writer is matched";
  for (const char* t : {"/drone_0/odometry", "/swarm/markers"}) {
    EXPECT_GE(r["decoded"][t].get<int>(), 20) << t;
    EXPECT_EQ(r["checked"][t], r["decoded"][t]) << t << ": every decoded message has the published values";
  }
  // Sim time: time frames from /clock, and receive stamps in sim time (from 1000 s).
  EXPECT_GT(r["timeFrames"].get<int>(), 0);
  ASSERT_TRUE(r["lastTimeNs"].is_string());
  EXPECT_GE(std::stoull(r["lastTimeNs"].get<std::string>()), 1000'000'000'000ULL);
  ASSERT_TRUE(r["firstReceiveNs"].is_string());
  EXPECT_GE(std::stoull(r["firstReceiveNs"].get<std::string>()), 1000'000'000'000ULL);
  EXPECT_LT(std::stoull(r["firstReceiveNs"].get<std::string>()), 2000'000'000'000ULL);

  // The slow client: the first client's rate holds.
  ASSERT_TRUE(r["slowSubscribed"].get<bool>());
  const double alone = r["rateAlone"].get<double>(), with_slow = r["rateWithSlow"].get<double>();
  std::printf("[foxglove_bridge_test] decoded %d odometry, %d marker arrays; %d time frames\n",
              r["decoded"]["/drone_0/odometry"].get<int>(), r["decoded"]["/swarm/markers"].get<int>(),
              r["timeFrames"].get<int>());
  std::printf(
      "[foxglove_bridge_test] odometry rate at the first client: %.1f Hz alone, %.1f Hz with a client that "
      "never reads (published %.0f Hz)\n",
      alone, with_slow, kRateHz);
  EXPECT_GE(alone, 0.8 * kRateHz);
  EXPECT_GE(with_slow, 0.8 * alone);
  // The client bound: a third connection gets an error status and is closed.
  EXPECT_EQ(r["thirdClient"]["status"]["level"], 2) << r["thirdClient"].dump();
  EXPECT_TRUE(r["thirdClient"]["closed"].get<bool>());
  EXPECT_FALSE(r["thirdClient"]["serverInfo"].get<bool>());

  // The bridge dropped the slow client's oldest frames (summary at shutdown).
  group_.stop_all(std::chrono::seconds(5));
  const std::string log = log_of(0);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex(R"((\d+) dropped for slow clients, (\d+) clients refused)"))) << log;
  std::printf("[foxglove_bridge_test] bridge: %s frames dropped for the slow client, %s refused; %d published\n",
              m[1].str().c_str(), m[2].str().c_str(), published.load());
  EXPECT_GT(std::stoull(m[1].str()), 0u);
  EXPECT_EQ(m[2].str(), "1");
}

// `swarmsight launch --foxglove 0` during a real flight (sim, viz and drone
// containers): the client receives the flight's channels and decodes >= 20
// corrected odometry messages and marker arrays with the advertised schemas.
TEST_F(FoxgloveBridgeDds, LaunchedFlightServesItsTopicsToAFoxgloveClient) {
  const std::string node = node_binary();
  if (node.empty() || !std::filesystem::exists(npm_modules() + "/@foxglove/ws-protocol"))
    GTEST_SKIP() << "node or " << npm_modules() << "/@foxglove/ws-protocol absent (npm not installed)";
  const std::string out = dir_ + "/launch";
  const size_t launch = group_.spawn(
      "launch",
      {swarmsight_binary(), "launch", std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/test_pair_short.yaml",
       "--mode", "passive", "--foxglove", "0", "--out", out, "--speed", "1", "--duration", "25"},
      {}, dir_ + "/launch.log");
  int port = 0;
  const std::regex serving(R"(serving foxglove\.websocket\.v1 on ws://127\.0\.0\.1:(\d+))");
  ASSERT_TRUE(wait_until(
      [&] {
        std::smatch m;
        const std::string log = read_file(out + "/passive/viz.log");
        if (!std::regex_search(log, m, serving)) return false;
        port = std::stoi(m[1].str());
        return true;
      },
      30s))
      << read_file(dir_ + "/launch.log");
  const size_t js = group_.spawn("foxglove_client_check",
                                 {node, std::string(SWARMSIGHT_SOURCE_DIR) + "/tests/foxglove/foxglove_client_check.js",
                                  "ws://127.0.0.1:" + std::to_string(port), "20", "3", "live"},
                                 {"NODE_PATH=" + npm_modules()}, dir_ + "/foxglove_client_check.log");
  auto exited = [&](size_t h) {
    group_.poll();
    return !group_.children()[h].running;
  };
  ASSERT_TRUE(wait_until([&] { return exited(js); }, 60s));
  const std::string js_log = read_file(dir_ + "/foxglove_client_check.log");
  ASSERT_EQ(group_.children()[js].exit_code, 0) << js_log;
  const nlohmann::json r = last_json(js_log);
  ASSERT_TRUE(r.is_object() && !r.contains("fatal")) << js_log;
  EXPECT_EQ(r["errors"], nlohmann::json::array()) << r["errors"].dump(1);
  for (const char* t : {"/drone_0/odometry", "/drone_1/odometry", "/swarm/markers", "/swarm/states", "/swarm/drift",
                        "/tf", "/tf_static", "/clock"})
    EXPECT_TRUE(r["channels"].contains(t)) << t << " not advertised: " << r["channels"].dump();
  for (const char* t : {"/drone_0/odometry", "/swarm/markers"}) {
    EXPECT_GE(r["decoded"][t].get<int>(), 20) << t;
    EXPECT_EQ(r["checked"][t], r["decoded"][t]) << t;
  }
  EXPECT_GT(r["timeFrames"].get<int>(), 0) << "a launched flight runs on sim time";
  std::printf(
      "[foxglove_bridge_test] launched flight: decoded %d odometry, %d marker arrays; odometry rate %.1f Hz "
      "alone, %.1f Hz with a client that never reads\n",
      r["decoded"]["/drone_0/odometry"].get<int>(), r["decoded"]["/swarm/markers"].get<int>(),
      r["rateAlone"].get<double>(), r["rateWithSlow"].get<double>());
  ASSERT_TRUE(wait_until([&] { return exited(launch); }, 90s)) << read_file(dir_ + "/launch.log");
  // The bridge's container (viz) stopped cleanly and printed its summary. The
  // launch's own exit code is not asserted here: on this branch a drone
  // container (no bridge in it) sometimes aborts at stop with std::system_error
  // "Invalid argument" (seen once in 3 runs, 2026-12-16), which is reported
  // as a separate finding, not a property of the bridge.
  const std::string launch_log = read_file(dir_ + "/launch.log");
  EXPECT_EQ(launch_log.find(R"("process":"viz")"), std::string::npos) << launch_log;
  EXPECT_NE(read_file(out + "/passive/viz.log").find("summary drone_0 foxglove: foxglove ws://127.0.0.1:"),
            std::string::npos)
      << read_file(out + "/passive/viz.log");
  std::printf("[foxglove_bridge_test] launch exit code %d\n", group_.children()[launch].exit_code);
}

}  // namespace
}  // namespace swarmsight::testing
