#include "swarmsight/estimation/drift_send_policy.hpp"

#include <limits>

#include <gtest/gtest.h>

namespace swarmsight::estimation {
namespace {

DriftSendPolicy::Entry entry(DroneId id, double x, double var) {
  DriftSendPolicy::Entry e;
  e.id = id;
  e.x = Eigen::Vector3d(x, 0.0, 0.0);
  e.P = Eigen::Matrix3d::Identity() * var;
  return e;
}

using Indices = std::vector<std::size_t>;

DriftSendParams partial() {
  DriftSendParams p;
  p.partial = true;
  return p;
}

TEST(DriftSendPolicy, ByDefaultAMessageGoesOutOnlyWithNewsAndThenListsEveryDrone) {
  DriftSendPolicy p(DriftSendParams{});
  std::vector<DriftSendPolicy::Entry> a{entry(0, 0.0, 0.01), entry(1, 1.0, 0.01), entry(2, 2.0, 0.01)};
  EXPECT_EQ(p.select(a, 0.0), (Indices{0, 1, 2}));
  EXPECT_TRUE(p.select(a, 0.1).empty());  // no news: no message
  a[2].x.x() += 0.05;
  EXPECT_EQ(p.select(a, 0.2), (Indices{0, 1, 2}));  // news of drone 2: a complete message
  a[1].x.x() += 0.006;                              // sent at 0.2 with the rest: not news now
  EXPECT_TRUE(p.select(a, 0.3).empty());
  EXPECT_EQ(p.listed(), 6u);
  EXPECT_EQ(p.skipped(), 6u);
}

TEST(DriftSendPolicy, FirstMessageListsEveryDroneThenOnlyNews) {
  DriftSendPolicy p(partial());  // 1 cm, 10 %, 1 s
  const std::vector<DriftSendPolicy::Entry> a{entry(0, 0.0, 0.01), entry(1, 1.0, 0.01), entry(2, 2.0, 0.01)};
  EXPECT_EQ(p.select(a, 0.0), (Indices{0, 1, 2}));
  EXPECT_EQ(p.select(a, 0.1), Indices{});  // nothing moved
  auto b = a;
  b[1].x.x() += 0.02;   // moved 2 cm: news
  b[2].x.x() += 0.005;  // 5 mm: not news
  b[0].P *= 1.25;       // σ grew by 11.8 %: news
  EXPECT_EQ(p.select(b, 0.2), (Indices{0, 1}));
  EXPECT_EQ(p.skipped(), 3u + 1u);
}

TEST(DriftSendPolicy, SmallChangesAccumulateAgainstWhatWasSent) {
  DriftSendPolicy p(partial());
  std::vector<DriftSendPolicy::Entry> a{entry(4, 0.0, 0.01)};
  EXPECT_EQ(p.select(a, 0.0).size(), 1u);
  a[0].x.x() = 0.006;
  EXPECT_TRUE(p.select(a, 0.1).empty());
  a[0].x.x() = 0.012;  // 6 mm each, 12 mm from what the correctors have
  EXPECT_EQ(p.select(a, 0.2).size(), 1u);
}

TEST(DriftSendPolicy, EveryDroneIsRefreshedAndResetListsAllAgain) {
  DriftSendParams params = partial();
  params.refresh_s = 1.0;
  DriftSendPolicy p(params);
  const std::vector<DriftSendPolicy::Entry> a{entry(0, 0.0, 0.01), entry(1, 1.0, 0.01)};
  p.select(a, 0.0);
  EXPECT_TRUE(p.select(a, 0.99).empty());
  EXPECT_EQ(p.select(a, 1.0), (Indices{0, 1}));
  EXPECT_TRUE(p.select(a, 1.5).empty());
  EXPECT_EQ(p.select(a, 0.5), (Indices{0, 1}));  // a clock that went back: send, do not go silent
  p.reset();
  EXPECT_EQ(p.select(a, 0.6), (Indices{0, 1}));
}

TEST(DriftSendPolicy, ZeroToleranceListsEveryDroneEveryTime) {
  DriftSendParams params;
  params.tolerance_m = 0.0;
  DriftSendPolicy p(params);
  const std::vector<DriftSendPolicy::Entry> a{entry(0, 0.0, 0.01), entry(1, 1.0, 0.01)};
  p.select(a, 0.0);
  // Unchanged values are within a zero tolerance (≤), so a plain "changed
  // beyond" test would send nothing: zero must mean "always", as documented.
  EXPECT_EQ(p.select(a, 0.1), (Indices{0, 1}));
}

TEST(DriftSendPolicy, NonFiniteDriftIsListedNotHidden) {
  DriftSendPolicy p(DriftSendParams{});
  std::vector<DriftSendPolicy::Entry> a{entry(0, 0.0, 0.01)};
  p.select(a, 0.0);
  a[0].x.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(p.select(a, 0.1).size(), 1u);
}

// The snapshot's bytes per second stay under the cap whatever its size: its
// period grows with the size (∝ n²), never below 1/rate.
TEST(SnapshotPacer, SmallSnapshotsGoAtTheRateLargeOnesWithinTheByteBudget) {
  SnapshotPacer small(1.0, 2000.0);
  EXPECT_TRUE(small.due(0.0)) << "the first one at once";
  small.sent(0.0, 1331);  // n = 4
  EXPECT_FALSE(small.due(0.45));
  EXPECT_TRUE(small.due(0.999)) << "a timer tick a little early still sends";
  EXPECT_TRUE(small.due(1.0));
  EXPECT_DOUBLE_EQ(small.interval_s(), 1.0);

  SnapshotPacer large(1.0, 2000.0);
  // n = 100: 3n(3n+1)/2 doubles of covariance and 14 numbers per drone.
  const std::size_t n = 100, bytes = 64 + 4 * n + 8 * (3 * n * (3 * n + 1) / 2 + 3 * n + n + 3 * n + 7 * n);
  large.sent(10.0, bytes);
  EXPECT_NEAR(large.interval_s(), static_cast<double>(bytes) / 2000.0, 1e-9);
  EXPECT_GT(large.interval_s(), 170.0);
  EXPECT_FALSE(large.due(10.0 + 100.0));
  EXPECT_TRUE(large.due(10.0 + large.interval_s()));
  // Over a long run the bytes per second are within the cap.
  double t = 10.0, sent_bytes = 0.0;
  for (double now = 10.0; now < 10.0 + 3600.0; now += 1.0)
    if (large.due(now)) {
      large.sent(now, bytes);
      sent_bytes += static_cast<double>(bytes);
      t = now;
    }
  EXPECT_LE(sent_bytes / 3600.0, 2000.0 * 1.05);
  EXPECT_GT(t, 10.0) << "it still sends";
}

TEST(SnapshotPacer, NoCapMeansTheRateAloneAndABackwardClockSends) {
  SnapshotPacer p(2.0, 0.0);
  p.sent(5.0, 1000000);
  EXPECT_DOUBLE_EQ(p.interval_s(), 0.5);
  EXPECT_TRUE(p.due(5.5));
  EXPECT_TRUE(p.due(5.499));
  EXPECT_TRUE(p.due(1.0)) << "a clock that went back: send, do not go silent";
}

}  // namespace
}  // namespace swarmsight::estimation
