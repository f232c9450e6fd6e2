#include "swarmsight/common/stream_watchdog.hpp"

#include <gtest/gtest.h>

namespace swarmsight {
namespace {

using Stamp = StreamWatchdog::Stamp;
using Event = StreamWatchdog::Event;

TEST(StreamWatchdog, StreamThatStopsIsReportedOnceAndResumes) {
  StreamWatchdog sut(0.5);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(sut.on_sample(0.1 * k, 100.0 + 0.1 * k).stamp, Stamp::kNewer);
    EXPECT_EQ(sut.check(100.0 + 0.1 * k + 0.05), Event::kNone);
  }
  // The camera stops after the sample received at 100.9.
  EXPECT_EQ(sut.check(101.4), Event::kNone);  // 0.5 s: not more than the timeout yet
  EXPECT_EQ(sut.check(101.41), Event::kStalled);
  EXPECT_TRUE(sut.stalled());
  EXPECT_EQ(sut.check(105.0), Event::kNone);  // once per silence
  EXPECT_NEAR(sut.silent_for(105.0), 4.1, 1e-9);
  EXPECT_EQ(sut.stalls(), 1u);

  const auto s = sut.on_sample(5.0, 105.1);
  EXPECT_TRUE(s.resumed);
  EXPECT_FALSE(sut.stalled());
  EXPECT_FALSE(sut.on_sample(5.1, 105.2).resumed);
  EXPECT_EQ(sut.check(106.0), Event::kStalled);  // a second silence counts again
  EXPECT_EQ(sut.stalls(), 2u);
}

TEST(StreamWatchdog, NoStallBeforeTheFirstSample) {
  StreamWatchdog sut(0.5);
  EXPECT_EQ(sut.check(1000.0), Event::kNone);
  EXPECT_EQ(sut.stalls(), 0u);
}

TEST(StreamWatchdog, DuplicateAndBackwardsStampsAreClassifiedAndCounted) {
  StreamWatchdog sut(1.0);
  EXPECT_EQ(sut.on_sample(10.0, 0.0).stamp, Stamp::kNewer);
  EXPECT_EQ(sut.on_sample(10.0, 0.01).stamp, Stamp::kDuplicate);
  EXPECT_EQ(sut.on_sample(9.5, 0.02).stamp, Stamp::kBackwards);
  // The reference stays at the newest stamp: 9.9 is still backwards.
  EXPECT_EQ(sut.on_sample(9.9, 0.03).stamp, Stamp::kBackwards);
  EXPECT_EQ(sut.on_sample(10.1, 0.04).stamp, Stamp::kNewer);
  EXPECT_EQ(sut.duplicates(), 1u);
  EXPECT_EQ(sut.backwards(), 2u);
}

TEST(StreamWatchdog, DriverStuckOnOneSampleIsAStall) {
  StreamWatchdog sut(0.5);
  for (int k = 0; k < 20; ++k) sut.on_sample(1.0, 0.1 * k);
  EXPECT_EQ(sut.check(1.95), Event::kStalled);
  EXPECT_EQ(sut.duplicates(), 19u);
  EXPECT_FALSE(sut.on_sample(1.0, 2.0).resumed);  // still the same sample
  EXPECT_TRUE(sut.on_sample(2.0, 2.1).resumed);
}

TEST(StreamWatchdog, ZeroTimeoutNeverStalls) {
  StreamWatchdog sut(0.0);
  sut.on_sample(0.0, 0.0);
  EXPECT_EQ(sut.check(1e9), Event::kNone);
}

}  // namespace
}  // namespace swarmsight
