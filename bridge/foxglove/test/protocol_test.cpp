// The Foxglove WebSocket protocol, server side (protocol.hpp): message shapes as
// foxglove.websocket.v1 (github.com/foxglove/ws-protocol docs/spec.md) states
// them, and the per-client queue bound.
#include "swarmsight/foxglove/protocol.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "swarmsight/ros2/message_definitions.hpp"

namespace swarmsight::foxglove {
namespace {

using nlohmann::json;

TEST(FoxgloveChannels, AdvertiseCarriesTheFullRos2msgDefinitionAndCdr) {
  ChannelTable t;
  auto c = t.add("/drone_0/odometry", "nav_msgs/msg/Odometry");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->id, 1u);
  const json a = json::parse(advertise_json(t.all()));
  EXPECT_EQ(a["op"], "advertise");
  ASSERT_EQ(a["channels"].size(), 1u);
  const auto& ch = a["channels"][0];
  EXPECT_EQ(ch["id"], 1);
  EXPECT_EQ(ch["topic"], "/drone_0/odometry");
  EXPECT_EQ(ch["encoding"], "cdr");
  EXPECT_EQ(ch["schemaEncoding"], "ros2msg");
  EXPECT_EQ(ch["schemaName"], "nav_msgs/msg/Odometry");
  // The same text the MCAP writer embeds, dependencies included.
  EXPECT_EQ(ch["schema"], *ros2::full_message_definition("nav_msgs/msg/Odometry"));
  EXPECT_NE(ch["schema"].get<std::string>().find("MSG: geometry_msgs/PoseWithCovariance"), std::string::npos);
}

TEST(FoxgloveChannels, TfMessageHasADefinition) {
  ChannelTable t;
  auto c = t.add("/tf", "tf2_msgs/msg/TFMessage");
  ASSERT_TRUE(c);
  EXPECT_NE(c->schema.find("MSG: geometry_msgs/TransformStamped"), std::string::npos);
  EXPECT_NE(c->schema.find("MSG: geometry_msgs/Transform\n"), std::string::npos);
}

TEST(FoxgloveChannels, UnknownTypesAndDuplicateTopicsAreNotAdded) {
  ChannelTable t;
  EXPECT_FALSE(t.add("/x", "nope_msgs/msg/Nope"));
  ASSERT_TRUE(t.add("/swarm/states", "swarmsight_msgs/msg/DroneState"));
  EXPECT_FALSE(t.add("/swarm/states", "swarmsight_msgs/msg/DroneState"));
  EXPECT_EQ(t.all().size(), 1u);
}

TEST(FoxgloveChannels, IdsAreNeverReusedAfterRemoval) {
  ChannelTable t;
  const uint32_t a = t.add("/a", "rosgraph_msgs/msg/Clock")->id;
  EXPECT_EQ(t.remove("/a"), a);
  EXPECT_EQ(t.remove("/a"), 0u);
  EXPECT_GT(t.add("/a", "rosgraph_msgs/msg/Clock")->id, a);
  EXPECT_EQ(json::parse(unadvertise_json({a}))["channelIds"], json::array({a}));
}

TEST(FoxgloveServerInfo, AnnouncesTimeCapabilityOnlyOnSimTime) {
  const json sim = json::parse(server_info_json("s", true, "42"));
  EXPECT_EQ(sim["op"], "serverInfo");
  EXPECT_EQ(sim["name"], "s");
  EXPECT_EQ(sim["sessionId"], "42");
  EXPECT_EQ(sim["capabilities"], json::array({"time"}));
  EXPECT_EQ(json::parse(server_info_json("s", false, "1"))["capabilities"], json::array());
}

TEST(FoxgloveFrames, MessageDataIsOpcodeSubscriptionTimestampPayloadLittleEndian) {
  const uint8_t payload[] = {0x00, 0x01, 0x00, 0x00, 0xab};
  const auto f = message_data_frame(0x01020304u, 0x1122334455667788ULL, payload, sizeof payload);
  ASSERT_EQ(f.size(), 1u + 4u + 8u + sizeof payload);
  EXPECT_EQ(f[0], 1);
  EXPECT_EQ(f[1], 0x04);
  EXPECT_EQ(f[4], 0x01);
  EXPECT_EQ(f[5], 0x88);
  EXPECT_EQ(f[12], 0x11);
  EXPECT_EQ(std::vector<uint8_t>(f.begin() + 13, f.end()), std::vector<uint8_t>(payload, payload + sizeof payload));
  const auto t = time_frame(1500000000ULL);
  ASSERT_EQ(t.size(), 9u);
  EXPECT_EQ(t[0], 2);
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(t[1 + i]) << (8 * i);
  EXPECT_EQ(v, 1500000000ULL);
}

TEST(FoxgloveClock, ClockCdrDecodesBothEndiannessesAndRejectsGarbage) {
  const uint8_t le[] = {0, 1, 0, 0, 3, 0, 0, 0, 0x00, 0x65, 0xcd, 0x1d};  // 3 s + 500000000 ns
  EXPECT_EQ(clock_cdr_to_ns(le, sizeof le), 3500000000ULL);
  const uint8_t be[] = {0, 0, 0, 0, 0, 0, 0, 3, 0x1d, 0xcd, 0x65, 0x00};
  EXPECT_EQ(clock_cdr_to_ns(be, sizeof be), 3500000000ULL);
  EXPECT_FALSE(clock_cdr_to_ns(le, 8));
  const uint8_t xcdr2[] = {0, 7, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_FALSE(clock_cdr_to_ns(xcdr2, sizeof xcdr2));
  const uint8_t bad_ns[] = {0, 1, 0, 0, 3, 0, 0, 0, 0xff, 0xff, 0xff, 0xff};
  EXPECT_FALSE(clock_cdr_to_ns(bad_ns, sizeof bad_ns));
}

TEST(FoxgloveClientMessages, SubscribeAndUnsubscribeParse) {
  auto m = parse_client_message(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":2}]})");
  const auto& s = std::get<Subscribe>(m);
  ASSERT_EQ(s.subscriptions.size(), 1u);
  EXPECT_EQ(s.subscriptions[0].id, 7u);
  EXPECT_EQ(s.subscriptions[0].channel_id, 2u);
  auto u = parse_client_message(R"({"op":"unsubscribe","subscriptionIds":[7,8]})");
  EXPECT_EQ(std::get<Unsubscribe>(u).subscription_ids, (std::vector<uint32_t>{7, 8}));
  EXPECT_EQ(std::get<Unsupported>(parse_client_message(R"({"op":"getParameters"})")).op, "getParameters");
}

TEST(FoxgloveClientMessages, BadMessagesThrowWithAReason) {
  for (const char* bad : {"not json", "[1]", R"({"x":1})", R"({"op":"subscribe"})",
                          R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":2}]})",
                          R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":4294967296}]})",
                          R"({"op":"unsubscribe","subscriptionIds":["a"]})"})
    EXPECT_THROW(parse_client_message(bad), std::invalid_argument) << bad;
}

TEST(FoxgloveClientState, SubscriptionsRouteToChannelsAndBadIdsGetWarnings) {
  ChannelTable t;
  const uint32_t odom = t.add("/drone_0/odometry", "nav_msgs/msg/Odometry")->id;
  ClientState c;
  EXPECT_TRUE(c.apply(Subscribe{{{10, odom}, {11, odom}}}, t).empty());
  EXPECT_EQ(c.subscriptions_of(odom), (std::vector<uint32_t>{10, 11}));
  auto st = c.apply(Subscribe{{{10, odom}, {12, 999}}}, t);  // id in use, unknown channel
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(json::parse(st[0])["level"], 1);
  EXPECT_EQ(c.subscription_count(), 2u);
  EXPECT_TRUE(c.apply(Unsubscribe{{10}}, t).empty());
  EXPECT_EQ(c.apply(Unsubscribe{{10}}, t).size(), 1u);
  c.channel_removed(odom);
  EXPECT_TRUE(c.subscriptions_of(odom).empty());
  EXPECT_EQ(json::parse(c.apply(Unsupported{"publish"}, t).at(0))["op"], "status");
}

Frame frame(size_t n, uint8_t tag) { return Frame{true, std::vector<uint8_t>(n, tag)}; }

TEST(FoxgloveSendQueue, DropsTheOldestDataFramesWhenFull) {
  SendQueue q(3, 1 << 20);
  for (uint8_t i = 0; i < 5; ++i) q.push(frame(10, i));
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.dropped(), 2u);
  EXPECT_EQ(q.pop()->bytes[0], 2);  // 0 and 1 went
  EXPECT_EQ(q.pop()->bytes[0], 3);
  EXPECT_EQ(q.pop()->bytes[0], 4);
  EXPECT_FALSE(q.pop());
  EXPECT_EQ(q.bytes(), 0u);
}

TEST(FoxgloveSendQueue, ByteBoundHoldsAndControlFramesSurvive) {
  SendQueue q(100, 100);
  q.push(frame(30, 'c'), false);  // advertise: kept
  for (uint8_t i = 0; i < 10; ++i) q.push(frame(30, i));
  EXPECT_LE(q.bytes(), 100u);
  EXPECT_EQ(q.pop()->bytes[0], 'c');
  EXPECT_EQ(q.pop()->bytes[0], 8);
  EXPECT_EQ(q.pop()->bytes[0], 9);
  EXPECT_EQ(q.push(frame(200, 'x')), 1u);  // larger than the bound: dropped itself
  EXPECT_EQ(q.size(), 0u);
}

}  // namespace
}  // namespace swarmsight::foxglove
