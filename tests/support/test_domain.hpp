#pragma once
// DDS domains for test processes that run at the same time on one host
// (ctest -j, and several checkouts' suites at once). A domain is taken by an
// exclusive flock(2) on <lock_dir>/swarmsight-domain-<d>.lock, tried in turn,
// and held for the life of the process: the descriptor is never closed and
// is inherited by the processes the test starts (containers, launchers), so
// the domain stays taken while any of them still runs. The kernel drops the
// lock when the last of them exits, also on a crash or SIGKILL, so a stale
// lock file never blocks a domain. See docs/networking.md ("Test domains").
//
// The former rule, 20 + pid mod 200, gave two test processes whose pids agree
// mod 200 the same domain: one suite heard another's containers
// (docs/reliability.md, "Soak").
#include <optional>
#include <string>

namespace swarmsight::testing {

/// Domains [kTestDomainFirst, kTestDomainFirst + kTestDomainCount) are the tests'.
/// 20..219: clear of 0 (ROS 2's default, and the default of every config) and
/// low enough that a domain's well-known ports hold the 120 participants of the
/// largest test (host_participant_capacity: at most domain 232 with the
/// default port mapping, and only 63 ids there).
inline constexpr int kTestDomainFirst = 20;
inline constexpr int kTestDomainCount = 200;

/// Takes the first free domain of [first, first + count), trying from
/// first + start % count upwards (wrapping), and keeps its lock for the life
/// of the process. nullopt when every one is taken.
std::optional<int> lock_free_domain(int first, int count, int start, const std::string& lock_dir = "/tmp");

/// The lock file of domain `d` in `lock_dir`.
std::string domain_lock_path(int d, const std::string& lock_dir = "/tmp");

}  // namespace swarmsight::testing
