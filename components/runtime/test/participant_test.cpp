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
  for (const char* bad : {"127.0.0.1:11811x", "127.0.0.1.:11811", "127.0.0.1:", "127.0.0.1:0"}) {
    cfg.discovery_servers = {bad};
    EXPECT_THROW(participant_qos(cfg, "x", {}), params::ParamError) << bad;
  }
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

// ---- discovery on one host (issue 18) -------------------------------------

TEST(InitialPeersRange, WithoutSwarmSizeIsTheConfiguredRange) {
  DdsConfig cfg;
  EXPECT_EQ(initial_peers_range(cfg, 0), 32);
  cfg.max_initial_peers_range = 4;
  EXPECT_EQ(initial_peers_range(cfg, 0), 4);
}

TEST(InitialPeersRange, CoversTheWholeSwarmOnLoopbackPlusSpareIds) {
  DdsConfig cfg;
  cfg.swarm_size = 48;  // the issue's `swarmsight swarm --drones 48`: 32 ids left 16 monitors half-blind
  EXPECT_EQ(initial_peers_range(cfg, 7), 48 + kSpareParticipantIds);
  cfg.swarm_size = 10;  // never below the configured range
  EXPECT_EQ(initial_peers_range(cfg, 7), 32);
  cfg.swarm_size = 112;
  EXPECT_EQ(initial_peers_range(cfg, 7), 120);  // capped at the domain's block
}

TEST(InitialPeersRange, ParticipantQosProbesTheSizedRange) {
  DdsConfig cfg;
  cfg.swarm_size = 60;
  const auto q = participant_qos(cfg, "drone_1", {1, true, "drone"});
  auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      q.transport().user_transports.at(0));
  ASSERT_TRUE(udp);
  EXPECT_EQ(udp->maxInitialPeersRange, 68u);
  EXPECT_GE(q.wire_protocol().builtin.mutation_tries, 119u) << "every id of the block must be reachable by mutation";
}

TEST(InitialPeersRange, RadioPeersKeepTheConfiguredRange) {
  DdsConfig cfg;
  cfg.initial_peers = {"10.0.0.2", "10.0.0.3"};  // one drone per address: its few ids are already probed
  cfg.swarm_size = 100;
  EXPECT_EQ(initial_peers_range(cfg, 0), 32);
}

TEST(InitialPeersRange, ASwarmThatCannotFitOneHostIsAConfigError) {
  EXPECT_EQ(host_participant_capacity(0), 120);
  EXPECT_EQ(host_participant_capacity(231), 120);
  EXPECT_EQ(host_participant_capacity(232), 63);  // 7411 + 250·232 + 2·62 = 65535
  DdsConfig cfg;
  cfg.swarm_size = 121;
  try {
    initial_peers_range(cfg, 0);
    FAIL();
  } catch (const params::ParamError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'swarm_size' = 121 violates rule: at most 120 participants on one host"));
  }
  cfg.swarm_size = 64;
  EXPECT_THROW(initial_peers_range(cfg, 232), params::ParamError);
  cfg.swarm_size = 63;
  EXPECT_EQ(initial_peers_range(cfg, 232), 63);
}

TEST(DiscoveryCheck, QuietDuringTheGraceTime) {
  DiscoveryCheck sut(48, 5.0);
  EXPECT_EQ(sut.update(1.0, 3).level, DiscoveryCheck::Verdict::Level::kNone);
  EXPECT_FALSE(sut.incomplete());
}

TEST(DiscoveryCheck, WarnsWhenShortAfterTheGraceAndSaysWhenComplete) {
  DiscoveryCheck sut(48, 5.0, 10.0);
  auto v = sut.update(5.0, 32);
  EXPECT_EQ(v.level, DiscoveryCheck::Verdict::Level::kWarn);
  EXPECT_THAT(v.message, HasSubstr("knows 32 of 47 peers of the swarm of 48"));
  EXPECT_TRUE(sut.incomplete());
  EXPECT_EQ(sut.update(5.5, 32).level, DiscoveryCheck::Verdict::Level::kNone);  // rate-limited
  EXPECT_EQ(sut.update(6.0, 40).level, DiscoveryCheck::Verdict::Level::kWarn);  // the count changed
  EXPECT_EQ(sut.update(16.0, 40).level, DiscoveryCheck::Verdict::Level::kWarn); // repeated after repeat_s
  v = sut.update(17.0, 47);
  EXPECT_EQ(v.level, DiscoveryCheck::Verdict::Level::kInfo);
  EXPECT_THAT(v.message, HasSubstr("discovery complete: knows all 47 peers"));
  EXPECT_FALSE(sut.incomplete());
  EXPECT_EQ(sut.update(18.0, 48).level, DiscoveryCheck::Verdict::Level::kNone);  // extra tools are fine
}

TEST(DiscoveryCheck, OffWithoutASwarmSize) {
  DiscoveryCheck sut(0, 1.0);
  EXPECT_FALSE(sut.enabled());
  EXPECT_EQ(sut.update(100.0, 0).level, DiscoveryCheck::Verdict::Level::kNone);
}

}  // namespace
}  // namespace swarmsight::runtime
