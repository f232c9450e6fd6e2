#pragma once
// Child processes of a launcher (`swarmsight swarm`, `swarmsight launch`):
// started with posix_spawn, each in its own process group, stopped with SIGTERM
// and, after a grace period, SIGKILL. Only processes this object started are
// ever signalled (by PID).
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace swarmsight::runtime {

class ProcessGroup {
 public:
  struct Child {
    std::string name;
    pid_t pid = -1;
    bool running = false;
    int exit_code = -1;   ///< valid when !running and !signaled
    int term_signal = 0;  ///< signal that ended it (0 = exited)
    std::string log_path; ///< stdout+stderr go here ("" = inherit)
  };

  ProcessGroup() = default;
  ~ProcessGroup();  ///< stops every child still running
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  /// Starts argv[0] with args (PATH not searched: give a path) and extra env
  /// entries "K=V". Output to `log_path` if not empty. Throws std::runtime_error.
  size_t spawn(const std::string& name, const std::vector<std::string>& argv,
               const std::vector<std::string>& extra_env = {}, const std::string& log_path = "");

  /// Reaps children that exited; returns the indices that ended in this call.
  std::vector<size_t> poll();
  /// Waits until every child has ended or the deadline passes; true if all ended.
  bool wait_all(std::chrono::steady_clock::duration timeout);
  /// SIGTERM to every running child, SIGKILL to those still running after `grace`.
  void stop_all(std::chrono::steady_clock::duration grace = std::chrono::seconds(3));
  void signal(size_t index, int sig);

  const std::vector<Child>& children() const { return children_; }
  size_t running_count() const;

 private:
  std::vector<Child> children_;
};

/// How long a launcher waits after SIGTERM before it SIGKILLs the containers
/// of a run of `containers` processes: 3 s plus 0.25 s per container. Every
/// participant that leaves makes every other one drop its endpoints, so
/// stopping n containers at once costs ~n² on one shared host (48 on 2 cores
/// did not stop within 3 s: the run was reported failed and its containers
/// wrote no summaries).
std::chrono::steady_clock::duration stop_grace(int containers);

/// Human-readable end of a child: "exit 0", "exit 3", "killed by SIGKILL".
std::string describe_end(const ProcessGroup::Child& c);

/// Resident memory of process `pid` [MiB]: the `field` of /proc/<pid>/status
/// ("VmRSS:" all resident pages, "RssAnon:" heap and pools only, without the
/// shared libraries' file pages); 0 if the process is gone or the field is
/// missing. Load tests and benchmarks watch it for growth.
double resident_mib(pid_t pid, const char* field = "VmRSS:");

/// Removes Fast DDS shared-memory files (/dev/shm/fastrtps_*, fast_datasharing_*) whose owning
/// processes are gone. Returns the number removed. Used by launchers and tests
/// after their children ended.
int clean_stale_shm();

/// For a process started by a ProcessGroup (env SWARMSIGHT_PARENT_PID, set by
/// spawn): asks the kernel for SIGTERM when the launcher dies, so a SIGKILLed
/// `swarmsight launch`/`swarm` never leaves containers behind. Returns false if
/// the launcher is already gone (the caller should exit). No-op (true) otherwise.
bool stop_with_parent();

}  // namespace swarmsight::runtime
