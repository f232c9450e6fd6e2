#include "swarmsight/common/status.hpp"

#include <gtest/gtest.h>

namespace fake_lib {
// Fakes of two libraries' outcome enums: one with a single success, one with two.
enum class LookupOutcome { kOk, kTooOld, kTooNew };
inline const char* to_string(LookupOutcome o) {
  switch (o) {
    case LookupOutcome::kOk:
      return "ok";
    case LookupOutcome::kTooOld:
      return "too_old";
    case LookupOutcome::kTooNew:
      return "too_new";
  }
  return "?";
}
enum class InsertOutcome { kOk, kReplaced, kInvalid };
inline const char* to_string(InsertOutcome o) {
  switch (o) {
    case InsertOutcome::kOk:
      return "ok";
    case InsertOutcome::kReplaced:
      return "replaced";
    case InsertOutcome::kInvalid:
      return "invalid";
  }
  return "?";
}
inline bool succeeded(InsertOutcome o) { return o == InsertOutcome::kOk || o == InsertOutcome::kReplaced; }
}  // namespace fake_lib

namespace swarmsight::common {
namespace {

TEST(Status, DefaultIsOkWithNoReason) {
  const Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_TRUE(static_cast<bool>(s));
  EXPECT_STREQ(s.reason(), "");
  EXPECT_EQ(s.message(), "ok");
}

TEST(Status, FromAnOutcomeEnumTakesItsNameAsTheReason) {
  const Status ok = fake_lib::LookupOutcome::kOk;
  EXPECT_TRUE(ok.ok());
  const Status old(fake_lib::LookupOutcome::kTooOld, "t = 1.0 s, oldest 2.0 s");
  EXPECT_FALSE(old.ok());
  EXPECT_STREQ(old.reason(), "too_old");
  EXPECT_EQ(old.message(), "too_old: t = 1.0 s, oldest 2.0 s");
  EXPECT_EQ(old, Status::error("too_old"));  // equality ignores the detail
  EXPECT_NE(old, Status(fake_lib::LookupOutcome::kTooNew));
}

TEST(Status, AnEnumWithTwoSuccessesUsesItsOwnSucceeded) {
  EXPECT_TRUE(Status(fake_lib::InsertOutcome::kOk).ok());
  EXPECT_TRUE(Status(fake_lib::InsertOutcome::kReplaced).ok());  // the overload, not == kOk
  EXPECT_STREQ(Status(fake_lib::InsertOutcome::kInvalid).reason(), "invalid");
}

TEST(Status, ErrorAndContext) {
  const Status e = Status::error("stale_state", "t = 3.2 s").with_context("drone 2");
  EXPECT_FALSE(e.ok());
  EXPECT_STREQ(e.reason(), "stale_state");
  EXPECT_EQ(e.message(), "stale_state: drone 2: t = 3.2 s");
  EXPECT_STREQ(Status::error("").reason(), "error");  // never an empty reason for a failure
  EXPECT_EQ(Status().with_context("ignored").message(), "ok");
}

}  // namespace
}  // namespace swarmsight::common
