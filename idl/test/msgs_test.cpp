// Every IDL type: registered with its ROS 2 wire name and CDR round trip; key
// types filled with values; the exact bytes of a Header as ROS 2 puts them on
// the wire (XCDR1, little endian).
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/rtps/common/SerializedPayload.h>

#include "swarmsight/msgs.hpp"

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

template <class Msg>
Msg round_trip(const Msg& in, size_t* bytes = nullptr) {
  typename swarmsight::msgs::Traits<Msg>::PubSubType t;
  const uint32_t size = t.getSerializedSizeProvider(const_cast<Msg*>(&in))();
  SerializedPayload_t payload(size);
  EXPECT_TRUE(t.serialize(const_cast<Msg*>(&in), &payload));
  if (bytes) *bytes = payload.length;
  Msg out;
  EXPECT_TRUE(t.deserialize(&payload, &out));
  return out;
}

/// "geometry_msgs/msg/Point" -> "geometry_msgs::msg::dds_::Point_" (srv likewise)
std::string expected_wire_name(const std::string& ros) {
  const auto a = ros.find('/'), b = ros.rfind('/');
  return ros.substr(0, a) + "::" + ros.substr(a + 1, b - a - 1) + "::dds_::" + ros.substr(b + 1) + "_";
}

TEST(Msgs, EveryTypeHasTheRos2WireNameAndRoundTrips) {
  int count = 0;
#define CHECK_TYPE(T)                                                             \
  {                                                                               \
    using Tr = swarmsight::msgs::Traits<T>;                                       \
    Tr::PubSubType pst;                                                           \
    EXPECT_EQ(std::string(pst.getName()), expected_wire_name(Tr::ros_name()));   \
    EXPECT_FALSE(pst.m_isGetKeyDefined) << Tr::ros_name() << " must be keyless"; \
    T in;                                                                         \
    EXPECT_TRUE(round_trip(in) == in) << Tr::ros_name();                          \
    ++count;                                                                      \
  }
  SWARMSIGHT_FOR_EACH_MSG(CHECK_TYPE)
#undef CHECK_TYPE
  EXPECT_GE(count, 36);
}

TEST(Msgs, HeaderBytesMatchRos2Cdr) {
  std_msgs::msg::Header h;
  h.stamp().sec(1);
  h.stamp().nanosec(2);
  h.frame_id("ab");
  std_msgs::msg::HeaderPubSubType t;
  SerializedPayload_t payload(t.getSerializedSizeProvider(&h)());
  ASSERT_TRUE(t.serialize(&h, &payload));
  // encapsulation CDR_LE | sec | nanosec | string length 3 | 'a' 'b' '\0'
  const unsigned char expected[] = {0x00, 0x01, 0x00, 0x00, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 'a', 'b', 0};
  ASSERT_EQ(payload.length, sizeof(expected));
  EXPECT_EQ(std::memcmp(payload.data, expected, sizeof(expected)), 0);
}

TEST(Msgs, OdometryWithCovarianceRoundTrips) {
  nav_msgs::msg::Odometry o;
  o.header().frame_id("drone_3/odom");
  o.child_frame_id("drone_3/base_link");
  o.pose().pose().position().x(1.5);
  o.pose().pose().orientation().w(1.0);
  for (int i = 0; i < 36; ++i) o.pose().covariance()[i] = i * 0.5;
  o.twist().twist().linear().y(-2.0);
  EXPECT_TRUE(round_trip(o) == o);
}

TEST(Msgs, LargeImageRoundTrips) {
  sensor_msgs::msg::Image img;
  img.width(640);
  img.height(480);
  img.encoding("32FC1");
  img.step(640 * 4);
  img.data().resize(640 * 480 * 4);
  for (size_t i = 0; i < img.data().size(); ++i) img.data()[i] = static_cast<uint8_t>(i * 7);
  size_t bytes = 0;
  EXPECT_TRUE(round_trip(img, &bytes) == img);
  EXPECT_GT(bytes, 640u * 480u * 4u);
}

TEST(Msgs, SwarmTypesRoundTrip) {
  swarmsight_msgs::msg::DetectionArray d;
  d.observer_id(2);
  swarmsight_msgs::msg::Detection one;
  one.target_id(-1);
  one.position_body().x(2.5);
  one.covariance()[8] = 0.09;
  d.detections().push_back(one);
  EXPECT_TRUE(round_trip(d) == d);

  swarmsight_msgs::msg::FilterSnapshot s;
  s.drone_ids({0, 1, 2});
  s.drift(std::vector<double>(9, 0.25));
  s.covariance_upper(std::vector<double>(45, 1e-3));
  EXPECT_TRUE(round_trip(s) == s);

  swarmsight_msgs::msg::TaskStatus st;
  st.status(swarmsight_msgs::msg::TaskStatus_Constants::REJECTED);
  st.reason(swarmsight_msgs::msg::TaskStatus_Constants::REASON_VISIBILITY);
  st.detail("occluded by tree");
  EXPECT_TRUE(round_trip(st) == st);
}

TEST(Msgs, MarkerArrayRoundTripsWithPointsAndConstants) {
  visualization_msgs::msg::MarkerArray a;
  visualization_msgs::msg::Marker m;
  m.type(visualization_msgs::msg::Marker_Constants::LINE_STRIP);
  m.ns("ellipses");
  geometry_msgs::msg::Point p;
  p.x(1);
  m.points().push_back(p);
  m.points().push_back(p);
  a.markers().push_back(m);
  EXPECT_TRUE(round_trip(a) == a);
  EXPECT_EQ(visualization_msgs::msg::Marker_Constants::DELETEALL, 3);
}

}  // namespace
