#include "swarmsight/sim/task_ledger.hpp"

#include <gtest/gtest.h>

namespace swarmsight::sim {
namespace {

namespace ts = task_status;

TEST(TaskLedger, CountsEachTaskOncePerTermAndId) {
  TaskLedger sut;
  sut.on_task(0, 1, 10);
  sut.on_task(0, 1, 10);  // a retransmission
  sut.on_task(0, 2, 10);  // the same id from a new leader is another task
  EXPECT_EQ(sut.counts().sent, 2);
}

// Task ids are each planner's own counter: two leaders of one term (a
// start-up before discovery completed) send the same ids, and a new term's
// statuses reuse the old term's ids. Each is its own task.
TEST(TaskLedger, TasksOfTwoLeadersOfOneTermAndOfTwoTermsAreDistinct) {
  TaskLedger sut;
  sut.on_task(2, 1, 1);
  sut.on_task(0, 1, 1);
  sut.on_task(0, 2, 1);
  EXPECT_EQ(sut.counts().sent, 3);
  EXPECT_EQ(sut.on_status(2, 1, 1, ts::kAccepted, 0), TaskLedger::Result::kOk);
  EXPECT_EQ(sut.on_status(0, 1, 1, ts::kAccepted, 0), TaskLedger::Result::kOk);
  EXPECT_EQ(sut.on_status(0, 2, 1, ts::kAccepted, 0), TaskLedger::Result::kOk);
  EXPECT_EQ(sut.on_status(0, 2, 1, ts::kAccepted, 0), TaskLedger::Result::kDuplicate);
  EXPECT_EQ(sut.counts().accepted, 3);
  EXPECT_EQ(sut.on_status(2, 1, 1, ts::kDone, 0), TaskLedger::Result::kOk);
  EXPECT_EQ(sut.closure()["sent_without_final_status"], 2) << "drone_0's two tasks have no final status yet";
}

TEST(TaskLedger, CountsOutcomesAndRejectionReasonsOnce) {
  TaskLedger sut;
  sut.on_task(0, 1, 1);
  sut.on_task(0, 1, 2);
  sut.on_task(0, 1, 3);
  EXPECT_EQ(sut.on_status(0, 1, 1, ts::kAccepted, 0), TaskLedger::Result::kOk);
  EXPECT_EQ(sut.on_status(0, 1, 1, ts::kAccepted, 0), TaskLedger::Result::kDuplicate);
  EXPECT_EQ(sut.on_status(0, 1, 1, ts::kDone, 0), TaskLedger::Result::kOk);
  EXPECT_EQ(sut.on_status(0, 1, 2, ts::kRejected, ts::kReasonSafety), TaskLedger::Result::kOk);
  EXPECT_EQ(sut.on_status(0, 1, 3, ts::kRejected, 5), TaskLedger::Result::kOk);
  EXPECT_EQ(sut.on_status(0, 1, 3, 99, 0), TaskLedger::Result::kBadStatus);
  EXPECT_EQ(sut.counts().accepted, 1);
  EXPECT_EQ(sut.counts().completed, 1);
  EXPECT_EQ(sut.counts().rejected_safety, 1);
  EXPECT_EQ(sut.counts().rejected_visibility, 0);
  EXPECT_EQ(sut.rejected_by_reason().at(ts::kReasonSafety), 1);
  EXPECT_EQ(sut.rejected_by_reason().at(5), 1);
  EXPECT_EQ(sut.closure()["sent_without_final_status"], 0);
}

TEST(TaskLedger, ATaskWithoutFinalStatusIsUnresolvedUnlessItsPlannerTimedItOutOrHoldsIt) {
  TaskLedger sut;
  sut.on_task(0, 1, 1);
  sut.on_task(0, 1, 2);
  sut.on_task(0, 1, 3);
  sut.on_status(0, 1, 1, ts::kAccepted, 0);  // accepted, never finished
  EXPECT_EQ(sut.closure()["sent_without_final_status"], 3);
  EXPECT_EQ(sut.closure()["unresolved"], 3);
  sut.on_planner_status(0, true, /*no_ack=*/1, /*no_result=*/0, /*active=*/1);
  EXPECT_EQ(sut.closure()["planner_timeouts"], 1);
  EXPECT_EQ(sut.closure()["planner_active_at_end"], 1);
  EXPECT_EQ(sut.closure()["unresolved"], 1);
  // Best effort: an older, smaller timeout count does not lower what was seen.
  sut.on_planner_status(0, true, 0, 0, 1);
  EXPECT_EQ(sut.closure()["planner_timeouts"], 1);
  // A planner that is no longer active holds nothing.
  sut.on_planner_status(0, false, 1, 0, 1);
  EXPECT_EQ(sut.closure()["planner_active_at_end"], 0);
  EXPECT_EQ(sut.closure()["unresolved"], 2);
}

}  // namespace
}  // namespace swarmsight::sim
