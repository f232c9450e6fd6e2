// ros_discovery_info content: GID layout and node lists.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <gtest/gtest.h>

#include "swarmsight/runtime/ros_discovery.hpp"

namespace swarmsight::runtime {
namespace {

namespace rtps = eprosima::fastrtps::rtps;

rtps::GUID_t guid(uint8_t seed, uint32_t entity) {
  rtps::GUID_t g;
  for (int i = 0; i < 12; ++i) g.guidPrefix.value[i] = static_cast<rtps::octet>(seed + i);
  g.entityId = entity;
  return g;
}

TEST(RosDiscovery, GidIsTheSixteenGuidBytesInOrder) {
  const auto g = guid(0x10, 0x00000103);
  const auto gid = to_gid(g);
  ASSERT_EQ(gid.data().size(), 16u);  // Iron/Jazzy layout (Humble: 24)
  for (int i = 0; i < 12; ++i) EXPECT_EQ(gid.data()[i], 0x10 + i);
  // Entity id bytes in wire order: the 3-byte entity key, then the entity kind.
  EXPECT_EQ(gid.data()[12], 0x00);
  EXPECT_EQ(gid.data()[13], 0x00);
  EXPECT_EQ(gid.data()[14], 0x01);
  EXPECT_EQ(gid.data()[15], 0x03);
  EXPECT_EQ(from_gid(gid), g);
}

TEST(RosDiscovery, InfoListsEveryNodeWithItsEndpoints) {
  const auto p = guid(1, 0x000001c1);
  const std::vector<RosNodeEndpoints> nodes{
      {"/drone_2", "container", {}, {guid(1, 0x100)}},
      {"/drone_2", "drift_estimator", {guid(1, 0x204), guid(1, 0x304)}, {guid(1, 0x403)}},
  };
  const auto info = make_participant_entities_info(p, nodes);
  EXPECT_EQ(from_gid(info.gid()), p);
  ASSERT_EQ(info.node_entities_info_seq().size(), 2u);
  const auto& n = info.node_entities_info_seq()[1];
  EXPECT_EQ(n.node_namespace(), "/drone_2");
  EXPECT_EQ(n.node_name(), "drift_estimator");
  ASSERT_EQ(n.reader_gid_seq().size(), 2u);
  EXPECT_EQ(from_gid(n.reader_gid_seq()[1]), guid(1, 0x304));
  ASSERT_EQ(n.writer_gid_seq().size(), 1u);
  EXPECT_EQ(from_gid(n.writer_gid_seq()[0]), guid(1, 0x403));
}

TEST(RosDiscovery, TooLongNodeNameIsRejectedNotTruncated) {
  EXPECT_THROW(make_participant_entities_info(guid(1, 0x1c1), {{"/d", std::string(300, 'a'), {}, {}}}),
               std::invalid_argument);
}

TEST(RosDiscovery, CdrLayoutMatchesRos2) {
  // gid (16) + sequence length (4) + namespace (4 + "/d\0" = 3, padded to 8) + name (4 + "n\0") +
  // two empty sequences: ROS 2 Jazzy's bytes for the same message.
  const auto info = make_participant_entities_info(guid(0, 0x1c1), {{"/d", "n", {}, {}}});
  rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType ts;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(1024);
  ASSERT_TRUE(ts.serialize(const_cast<rmw_dds_common::msg::ParticipantEntitiesInfo*>(&info), &payload));
  // 4 encapsulation bytes, then: 16 gid + 4 seq len + (4 + 3) ns + 1 pad + (4 + 2) name + 2 pad + 4 + 4.
  EXPECT_EQ(payload.length, 4u + 16 + 4 + 7 + 1 + 6 + 2 + 4 + 4);
  EXPECT_EQ(payload.data[4 + 16], 1);  // one node (little endian)
}

TEST(RosDiscovery, HumbleLayoutIsTheGuidPlusEightZeroBytes) {
  const auto info = make_participant_entities_info(guid(7, 0x1c1), {{"/d", "n", {guid(7, 0x204)}, {}}});
  const auto h = to_humble(info);
  ASSERT_EQ(h.gid().data().size(), 24u);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(h.gid().data()[i], info.gid().data()[i]);
  for (int i = 16; i < 24; ++i) EXPECT_EQ(h.gid().data()[i], 0);
  ASSERT_EQ(h.node_entities_info_seq().size(), 1u);
  EXPECT_EQ(h.node_entities_info_seq()[0].node_name(), "n");
  EXPECT_EQ(h.node_entities_info_seq()[0].reader_gid_seq()[0].data()[15],
            info.node_entities_info_seq()[0].reader_gid_seq()[0].data()[15]);
  // On the wire: 8 more bytes per GID than the Iron layout.
  rmw_dds_common_humble::msg::ParticipantEntitiesInfoPubSubType hts;
  rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType ts;
  eprosima::fastrtps::rtps::SerializedPayload_t a(1024), b(1024);
  ASSERT_TRUE(hts.serialize(const_cast<rmw_dds_common_humble::msg::ParticipantEntitiesInfo*>(&h), &a));
  ASSERT_TRUE(ts.serialize(const_cast<rmw_dds_common::msg::ParticipantEntitiesInfo*>(&info), &b));
  EXPECT_EQ(a.length, b.length + 2 * 8);
  EXPECT_EQ(ros_discovery_layout_from_string("humble"), RosDiscoveryLayout::kHumble);
  EXPECT_EQ(ros_discovery_layout_from_string("jazzy"), RosDiscoveryLayout::kJazzy);
  EXPECT_EQ(ros_discovery_layout_from_string("iron"), RosDiscoveryLayout::kJazzy);  // alias: same layout
  EXPECT_THROW(ros_discovery_layout_from_string("foxy"), std::invalid_argument);
}

template <class Msg, class PubSub>
std::vector<uint8_t> wire_bytes(const Msg& m) {
  PubSub ts;
  eprosima::fastrtps::rtps::SerializedPayload_t p(ts.getSerializedSizeProvider(const_cast<Msg*>(&m))());
  EXPECT_TRUE(ts.serialize(const_cast<Msg*>(&m), &p));
  return {p.data, p.data + p.length};
}

// Layout auto reads other participants' messages with no type of its own: the
// bytes must tell the layout, for every shape of message (no node, nodes with
// and without endpoints, names whose lengths need padding).
TEST(RosDiscovery, GidLayoutIsDetectedFromTheBytes) {
  const std::vector<std::vector<RosNodeEndpoints>> shapes{
      {},
      {{"/", "talker", {}, {guid(3, 0x103)}}},
      {{"/drone_2", "container", {}, {guid(1, 0x100)}},
       {"/drone_2", "drift_estimator", {guid(1, 0x204), guid(1, 0x304)}, {guid(1, 0x403)}},
       {"/a/b", "xyz", {}, {}}},
  };
  for (size_t i = 0; i < shapes.size(); ++i) {
    const auto info = make_participant_entities_info(guid(9, 0x1c1), shapes[i]);
    const auto j = wire_bytes<rmw_dds_common::msg::ParticipantEntitiesInfo,
                              rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType>(info);
    const auto h = wire_bytes<rmw_dds_common_humble::msg::ParticipantEntitiesInfo,
                              rmw_dds_common_humble::msg::ParticipantEntitiesInfoPubSubType>(to_humble(info));
    EXPECT_EQ(detect_gid_layout(j.data(), j.size()), RosDiscoveryLayout::kJazzy) << "shape " << i;
    EXPECT_EQ(detect_gid_layout(h.data(), h.size()), RosDiscoveryLayout::kHumble) << "shape " << i;
    // Cut short or with bytes added, neither layout fits.
    EXPECT_EQ(detect_gid_layout(j.data(), j.size() - 4), std::nullopt) << "shape " << i;
    auto longer = h;
    longer.insert(longer.end(), {1, 2, 3, 4, 5, 6, 7, 8});
    EXPECT_EQ(detect_gid_layout(longer.data(), longer.size()), std::nullopt) << "shape " << i;
  }
  const std::vector<uint8_t> garbage{0x00, 0x01, 0x00, 0x00, 0xff, 0xff, 0xff, 0xff};
  EXPECT_EQ(detect_gid_layout(garbage.data(), garbage.size()), std::nullopt);
  EXPECT_EQ(detect_gid_layout(garbage.data(), 2), std::nullopt);
}

}  // namespace
}  // namespace swarmsight::runtime
