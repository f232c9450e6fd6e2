// Fuzz harness: sensor_msgs/PointCloud2 decoding of the local_mapper
// (components/mapping/src/cloud_decode.cpp), a message any peer on the
// domain can publish. The input picks the layout (sizes, steps, byte order,
// fields with any name/offset/datatype/count) and the point data; the decoder
// must either refuse the cloud with a reason or return height*width points
// read inside the data (ASan checks every read).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_input.hpp"
#include "swarmsight/mapping/cloud_decode.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  swarmsight::fuzz::FuzzInput in(data, size);
  swarmsight::mapping::CloudLayout L;
  // Small values mostly, so the data can match; any 32-bit value sometimes.
  auto dim = [&in]() -> std::uint32_t { return in.flag() ? in.raw<std::uint32_t>() : in.range<std::uint32_t>(0, 64); };
  L.height = dim();
  L.width = dim();
  L.point_step = dim();
  L.row_step = in.flag() ? L.width * L.point_step + in.range<std::uint32_t>(0, 16) : dim();
  L.is_bigendian = in.flag();
  const int nf = in.range<int>(0, 6);
  static const char* names[] = {"x", "y", "z", "rgb", "", "xx"};
  for (int i = 0; i < nf; ++i) {
    swarmsight::mapping::CloudField f;
    f.name = in.flag() ? names[in.u8() % 6] : in.string(3);
    f.offset = in.flag() ? in.raw<std::uint32_t>() : in.range<std::uint32_t>(0, 32);
    f.datatype = in.u8() % 10;
    f.count = in.range<std::uint32_t>(0, 2);
    L.fields.push_back(f);
  }
  const auto bytes = in.rest();
  if (std::getenv("FUZZ_VERBOSE"))
    std::fprintf(stderr, "height %u width %u point_step %u row_step %u big %d fields %zu data %zu\n", L.height,
                 L.width, L.point_step, L.row_step, int(L.is_bigendian), L.fields.size(), bytes.size());
  const auto r = swarmsight::mapping::decode_xyz(L, bytes.data(), bytes.size());
  if (r.ok() && r.points.size() != static_cast<std::size_t>(L.height) * L.width) __builtin_trap();
  if (!r.ok() && !r.points.empty()) __builtin_trap();
  return 0;
}
