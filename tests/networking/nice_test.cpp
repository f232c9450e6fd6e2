// `swarmsight container --nice N` (issue 18, swarm100 on one host): the
// niceness is raised before the first thread starts, so every thread the
// container runs (Fast DDS's receive, event and discovery threads, each
// component's executor) has it, not only the main thread. `launch
// --drone-nice` passes it to the drone containers so that 100 of them on
// 2 cores leave the simulator (the world) its share of the CPU.
#include <cerrno>
#include <filesystem>

#include <gtest/gtest.h>
#include <sys/resource.h>

#include "container_test.hpp"

namespace swarmsight::testing::net {
namespace {

using namespace std::chrono_literals;

// Field 19 of /proc/<pid>/task/<tid>/stat; -100 if it cannot be read.
int thread_nice(const std::filesystem::path& stat) {
  const std::vector<std::string> f = proc_stat_fields(stat.string());
  return f.size() > 16 ? std::stoi(f[16]) : -100;
}

class ContainerNice : public ContainerTest {};

TEST_F(ContainerNice, EveryThreadOfTheContainerRunsAtTheRaisedNiceness) {
  errno = 0;
  const int own = getpriority(PRIO_PROCESS, 0);
  ASSERT_EQ(errno, 0);
  const int expected = std::min(19, own + 7);
  const std::string cfg = write_config("drone.yaml",
                                       "container: {status_period_s: 0.2, ros_discovery_info: false}\n"
                                       "components:\n"
                                       "  - component: state_publisher\n"
                                       "    params: {source: hover, rate_hz: 20}\n"
                                       "  - component: swarm_monitor\n");
  const size_t k =
      group_.spawn("drone_1", {swarmsight_binary(), "container", "--drone-id", "1", "--config", cfg, "--nice", "7"}, {},
                   dir_ + "/drone_1.log");
  const pid_t pid = group_.children()[k].pid;
  ASSERT_TRUE(wait_until([&] { return log_of(1).find("running 2 component(s)") != std::string::npos; }, 20s))
      << log_of(1);
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  std::vector<int> nices;
  for (const auto& t : std::filesystem::directory_iterator(tasks)) nices.push_back(thread_nice(t.path() / "stat"));
  // A started participant and two executors: well over 3 threads.
  ASSERT_GT(nices.size(), 3u);
  for (size_t i = 0; i < nices.size(); ++i) EXPECT_EQ(nices[i], expected) << "thread " << i << " of " << nices.size();
}

TEST_F(ContainerNice, ANicenessOutsideZeroToNineteenIsAConfigError) {
  const std::string cfg = write_config("drone.yaml", "components:\n  - component: swarm_monitor\n");
  for (const char* bad : {"-1", "20", "x"}) {
    const size_t k = group_.spawn(std::string("bad_") + bad,
                                  {swarmsight_binary(), "container", "--drone-id", "1", "--config", cfg, "--nice", bad},
                                  {}, dir_ + "/bad.log");
    ASSERT_TRUE(group_.wait_all(10s));
    group_.poll();
    EXPECT_EQ(group_.children()[k].exit_code, 2) << bad << ": " << read_file(dir_ + "/bad.log");
  }
}

}  // namespace
}  // namespace swarmsight::testing::net
