#include "swarmsight/perception/stamp_buffer.hpp"

#include <string>

#include <gtest/gtest.h>

#include "swarmsight/perception/drone_detector_params.hpp"

namespace swarmsight::perception {
namespace {

using Buffer = StampBuffer<std::string>;

TEST(StampBuffer, TakesOnlyTheExactStamp) {
  Buffer sut(3);
  EXPECT_FALSE(sut.put(100, 0.0, "a"));
  EXPECT_FALSE(sut.put(200, 0.0, "b"));
  EXPECT_FALSE(sut.take(101));
  const auto e = sut.take(200);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->value, "b");
  EXPECT_EQ(sut.size(), 1u);
  EXPECT_FALSE(sut.take(200)) << "taken once";
}

TEST(StampBuffer, FullBufferEvictsTheOldestArrival) {
  Buffer sut(2);
  sut.put(1, 0.0, "first");
  sut.put(2, 0.1, "second");
  const auto out = sut.put(3, 0.2, "third");
  ASSERT_TRUE(out);
  EXPECT_EQ(out->first.value, "first");
  EXPECT_EQ(out->second, Buffer::Displacement::kEvicted);
  EXPECT_EQ(sut.size(), 2u);
  EXPECT_TRUE(sut.take(2));
  EXPECT_TRUE(sut.take(3));
}

TEST(StampBuffer, SameStampReplacesThePreviousEntry) {
  Buffer sut(2);
  sut.put(5, 0.0, "old");
  const auto out = sut.put(5, 0.1, "new");
  ASSERT_TRUE(out);
  EXPECT_EQ(out->first.value, "old");
  EXPECT_EQ(out->second, Buffer::Displacement::kReplaced);
  EXPECT_EQ(sut.take(5)->value, "new");
}

TEST(StampBuffer, ExpiresEntriesOlderThanTheTimeoutOldestFirst) {
  Buffer sut(5);
  sut.put(1, 1.0, "a");
  sut.put(2, 1.1, "b");
  sut.put(3, 1.3, "c");
  EXPECT_TRUE(sut.expire(1.2, 0.2).empty()) << "nothing is older than 0.2 s yet";
  const auto out = sut.expire(1.35, 0.2);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].value, "a");
  EXPECT_EQ(out[1].value, "b");
  EXPECT_EQ(sut.size(), 1u);
}

TEST(DroneDetectorComponentParams, LoadsDetectorKeysAndPairingKeysAndRejectsUnknownOnes) {
  const auto p = params::load<DroneDetectorComponentParams>(
      YAML::Load("{quantile: 0.3, classical_min_fill: 0.5, p_BC: [0.1, 0, 0], pair_timeout_s: 0.5}"), "test");
  EXPECT_DOUBLE_EQ(p.detector.detector.depth_rule.quantile, 0.3);
  EXPECT_DOUBLE_EQ(p.detector.classical.min_fill, 0.5);
  EXPECT_DOUBLE_EQ(p.mount().p_BC.x(), 0.1);
  EXPECT_DOUBLE_EQ(p.pair_timeout_s, 0.5);
  try {
    params::load<DroneDetectorComponentParams>(YAML::Load("{pair_timeout: 0.5}"), "component 'drone_detector'");
    FAIL() << "unknown key accepted";
  } catch (const params::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown parameter 'pair_timeout'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(params::load<DroneDetectorComponentParams>(YAML::Load("{backend: yolo_onnx}"), "test"),
               params::ParamError)
      << "the detector's own cross-field check must still run";
}

}  // namespace
}  // namespace swarmsight::perception
