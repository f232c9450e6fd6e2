#include "swarmsight/execution/task_issuer.hpp"

#include <string>

#include <gtest/gtest.h>

namespace swarmsight::execution {
namespace {

TEST(TaskIssuer, WithoutAnElectionInTheContainerEveryIssuerIsAccepted) {
  EXPECT_EQ(judge_task_issuer(std::nullopt, 5, 1), IssuerVerdict::kAccepted);
  EXPECT_EQ(judge_task_issuer(std::nullopt, 0, uint64_t{1} << 63), IssuerVerdict::kAccepted);
}

TEST(TaskIssuer, TheElectedLeaderOfTheFollowedTermIsAccepted) {
  const ElectedView sut{0u, 3};
  EXPECT_EQ(judge_task_issuer(sut, 0, 3), IssuerVerdict::kAccepted);
}

TEST(TaskIssuer, AnInsiderPosingAsAnotherLeaderIsRefusedWhateverItsTerm) {
  // The hostile-peer test's insider: drone 5, term 1 (the honest term) or 2^63.
  const ElectedView sut{0u, 1};
  EXPECT_EQ(judge_task_issuer(sut, 5, 1), IssuerVerdict::kNotElectedLeader);
  EXPECT_EQ(judge_task_issuer(sut, 5, uint64_t{1} << 63), IssuerVerdict::kNotElectedLeader);
  EXPECT_STREQ(drop_reason(IssuerVerdict::kNotElectedLeader), "task_not_from_elected_leader");
}

TEST(TaskIssuer, TheElectedLeadersIdWithAnotherTermIsRefused) {
  const ElectedView sut{2u, 4};
  EXPECT_EQ(judge_task_issuer(sut, 2, 3), IssuerVerdict::kTermMismatch);  // planned before this election
  EXPECT_EQ(judge_task_issuer(sut, 2, 5), IssuerVerdict::kTermMismatch);  // a term the election has not accepted
  EXPECT_EQ(judge_task_issuer(sut, 2, uint64_t{1} << 63), IssuerVerdict::kTermMismatch);
  EXPECT_STREQ(drop_reason(IssuerVerdict::kTermMismatch), "task_term_mismatch");
}

TEST(TaskIssuer, NoTaskIsTakenWhileTheElectionFollowsNoLeader) {
  const ElectedView sut{std::nullopt, 2};
  EXPECT_EQ(judge_task_issuer(sut, 0, 2), IssuerVerdict::kNoElectedLeader);
  EXPECT_STREQ(drop_reason(IssuerVerdict::kNoElectedLeader), "task_no_elected_leader");
}

TEST(TaskIssuer, OnlyAnAcceptedTaskHasNoDropReason) {
  EXPECT_STREQ(drop_reason(IssuerVerdict::kAccepted), "");
  for (auto v : {IssuerVerdict::kNoElectedLeader, IssuerVerdict::kNotElectedLeader, IssuerVerdict::kTermMismatch})
    EXPECT_FALSE(std::string(drop_reason(v)).empty());
}

}  // namespace
}  // namespace swarmsight::execution
