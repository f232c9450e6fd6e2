#include "swarmsight/correction/corrector.hpp"

#include <gtest/gtest.h>

namespace swarmsight::correction {
namespace {

DriftSample sample(uint64_t term, uint64_t seq, double dx, uint32_t leader = 0) {
  DriftSample s;
  s.leader_id = leader;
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

// The soak test's start-up: drone_2 did not see drone_0 yet and led term 1
// (this drone followed it and took seq 1..40); then both followed drone_0,
// which had elected itself in term 1 too. drone_0's estimates were refused as
// older_seq until its seq passed 40.
TEST(Corrector, TakesTheFollowedLeaderOfTheSameTermWhateverItsSeq) {
  Corrector sut;
  ASSERT_EQ(sut.offer(sample(1, 40, 0.5, /*leader=*/2), 0.0, 2u), DriftVerdict::kOk);
  EXPECT_EQ(sut.offer(sample(1, 1, 0.7, 0), 0.1, 0u), DriftVerdict::kOk);
  EXPECT_DOUBLE_EQ(sut.current()->drift.x(), 0.7);
  EXPECT_EQ(sut.offer(sample(1, 2, 0.8, 0), 0.2, 0u), DriftVerdict::kOk);
  EXPECT_EQ(sut.offer(sample(1, 2, 0.9, 0), 0.3, 0u), DriftVerdict::kOlderSeq) << "a repeat of drone_0's seq 2";
  // drone_2's late estimate of that term does not undo drone_0's.
  EXPECT_EQ(sut.offer(sample(1, 41, 9.0, 2), 0.4, 0u), DriftVerdict::kLosingLeader);
  // A partition that outlived drone_0: the election follows drone_2, still in term 1.
  EXPECT_EQ(sut.offer(sample(1, 50, 0.6, 2), 5.0, 2u), DriftVerdict::kOk);
  EXPECT_DOUBLE_EQ(sut.current()->drift.x(), 0.6);
}

// Without an election to ask (a corrector alone), the lower id wins a term,
// as the election's rule 3.
TEST(Corrector, WithoutAnElectionTheLowerIdWinsATerm) {
  Corrector sut;
  ASSERT_EQ(sut.offer(sample(1, 40, 0.5, 2)), DriftVerdict::kOk);
  EXPECT_EQ(sut.offer(sample(1, 1, 0.7, 0)), DriftVerdict::kOk);
  EXPECT_EQ(sut.offer(sample(1, 41, 9.0, 2)), DriftVerdict::kLosingLeader);
  EXPECT_EQ(sut.offer(sample(2, 1, 0.8, 2)), DriftVerdict::kOk) << "a higher term wins whoever sends it";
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
