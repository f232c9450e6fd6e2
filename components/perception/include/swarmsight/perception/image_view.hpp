#pragma once
// Wraps the bytes of a ROS-style image (sensor_msgs/Image fields) in a
// cv::Mat header without copying, after checking that the bytes really are
// the image they claim to be. Pure (no DDS include): the drone_detector
// component passes the message fields in.
//
// Accepted encodings (REP 118 depth images and mono8):
//   depth: "32FC1" (metres), "16UC1" / "mono16" (millimetres), 0 = invalid
//   gray:  "mono8" / "8UC1"
// Checks, each with its own error (the component drops the frame with the
// error's reason): no pixels; unknown encoding; big-endian data for a
// multi-byte encoding (the detector reads host = little-endian order; for
// 1-byte pixels endianness has no meaning and the flag is ignored); a row
// `step` shorter than a row or not a multiple of the pixel size; a data size
// that is not exactly step * height.
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace swarmsight::perception {

enum class ImageKind : uint8_t { kDepth, kGray };

enum class ImageError : uint8_t {
  kOk = 0,
  kEmpty,                ///< width or height is 0
  kUnsupportedEncoding,  ///< not one of the encodings above for this kind
  kBigEndian,            ///< is_bigendian != 0 with multi-byte pixels
  kBadSize,              ///< step too short / not a pixel multiple, or data size != step * height
};

/// Drop reason of an error: "empty_image", "unsupported_encoding",
/// "big_endian", "bad_image_size" ("ok" for kOk).
const char* to_string(ImageError e);

struct ImageWrap {
  cv::Mat mat;  ///< header over the caller's bytes (or an owned copy, see `copied`)
  ImageError error = ImageError::kOk;
  std::string message;  ///< for a non-ok error: what was wrong, with the numbers
  /// True when the bytes had to be copied because their address is not
  /// aligned to the pixel size (OpenCV and the detector read whole pixels).
  bool copied = false;
  bool ok() const { return error == ImageError::kOk; }
};

/// Wraps `size` bytes at `data` as a height x width image with row stride
/// `step` [bytes]. Unless `copied`, the result points into `data`: the bytes
/// must outlive the returned Mat, which must only be read.
ImageWrap wrap_image(ImageKind kind, const std::string& encoding, uint32_t width, uint32_t height, uint32_t step,
                     uint8_t is_bigendian, const uint8_t* data, size_t size);

}  // namespace swarmsight::perception
