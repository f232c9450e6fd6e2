// The test processes' DDS domain allocation (tests/support/test_domain.hpp):
// a domain locked by one process is never handed to another while it lives,
// and is free again once it has exited.
#include "test_domain.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <set>

#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>

#include "test_support.hpp"

namespace swarmsight::testing {
namespace {

/// Whether another open file description can lock `path` now (probed in a
/// forked child, i.e. another process, which then exits).
bool lockable_by_another_process(const std::string& path) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(path.c_str(), O_RDONLY);
    _exit(fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0 ? 0 : 1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

std::string fresh_dir(const std::string& tag) { return temp_dir("test_domain_" + tag); }

TEST(TestDomain, EveryCallerGetsADomainNoOtherHoldsUntilTheRangeIsUsedUp) {
  const std::string dir = fresh_dir("range");
  // Each call is a new open file description, exactly as another process's
  // would be: flock refuses it the domains already held.
  std::set<int> got;
  for (int k = 0; k < 3; ++k) {
    const auto d = lock_free_domain(40, 3, 7, dir);
    ASSERT_TRUE(d.has_value()) << k;
    EXPECT_GE(*d, 40);
    EXPECT_LT(*d, 43);
    got.insert(*d);
  }
  EXPECT_EQ(got.size(), 3u);
  EXPECT_FALSE(lock_free_domain(40, 3, 0, dir).has_value()) << "all three are held";
}

TEST(TestDomain, TheSearchStartsAtTheGivenOffsetAndWraps) {
  const std::string dir = fresh_dir("wrap");
  EXPECT_EQ(lock_free_domain(100, 5, 3, dir), 103);
  EXPECT_EQ(lock_free_domain(100, 5, 3, dir), 104);
  EXPECT_EQ(lock_free_domain(100, 5, 3, dir), 100);  // wrapped
  EXPECT_EQ(lock_free_domain(100, 5, 8, dir), 101);  // 8 mod 5 = 3, taken: next free
}

TEST(TestDomain, AHeldDomainIsLockedForOtherProcessesAndFreedWhenItsHolderExits) {
  const std::string dir = fresh_dir("process");
  // A child process takes the only domain and holds it until told to exit.
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  int release[2];
  ASSERT_EQ(pipe(release), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    const auto d = lock_free_domain(60, 1, 0, dir);
    const char c = d ? 'y' : 'n';
    (void)!write(ready[1], &c, 1);
    char x;
    (void)!read(release[0], &x, 1);  // hold until the parent has probed
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  ASSERT_EQ(c, 'y');
  const std::string path = domain_lock_path(60, dir);
  EXPECT_FALSE(lockable_by_another_process(path)) << "held by the child";
  EXPECT_FALSE(lock_free_domain(60, 1, 0, dir).has_value());
  (void)!write(release[1], "x", 1);
  int status = 0;
  waitpid(pid, &status, 0);
  // The kernel dropped the child's lock at its exit: no stale lock file blocks the domain.
  EXPECT_TRUE(lockable_by_another_process(path));
  EXPECT_EQ(lock_free_domain(60, 1, 0, dir), 60);
}

TEST(TestDomain, UniqueDomainIsLockedInTmpAndExported) {
  const int d = unique_domain();
  EXPECT_GE(d, kTestDomainFirst);
  EXPECT_LT(d, kTestDomainFirst + kTestDomainCount);
  EXPECT_EQ(unique_domain(), d) << "one domain for the life of the process";
  EXPECT_STREQ(std::getenv("SWARMSIGHT_DOMAIN_ID"), std::to_string(d).c_str());
  EXPECT_FALSE(lockable_by_another_process(domain_lock_path(d))) << domain_lock_path(d);
}

}  // namespace
}  // namespace swarmsight::testing
