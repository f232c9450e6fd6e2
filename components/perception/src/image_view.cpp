#include "swarmsight/perception/image_view.hpp"

#include <cstring>

namespace swarmsight::perception {

const char* to_string(ImageError e) {
  switch (e) {
    case ImageError::kOk: return "ok";
    case ImageError::kEmpty: return "empty_image";
    case ImageError::kUnsupportedEncoding: return "unsupported_encoding";
    case ImageError::kBigEndian: return "big_endian";
    case ImageError::kBadSize: return "bad_image_size";
  }
  return "?";
}

namespace {

// OpenCV type of an encoding for this kind, or -1.
int cv_type(ImageKind kind, const std::string& enc) {
  if (kind == ImageKind::kDepth) {
    if (enc == "32FC1") return CV_32FC1;
    if (enc == "16UC1" || enc == "mono16") return CV_16UC1;
    return -1;
  }
  if (enc == "mono8" || enc == "8UC1") return CV_8UC1;
  return -1;
}

ImageWrap fail(ImageError e, std::string message) {
  ImageWrap w;
  w.error = e;
  w.message = std::move(message);
  return w;
}

}  // namespace

ImageWrap wrap_image(ImageKind kind, const std::string& encoding, uint32_t width, uint32_t height, uint32_t step,
                     uint8_t is_bigendian, const uint8_t* data, size_t size) {
  const std::string what = kind == ImageKind::kDepth ? "depth" : "gray";
  const std::string dims = std::to_string(width) + "x" + std::to_string(height);
  if (width == 0 || height == 0) return fail(ImageError::kEmpty, what + " image is " + dims);
  const int type = cv_type(kind, encoding);
  if (type < 0)
    return fail(ImageError::kUnsupportedEncoding,
                what + " encoding '" + encoding + "' (accepted: " +
                    (kind == ImageKind::kDepth ? "32FC1 [m], 16UC1 or mono16 [mm]" : "mono8, 8UC1") + ")");
  const size_t pixel = CV_ELEM_SIZE(type);
  if (is_bigendian != 0 && pixel > 1)
    return fail(ImageError::kBigEndian, what + " " + encoding + " is big-endian (only little-endian is read)");
  const uint64_t row = static_cast<uint64_t>(width) * pixel;
  if (step < row || step % pixel != 0)
    return fail(ImageError::kBadSize, what + " " + dims + " " + encoding + ": step " + std::to_string(step) +
                                          " (a row needs " + std::to_string(row) + " bytes, multiple of " +
                                          std::to_string(pixel) + ")");
  const uint64_t expected = static_cast<uint64_t>(step) * height;
  if (size != expected || data == nullptr)
    return fail(ImageError::kBadSize, what + " " + dims + " " + encoding + ": " + std::to_string(size) +
                                          " data bytes, step * height = " + std::to_string(expected));

  ImageWrap w;
  // cv::Mat takes a non-const pointer; the wrapped image is only read.
  void* bytes = const_cast<uint8_t*>(data);
  w.mat = cv::Mat(static_cast<int>(height), static_cast<int>(width), type, bytes, step);
  if (reinterpret_cast<uintptr_t>(data) % pixel != 0) {
    // A message buffer is heap memory and aligned in practice; a view into a
    // larger buffer may not be. Reading a misaligned float is not portable.
    w.mat = w.mat.clone();
    w.copied = true;
  }
  return w;
}

}  // namespace swarmsight::perception
