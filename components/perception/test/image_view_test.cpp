#include "swarmsight/perception/image_view.hpp"

#include <cstring>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace swarmsight::perception {
namespace {

using ::testing::HasSubstr;

std::vector<uint8_t> float_rows(int w, int h, size_t step, float value) {
  std::vector<uint8_t> bytes(step * h, 0xEE);  // padding bytes stay 0xEE
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) std::memcpy(bytes.data() + r * step + c * 4, &value, 4);
  return bytes;
}

TEST(WrapImage, WrapsDepthBytesWithoutCopyingAndRespectsStep) {
  const size_t step = 4 * 4 + 8;  // 4 floats + 8 padding bytes per row
  auto bytes = float_rows(4, 3, step, 2.5f);
  const ImageWrap sut = wrap_image(ImageKind::kDepth, "32FC1", 4, 3, step, 0, bytes.data(), bytes.size());
  ASSERT_TRUE(sut.ok()) << sut.message;
  EXPECT_FALSE(sut.copied);
  EXPECT_EQ(sut.mat.type(), CV_32FC1);
  EXPECT_EQ(sut.mat.cols, 4);
  EXPECT_EQ(sut.mat.rows, 3);
  EXPECT_EQ(sut.mat.step[0], step);
  EXPECT_EQ(static_cast<const void*>(sut.mat.data), static_cast<const void*>(bytes.data())) << "must not copy";
  EXPECT_FLOAT_EQ(sut.mat.at<float>(2, 3), 2.5f);
  EXPECT_EQ(cv::countNonZero(sut.mat != 2.5f), 0) << "padding must not be read as pixels";
}

TEST(WrapImage, AcceptsMillimetreDepthAndMono8) {
  std::vector<uint8_t> mm(2 * 2 * 2, 0);
  EXPECT_EQ(wrap_image(ImageKind::kDepth, "16UC1", 2, 2, 4, 0, mm.data(), mm.size()).mat.type(), CV_16UC1);
  EXPECT_EQ(wrap_image(ImageKind::kDepth, "mono16", 2, 2, 4, 0, mm.data(), mm.size()).mat.type(), CV_16UC1);
  std::vector<uint8_t> g(2 * 2, 7);
  const ImageWrap gray = wrap_image(ImageKind::kGray, "mono8", 2, 2, 2, 0, g.data(), g.size());
  ASSERT_TRUE(gray.ok());
  EXPECT_EQ(gray.mat.type(), CV_8UC1);
  // Endianness has no meaning for 1-byte pixels.
  EXPECT_TRUE(wrap_image(ImageKind::kGray, "mono8", 2, 2, 2, 1, g.data(), g.size()).ok());
}

TEST(WrapImage, RejectsDataSizeThatIsNotStepTimesHeight) {
  auto bytes = float_rows(4, 3, 16, 1.0f);
  bytes.pop_back();
  const ImageWrap sut = wrap_image(ImageKind::kDepth, "32FC1", 4, 3, 16, 0, bytes.data(), bytes.size());
  EXPECT_EQ(sut.error, ImageError::kBadSize);
  EXPECT_STREQ(to_string(sut.error), "bad_image_size");
  EXPECT_THAT(sut.message, HasSubstr("47 data bytes, step * height = 48"));
}

TEST(WrapImage, RejectsStepShorterThanARowOrNotAPixelMultiple) {
  std::vector<uint8_t> bytes(64, 0);
  const ImageWrap short_step = wrap_image(ImageKind::kDepth, "32FC1", 4, 4, 12, 0, bytes.data(), 48);
  EXPECT_EQ(short_step.error, ImageError::kBadSize);
  EXPECT_THAT(short_step.message, HasSubstr("step 12 (a row needs 16 bytes"));
  EXPECT_EQ(wrap_image(ImageKind::kDepth, "32FC1", 4, 4, 18, 0, bytes.data(), 72).error, ImageError::kBadSize);
}

TEST(WrapImage, RejectsBigEndianDepthUnknownEncodingAndEmptyImage) {
  std::vector<uint8_t> bytes(16, 0);
  const ImageWrap be = wrap_image(ImageKind::kDepth, "32FC1", 2, 2, 8, 1, bytes.data(), bytes.size());
  EXPECT_EQ(be.error, ImageError::kBigEndian);
  EXPECT_STREQ(to_string(be.error), "big_endian");
  const ImageWrap enc = wrap_image(ImageKind::kDepth, "mono8", 2, 2, 2, 0, bytes.data(), 4);
  EXPECT_EQ(enc.error, ImageError::kUnsupportedEncoding);
  EXPECT_THAT(enc.message, HasSubstr("depth encoding 'mono8'"));
  EXPECT_EQ(wrap_image(ImageKind::kGray, "rgb8", 2, 2, 6, 0, bytes.data(), 12).error,
            ImageError::kUnsupportedEncoding);
  const ImageWrap empty = wrap_image(ImageKind::kGray, "mono8", 0, 2, 0, 0, bytes.data(), 0);
  EXPECT_EQ(empty.error, ImageError::kEmpty);
  EXPECT_STREQ(to_string(empty.error), "empty_image");
}

TEST(WrapImage, CopiesMisalignedFloatBytes) {
  auto bytes = float_rows(2, 2, 8, 3.0f);
  std::vector<uint8_t> shifted(bytes.size() + 1);
  std::memcpy(shifted.data() + 1, bytes.data(), bytes.size());
  const ImageWrap sut = wrap_image(ImageKind::kDepth, "32FC1", 2, 2, 8, 0, shifted.data() + 1, bytes.size());
  ASSERT_TRUE(sut.ok());
  EXPECT_TRUE(sut.copied);
  EXPECT_FLOAT_EQ(sut.mat.at<float>(1, 1), 3.0f);
}

}  // namespace
}  // namespace swarmsight::perception
