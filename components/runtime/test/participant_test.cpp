#include "swarmsight/runtime/participant.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

namespace swarmsight::runtime {
namespace {

using ::testing::HasSubstr;

TEST(ParticipantQos, DefaultStaysOnLoopback) {
  const auto q = participant_qos(DdsConfig{}, "drone_1", {1, true, "drone"});
  EXPECT_FALSE(q.transport().use_builtin_transports);
  ASSERT_EQ(q.transport().user_transports.size(), 1u);
  auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      q.transport().user_transports[0]);
  ASSERT_TRUE(udp);
  ASSERT_EQ(udp->interfaceWhiteList.size(), 1u);
  EXPECT_EQ(udp->interfaceWhiteList[0], "127.0.0.1");
  EXPECT_TRUE(q.wire_protocol().builtin.metatrafficMulticastLocatorList.empty());
  ASSERT_EQ(q.wire_protocol().builtin.initialPeersList.size(), 1u);
}

TEST(ParticipantQos, LeaseIsShortForFastFailover) {
  DdsConfig cfg;
  cfg.lease_duration_s = 1.5;
  const auto q = participant_qos(cfg, "drone_1", {});
  EXPECT_EQ(q.wire_protocol().builtin.discovery_config.leaseDuration.seconds, 1);
  EXPECT_EQ(q.wire_protocol().builtin.discovery_config.leaseDuration.nanosec, 500000000u);
}

TEST(ParticipantQos, InvalidAddressNamesTheField) {
  DdsConfig cfg;
  cfg.interfaces = {"127.0.0.300"};
  try {
    participant_qos(cfg, "x", {});
    FAIL();
  } catch (const params::ParamError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'interfaces' = 127.0.0.300 violates rule: an IPv4 address"));
  }
}

TEST(ParticipantQos, DiscoveryServerClientNeedsIpAndPort) {
  DdsConfig cfg;
  cfg.discovery = "client";
  cfg.discovery_servers = {"127.0.0.1"};
  EXPECT_THROW(participant_qos(cfg, "x", {}), params::ParamError);
  cfg.discovery_servers = {"127.0.0.1:11811", "127.0.0.1:11812"};
  const auto q = participant_qos(cfg, "x", {});
  EXPECT_EQ(q.wire_protocol().builtin.discovery_config.m_DiscoveryServers.size(), 2u);
}

TEST(UserData, RoundTripsIdentity) {
  const auto bytes = encode_user_data({42, false, "drone"});
  const std::string text(bytes.begin(), bytes.end());
  EXPECT_EQ(text.rfind("enclave=/;", 0), 0u);  // ROS 2 tools expect the enclave first
  const auto id = decode_user_data(bytes);
  ASSERT_TRUE(id);
  EXPECT_EQ(id->drone_id, 42u);
  EXPECT_FALSE(id->can_lead);
}

TEST(UserData, ForeignOrMalformedIsNotOurs) {
  const std::string ros = "enclave=/;";
  EXPECT_FALSE(decode_user_data({ros.begin(), ros.end()}));
  const std::string bad = "swarmsight.drone_id=abc;";
  EXPECT_FALSE(decode_user_data({bad.begin(), bad.end()}));
}

TEST(DdsConfig, AnnouncementMustFitTheLease) {
  try {
    params::load<DdsConfig>(YAML::Load("{lease_duration_s: 1.0, announcement_period_s: 0.8}"), "dds");
    FAIL();
  } catch (const params::ParamError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'announcement_period_s' = 0.8"));
    EXPECT_THAT(e.what(), HasSubstr("<= lease_duration_s / 2"));
  }
}

}  // namespace
}  // namespace swarmsight::runtime
