#include "swarmsight/mapping/cloud_decode.hpp"

#include <cstring>

namespace swarmsight::mapping {
namespace {

constexpr std::uint8_t kFloat32 = 7;
constexpr std::uint8_t kFloat64 = 8;

bool host_is_bigendian() {
  const std::uint16_t one = 1;
  std::uint8_t b;
  std::memcpy(&b, &one, 1);
  return b == 0;
}

template <class T>
T read_value(const std::uint8_t* p, bool swap) {
  std::uint8_t buf[sizeof(T)];
  std::memcpy(buf, p, sizeof(T));
  if (swap)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(buf[i], buf[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, buf, sizeof(T));
  return v;
}

}  // namespace

CloudDecodeResult decode_xyz(const CloudLayout& L, const std::uint8_t* data, std::size_t size) {
  CloudDecodeResult r;
  const CloudField* f[3] = {nullptr, nullptr, nullptr};
  const char* names[3] = {"x", "y", "z"};
  for (const auto& fld : L.fields)
    for (int a = 0; a < 3; ++a)
      if (fld.name == names[a] && !f[a]) f[a] = &fld;
  for (int a = 0; a < 3; ++a) {
    if (!f[a]) {
      r.error = "missing_field";
      r.detail = std::string("no '") + names[a] + "' field";
      return r;
    }
    if ((f[a]->datatype != kFloat32 && f[a]->datatype != kFloat64) || f[a]->count == 0) {
      r.error = "bad_field_type";
      r.detail = std::string("field '") + names[a] + "' datatype " + std::to_string(f[a]->datatype) +
                 " count " + std::to_string(f[a]->count) + " (need FLOAT32/FLOAT64)";
      return r;
    }
    const std::uint64_t bytes = f[a]->datatype == kFloat32 ? 4 : 8;
    if (std::uint64_t(f[a]->offset) + bytes > L.point_step) {
      r.error = "field_outside_point";
      r.detail = std::string("field '") + names[a] + "' at offset " + std::to_string(f[a]->offset) +
                 " does not fit in point_step " + std::to_string(L.point_step);
      return r;
    }
  }
  if (std::uint64_t(L.row_step) < std::uint64_t(L.width) * L.point_step) {
    r.error = "bad_row_step";
    r.detail = "row_step " + std::to_string(L.row_step) + " < width " + std::to_string(L.width) +
               " x point_step " + std::to_string(L.point_step);
    return r;
  }
  // The last row only needs width*point_step bytes (some writers trim the padding).
  const std::uint64_t need =
      L.height == 0 ? 0 : std::uint64_t(L.height - 1) * L.row_step + std::uint64_t(L.width) * L.point_step;
  if (size < need) {
    r.error = "short_data";
    r.detail = "data has " + std::to_string(size) + " bytes, layout needs " + std::to_string(need);
    return r;
  }
  // No points: done. Without this, a cloud of width 0 and height 2^32-1 (a
  // layout every check above accepts, with no data at all) kept the mapper's
  // callback looping over 4e9 empty rows for seconds (found by fuzzing,
  // tests/fuzz/corpus/cloud_decode).
  if (L.width == 0 || L.height == 0) return r;
  const bool swap = L.is_bigendian != host_is_bigendian();
  r.points.reserve(std::size_t(L.height) * L.width);
  for (std::uint32_t row = 0; row < L.height; ++row) {
    const std::uint8_t* rp = data + std::size_t(row) * L.row_step;
    for (std::uint32_t c = 0; c < L.width; ++c) {
      const std::uint8_t* pp = rp + std::size_t(c) * L.point_step;
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a)
        p[a] = f[a]->datatype == kFloat32 ? double(read_value<float>(pp + f[a]->offset, swap))
                                          : read_value<double>(pp + f[a]->offset, swap);
      r.points.push_back(p);
    }
  }
  return r;
}

}  // namespace swarmsight::mapping
