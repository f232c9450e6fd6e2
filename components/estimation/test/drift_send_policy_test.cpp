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

}  // namespace
}  // namespace swarmsight::estimation
