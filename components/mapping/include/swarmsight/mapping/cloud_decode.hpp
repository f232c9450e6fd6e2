#pragma once
// Decoding of sensor_msgs/PointCloud2 point data into xyz points, without the
// DDS types (the component copies the few fields), so malformed clouds are
// unit-tested. Only what a known-map insert needs: x, y, z as FLOAT32 or
// FLOAT64 at any offsets, any point_step/row_step, either byte order.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace swarmsight::mapping {

struct CloudField {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;  ///< sensor_msgs/PointField constants (7 = FLOAT32, 8 = FLOAT64)
  std::uint32_t count = 1;
};

struct CloudLayout {
  std::uint32_t height = 0, width = 0;
  std::uint32_t point_step = 0, row_step = 0;
  bool is_bigendian = false;
  std::vector<CloudField> fields;
};

struct CloudDecodeResult {
  std::string error;  ///< empty = ok; else a short reason ("missing_field", ...)
  std::string detail; ///< human-readable numbers for the log
  std::vector<Eigen::Vector3d> points;  ///< may contain NaN (non-dense clouds): the insert skips them
  bool ok() const { return error.empty(); }
};

/// Decodes every point's x, y, z. Errors: "missing_field" (no x/y/z),
/// "bad_field_type" (not FLOAT32/FLOAT64, or count 0), "field_outside_point"
/// (offset + size > point_step), "bad_row_step" (row_step < width*point_step),
/// "short_data" (data smaller than height*row_step).
CloudDecodeResult decode_xyz(const CloudLayout& layout, const std::uint8_t* data, std::size_t size);

}  // namespace swarmsight::mapping
