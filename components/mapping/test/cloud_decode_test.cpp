#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>

#include "swarmsight/mapping/cloud_decode.hpp"

namespace swarmsight::mapping {
namespace {

// A 2×1 cloud with x, y, z FLOAT32 at offsets 0, 4, 8 and an intensity after
// them, point_step 16, row_step with 8 bytes of row padding.
struct Cloud {
  CloudLayout L;
  std::vector<std::uint8_t> data;
};
Cloud make_cloud(bool big_endian = false) {
  Cloud c;
  c.L.height = 2;
  c.L.width = 1;
  c.L.point_step = 16;
  c.L.row_step = 24;
  c.L.is_bigendian = big_endian;
  c.L.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"intensity", 12, 7, 1}};
  c.data.assign(48, 0);
  const float pts[2][3] = {{1.5f, -2.0f, 0.25f}, {3.0f, 4.0f, NAN}};
  for (int r = 0; r < 2; ++r)
    for (int a = 0; a < 3; ++a) {
      std::uint8_t b[4];
      std::memcpy(b, &pts[r][a], 4);
      if (big_endian) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
      std::memcpy(c.data.data() + r * 24 + a * 4, b, 4);
    }
  return c;
}

TEST(CloudDecode, ReadsXyzAtTheirOffsetsWithRowPadding) {
  const Cloud c = make_cloud();
  const auto r = decode_xyz(c.L, c.data.data(), c.data.size());
  ASSERT_TRUE(r.ok()) << r.detail;
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_EQ(r.points[0], Eigen::Vector3d(1.5, -2.0, 0.25));
  EXPECT_EQ(r.points[1].x(), 3.0);
  EXPECT_TRUE(std::isnan(r.points[1].z())) << "NaN points are passed on (the insert skips them)";
}

TEST(CloudDecode, SwapsBigEndianData) {
  const Cloud c = make_cloud(true);
  const auto r = decode_xyz(c.L, c.data.data(), c.data.size());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.points[0], Eigen::Vector3d(1.5, -2.0, 0.25));
}

TEST(CloudDecode, FieldOrderDoesNotMatter) {
  Cloud c = make_cloud();
  std::swap(c.L.fields[0], c.L.fields[2]);
  const auto r = decode_xyz(c.L, c.data.data(), c.data.size());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.points[0], Eigen::Vector3d(1.5, -2.0, 0.25));
}

TEST(CloudDecode, MalformedLayoutsAreRejectedWithAReason) {
  {
    Cloud c = make_cloud();
    c.L.fields.erase(c.L.fields.begin() + 2);
    EXPECT_EQ(decode_xyz(c.L, c.data.data(), c.data.size()).error, "missing_field");
  }
  {
    Cloud c = make_cloud();
    c.L.fields[1].datatype = 2;  // UINT8
    EXPECT_EQ(decode_xyz(c.L, c.data.data(), c.data.size()).error, "bad_field_type");
  }
  {
    Cloud c = make_cloud();
    c.L.fields[2].offset = 13;  // 13 + 4 > point_step 16
    EXPECT_EQ(decode_xyz(c.L, c.data.data(), c.data.size()).error, "field_outside_point");
  }
  {
    Cloud c = make_cloud();
    c.L.row_step = 8;
    EXPECT_EQ(decode_xyz(c.L, c.data.data(), c.data.size()).error, "bad_row_step");
  }
  {
    Cloud c = make_cloud();
    EXPECT_EQ(decode_xyz(c.L, c.data.data(), 39).error, "short_data");  // needs 24 + 16 = 40
    EXPECT_TRUE(decode_xyz(c.L, c.data.data(), 40).ok()) << "the last row's padding may be trimmed";
  }
}

TEST(CloudDecode, AnEmptyCloudOfHugeHeightReturnsAtOnce) {
  // Found by tests/fuzz/cloud_decode_fuzz.cpp: width 0, height 2^32-1,
  // row_step 0 passes every layout check with zero data bytes; decoding used
  // to walk all 4e9 empty rows (seconds of a subscriber's thread per message).
  Cloud c = make_cloud();
  c.L.width = 0;
  c.L.height = 0xFFFFFFFFu;
  c.L.row_step = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = decode_xyz(c.L, nullptr, 0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(r.points.empty());
  EXPECT_LT(s, 0.01);
}

}  // namespace
}  // namespace swarmsight::mapping
