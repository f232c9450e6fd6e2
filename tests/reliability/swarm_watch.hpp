#pragma once
// What the soak and hostile-peer tests watch while a launched swarm flies
// (docs/reliability.md, "Soak" and "Hostile peer"): every container's
// resident memory and CPU time from /proc (the containers run on this
// machine; the PIDs come from the launcher's pids.txt) and every component's
// drop counters from its newest status on /swarm/status, sampled at a fixed
// wall period into a table that is written as CSV and plotted with gnuplot.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <sys/types.h>

#include "swarmsight/msgs.hpp"
#include "test_support.hpp"

namespace swarmsight::testing {

/// One process's resources, read from /proc/<pid>/status and /proc/<pid>/stat.
struct ProcSample {
  double rss_mib = 0.0;  ///< [MiB] VmRSS
  double cpu_s = 0.0;    ///< [s] utime + stime
};
/// nullopt if the process is gone.
std::optional<ProcSample> read_proc(pid_t pid);

/// The launcher's pids.txt ("<mode> <name> <pid>" per line): name -> pid.
std::map<std::string, pid_t> read_launch_pids(const std::string& out_dir);

/// A least-squares line's slope and the slope's standard error (from the
/// residuals; 0 with fewer than 3 points).
struct SlopeFit {
  double slope = 0.0;
  double se = 0.0;
};
/// The least-squares slope of y over x (0 with fewer than 2 points).
SlopeFit ls_slope(const std::vector<double>& x, const std::vector<double>& y);

/// The newest ComponentStatus of every (drone id, component), from a probe.
class StatusBoard {
 public:
  explicit StatusBoard(TestParticipant& tp);
  ~StatusBoard();
  /// Which process a status belongs to: "sim" for the simulator's
  /// components, "drone_<id>" for the others ("" for the container lines,
  /// which are ambiguous between the sim and drone_0).
  static std::string process_of(const swarmsight_msgs::msg::ComponentStatus& s);
  /// process -> "component/drop.reason" -> count (the newest status of each component).
  std::map<std::string, std::map<std::string, uint64_t>> drops() const;
  /// Counter `name` of the newest status of drone `id`'s `component` (nullopt: not seen).
  std::optional<uint64_t> counter(uint32_t id, const std::string& component, const std::string& name) const;
  /// Every component's newest status (for failure messages).
  std::string describe() const;
  std::vector<swarmsight_msgs::msg::ComponentStatus> newest() const;

 private:
  class Reader;
  std::unique_ptr<Reader> reader_;
};

struct WatchRow {
  double t_s = 0.0;  ///< [s] wall time since the watch started
  std::string process;
  double rss_mib = 0.0;
  double cpu_s = 0.0;
  uint64_t drops = 0;  ///< sum of the process's drop counters
};

/// Samples every process of a launch each `period` into rows.
class SwarmWatch {
 public:
  SwarmWatch(TestParticipant& tp, std::string out_dir);
  /// One sample of every process now (call at the sample period).
  void sample();
  const std::vector<WatchRow>& rows() const { return rows_; }
  const StatusBoard& board() const { return board_; }
  /// Rows of one process, in time order.
  std::vector<WatchRow> of(const std::string& process) const;
  std::vector<std::string> processes() const;
  /// RSS slope of `process` after `warmup_s` and its standard error [MiB per
  /// 10 min] (nullopt: < 3 samples).
  std::optional<SlopeFit> rss_slope_mib_per_10min(const std::string& process, double warmup_s) const;
  /// "component/drop.reason" (summed over processes) -> growth between the
  /// first sample at or after `t_s` and the last sample.
  std::map<std::string, uint64_t> drops_after(double t_s) const { return drops_between(t_s, 1e300); }
  /// The same between the first sample at or after `t0_s` and the last one at or before `t1_s`.
  std::map<std::string, uint64_t> drops_between(double t0_s, double t1_s) const;
  /// Writes <dir>/<name>.csv and, when gnuplot is installed, <dir>/<name>_{rss,cpu,drops}.svg.
  /// Returns the files written.
  std::vector<std::string> write(const std::string& dir, const std::string& name) const;

 private:
  std::string out_dir_;
  StatusBoard board_;
  std::map<std::string, pid_t> pids_;
  std::vector<WatchRow> rows_;
  std::vector<std::pair<double, std::map<std::string, uint64_t>>> drop_samples_;  ///< (t, reason totals)
  double t0_ = 0.0;
};

}  // namespace swarmsight::testing
