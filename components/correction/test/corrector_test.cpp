#include "swarmsight/correction/corrector.hpp"

#include <gtest/gtest.h>

namespace swarmsight::correction {
namespace {

DriftSample sample(uint64_t term, uint64_t seq, double dx) {
  DriftSample s;
  s.leader_term = term;
  s.seq = seq;
  s.drift = {dx, 0.0, 0.0};
  s.covariance = Eigen::Matrix3d::Identity() * 0.01;
  return s;
}

TEST(Corrector, PassesVioThroughBeforeTheFirstEstimate) {
  Corrector sut;
  EXPECT_TRUE(sut.correct({1, 2, 3}).isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(Corrector, SubtractsTheDrift) {
  Corrector sut;
  ASSERT_EQ(sut.offer(sample(1, 1, 0.5)), DriftVerdict::kOk);
  EXPECT_TRUE(sut.correct({1, 2, 3}).isApprox(Eigen::Vector3d(0.5, 2, 3)));
  EXPECT_NEAR(sut.corrected_covariance(Eigen::Matrix3d::Identity() * 0.02)(0, 0), 0.03, 1e-15);
}

TEST(Corrector, IgnoresAnOlderTermAndAnOlderSeq) {
  Corrector sut;
  sut.offer(sample(2, 10, 0.5));
  EXPECT_EQ(sut.offer(sample(1, 99, 9.0)), DriftVerdict::kOlderTerm);
  EXPECT_EQ(sut.offer(sample(2, 9, 9.0)), DriftVerdict::kOlderSeq);
  EXPECT_EQ(sut.offer(sample(3, 1, 0.7)), DriftVerdict::kOk);  // new leader restarts seq
  EXPECT_DOUBLE_EQ(sut.current()->drift.x(), 0.7);
}

// docs/security.md, "A forged leader term": a drift estimate with term 2^63
// would make every honest estimate older_term for ever; it is refused.
TEST(Corrector, RefusesAForgedHighTermAndKeepsTakingTheHonestLeadersEstimates) {
  Corrector sut;
  ASSERT_EQ(sut.offer(sample(1, 1, 0.5), 1.0), DriftVerdict::kOk);
  EXPECT_EQ(sut.offer(sample(uint64_t{1} << 63, 1, 1000.0), 1.1), DriftVerdict::kTermJump);
  EXPECT_EQ(sut.offer(sample(1, 2, 0.6), 1.2), DriftVerdict::kOk);
  EXPECT_DOUBLE_EQ(sut.current()->drift.x(), 0.6);
  // A failover 30 s later (term 2) and even ten of them are within the bound.
  EXPECT_EQ(sut.offer(sample(12, 1, 0.7), 31.0), DriftVerdict::kOk);
}

TEST(Corrector, RejectsNanAndNonSymmetricCovariance) {
  Corrector sut;
  auto s = sample(1, 1, NAN);
  EXPECT_EQ(sut.offer(s), DriftVerdict::kInvalid);
  s = sample(1, 1, 0.1);
  s.covariance(0, 1) = 0.5;
  EXPECT_EQ(sut.offer(s), DriftVerdict::kInvalid);
  s = sample(1, 1, 0.1);
  s.covariance(2, 2) = -1.0;
  EXPECT_EQ(sut.offer(s), DriftVerdict::kInvalid);
  EXPECT_FALSE(sut.has_drift());
}

}  // namespace
}  // namespace swarmsight::correction
