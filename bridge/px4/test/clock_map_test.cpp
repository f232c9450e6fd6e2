#include "swarmsight/px4/clock_map.hpp"

#include <random>

#include <gtest/gtest.h>

namespace swarmsight::px4 {
namespace {

TEST(Px4ClockMap, SmallestDelayGivesTheOffset) {
  ClockMap m;
  EXPECT_FALSE(m.valid());
  // PX4 booted 100 s before our t = 1000 s; delays 2..5 ms, the smallest 1 ms.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> delay(0.002, 0.005);
  for (int k = 0; k < 200; ++k) {
    const double t_px4 = 100.0 + 0.02 * k;
    const double d = k == 50 ? 0.001 : delay(rng);
    EXPECT_FALSE(m.observe(static_cast<std::uint64_t>(t_px4 * 1e6), 900.0 + t_px4 + d));
  }
  ASSERT_TRUE(m.valid());
  EXPECT_NEAR(m.offset(), 900.001, 1e-9);
  EXPECT_NEAR(m.to_ours(101'000'000), 1001.001, 1e-9);
  EXPECT_EQ(m.to_px4(1001.001), 101'000'000u);
}

TEST(Px4ClockMap, OldMinimumLeavesTheWindow) {
  ClockMapParams p;
  p.window_s = 1.0;
  ClockMap m(p);
  m.observe(1'000'000, 11.0001);  // a 0.1 ms outlier-fast sample at t = 11
  for (int k = 1; k <= 100; ++k) m.observe(1'000'000 + k * 20'000, 11.0 + 0.02 * k + 0.002);
  EXPECT_NEAR(m.offset(), 10.002, 1e-9);  // 2 s later the 0.1 ms sample is out of the window
}

TEST(Px4ClockMap, PX4RebootRestartsTheMapAndIsReported) {
  ClockMap m;
  for (int k = 0; k < 10; ++k) m.observe(500'000'000 + k * 10'000, 1000.0 + 0.01 * k + 0.001);
  EXPECT_NEAR(m.offset(), 500.001, 1e-9);
  EXPECT_TRUE(m.observe(2'000'000, 1000.2));  // rebooted: 2 s since boot
  EXPECT_NEAR(m.offset(), 998.2, 1e-9);
  EXPECT_FALSE(m.observe(2'010'000, 1000.2101));
}

TEST(Px4ClockMap, SyncedStampsAreOurClock) {
  ClockMapParams p;
  p.measure = false;
  ClockMap m(p);
  EXPECT_TRUE(m.valid());
  EXPECT_FALSE(m.observe(12'500'000, 99.0));
  EXPECT_DOUBLE_EQ(m.to_ours(12'500'000), 12.5);
  EXPECT_EQ(m.to_px4(12.5), 12'500'000u);
}

}  // namespace
}  // namespace swarmsight::px4
