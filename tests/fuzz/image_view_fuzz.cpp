// Fuzz harness: the drone_detector's image view
// (components/perception/src/image_view.cpp) with any width, height,
// step, encoding, endianness flag and data size, as a peer publishing
// sensor_msgs/Image can send. An accepted image is read completely (every
// row, cv::sum and a min/max over the pixels), so a view that claims more
// bytes than it has shows up as an ASan report. An accepted depth image then
// goes where the local_mapper puts it (KnownMap::insert_depth) with any
// intrinsics (0, NaN, huge focal lengths).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fuzz_input.hpp"
#include "swarmsight/mapping/known_map.hpp"
#include "swarmsight/perception/image_view.hpp"

namespace sp = swarmsight::perception;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  swarmsight::fuzz::FuzzInput in(data, size);
  const auto kind = in.flag() ? sp::ImageKind::kDepth : sp::ImageKind::kGray;
  static const char* encodings[] = {"32FC1", "16UC1", "mono16", "mono8", "8UC1", "rgb8", "", "32FC"};
  const std::string enc = in.flag() ? encodings[in.u8() % 8] : in.string(8);
  auto dim = [&in]() -> std::uint32_t { return in.flag() ? in.raw<std::uint32_t>() : in.range<std::uint32_t>(0, 48); };
  const std::uint32_t width = dim(), height = dim();
  const std::uint32_t step = in.flag() ? dim() : width * in.range<std::uint32_t>(1, 4) + in.range<std::uint32_t>(0, 3);
  const std::uint8_t big = in.flag() ? in.u8() : 0;
  swarmsight::mapping::PinholeIntrinsics K{40.0, 40.0, 24.0, 24.0};
  if (in.flag()) K = {in.number(), in.number(), in.number(), in.number()};
  const bool fit = in.flag();        // data sized step*height (capped), else whatever is left
  const std::size_t misalign = in.range<std::size_t>(0, 3);  // view into a larger buffer
  std::vector<std::uint8_t> rest = in.rest();
  std::size_t n = rest.size();
  if (fit) {
    const std::uint64_t want = static_cast<std::uint64_t>(step) * height;
    n = want > (1u << 20) ? rest.size() : static_cast<std::size_t>(want);
  }
  // Exactly n bytes after the offset, so any read past them is out of bounds.
  std::vector<std::uint8_t> buf(misalign + n);
  for (std::size_t i = 0; i < n && i < rest.size(); ++i) buf[misalign + i] = rest[i];
  const std::uint8_t* p = buf.data() + misalign;
  const auto w = sp::wrap_image(kind, enc, width, height, step, big, n ? p : nullptr, n);
  if (!w.ok()) {
    if (w.message.empty() || std::string(sp::to_string(w.error)) == "ok") __builtin_trap();
    return 0;
  }
  if (w.mat.rows != static_cast<int>(height) || w.mat.cols != static_cast<int>(width)) __builtin_trap();
  volatile double acc = cv::sum(w.mat)[0];
  double lo = 0, hi = 0;
  cv::minMaxLoc(w.mat, &lo, &hi);
  for (int r = 0; r < w.mat.rows; ++r) {
    const std::uint8_t* row = w.mat.ptr<std::uint8_t>(r);
    acc = acc + row[w.mat.elemSize() * static_cast<std::size_t>(w.mat.cols) - 1];
  }
  (void)acc;
  if (kind == sp::ImageKind::kDepth) {
    swarmsight::mapping::KnownMap map;
    const auto r = map.insert_depth(w.mat, K, Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1.5));
    (void)r;
  }
  return 0;
}
