#pragma once
// An opt-in CSV trace of message times for latency measurements across
// processes (scripts/scale_study.py joins the drift_estimator's and every
// localization_corrector's traces: detection -> drift at every drone).
//
// Times are system time [s] (std::chrono::system_clock), the clock of Fast
// DDS's source timestamps, so lines written by different processes on one
// host compare directly. Off (no file, no cost but one branch) when the path
// is empty. `{id}` in the path is replaced by the drone id, so one container
// config serves every drone. Not thread-safe: one component's callbacks, which
// run one at a time, write it.
#include <chrono>
#include <cstdint>
#include <fstream>
#include <string>

#include "swarmsight/common/params.hpp"

namespace swarmsight::common {

class LatencyTrace {
 public:
  LatencyTrace() = default;
  /// Opens `path_template` with `{id}` -> `drone_id` and writes the `header`
  /// line (prefixed with "# "). Throws params::ParamError naming `param` if
  /// the file cannot be created.
  LatencyTrace(const std::string& path_template, std::uint32_t drone_id, const std::string& param,
               const std::string& header) {
    if (path_template.empty()) return;
    std::string path = path_template;
    for (auto p = path.find("{id}"); p != std::string::npos; p = path.find("{id}"))
      path.replace(p, 4, std::to_string(drone_id));
    out_.open(path, std::ios::trunc);
    if (!out_) throw params::ParamError("parameter '" + param + "' = " + path + ": cannot create the file");
    out_ << "# " << header << '\n';
  }

  bool on() const { return out_.is_open(); }

  /// [s] system time now (what a line's wall times are).
  static double wall_now() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  }

  /// One CSV line (the caller formats it, without the newline), flushed at
  /// once: a process that is killed keeps what it wrote (one write per line;
  /// the traced messages come at most some hundred per second).
  void line(const std::string& csv) {
    if (on()) out_ << csv << std::endl;
  }

 private:
  std::ofstream out_;
};

}  // namespace swarmsight::common
