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
//
// Bounded: a file stops growing at `max_bytes` (a trace left on in a long
// flight must not fill the disk), and a failed write (disk full, file gone)
// ends the trace; either way the lines not written are counted and line()
// says why, so the caller can log it once.
#include <chrono>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>

#include "swarmsight/common/params.hpp"

namespace swarmsight::common {

class LatencyTrace {
 public:
  /// [B] the default size bound: ~3 million lines, hours of a 100-drone trace.
  static constexpr std::uint64_t kDefaultMaxBytes = std::uint64_t{256} << 20;

  enum class Write {
    kWritten,
    kOff,     ///< no trace configured
    kFull,    ///< the file reached max_bytes: not written, counted
    kFailed,  ///< a write failed (this one or an earlier one): not written, counted
  };

  LatencyTrace() = default;
  /// Opens `path_template` with `{id}` -> `drone_id` and writes the `header`
  /// line (prefixed with "# "). Throws params::ParamError naming `param` if
  /// the file cannot be created.
  LatencyTrace(const std::string& path_template, std::uint32_t drone_id, const std::string& param,
               const std::string& header, std::uint64_t max_bytes = kDefaultMaxBytes)
      : max_bytes_(max_bytes) {
    if (path_template.empty()) return;
    path_ = path_template;
    for (auto p = path_.find("{id}"); p != std::string::npos; p = path_.find("{id}"))
      path_.replace(p, 4, std::to_string(drone_id));
    out_.open(path_, std::ios::trunc);
    if (!out_) throw params::ParamError("parameter '" + param + "' = " + path_ + ": cannot create the file");
    const std::string first = "# " + header + '\n';
    out_ << first << std::flush;
    if (!out_) throw params::ParamError("parameter '" + param + "' = " + path_ + ": cannot write the file");
    bytes_ = first.size();
  }

  bool on() const { return out_.is_open(); }
  /// At the first line not written (the bound, or a failed write), the one
  /// line for the caller's log; nullopt otherwise (written, off, or a later drop).
  std::optional<std::string> first_drop_message(Write w) const {
    if ((w != Write::kFull && w != Write::kFailed) || dropped_ != 1) return std::nullopt;
    return "latency trace " + path_ + ": " +
           (w == Write::kFull ? "the file reached its size bound" : "a write failed (disk full?)") +
           "; its further lines are counted (latency_trace_dropped), not written";
  }
  const std::string& path() const { return path_; }
  /// Lines not written (the bound, or a failed write).
  std::uint64_t lines_dropped() const { return dropped_; }

  /// [s] system time now (what a line's wall times are).
  static double wall_now() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  }

  /// One CSV line (the caller formats it, without the newline), flushed at
  /// once: a process that is killed keeps what it wrote (one write per line;
  /// the traced messages come at most some hundred per second).
  Write line(const std::string& csv) {
    if (!on()) return Write::kOff;
    if (failed_) return ++dropped_, Write::kFailed;
    if (bytes_ + csv.size() + 1 > max_bytes_) return ++dropped_, Write::kFull;
    out_ << csv << std::endl;
    if (!out_) {
      failed_ = true;
      return ++dropped_, Write::kFailed;
    }
    bytes_ += csv.size() + 1;
    return Write::kWritten;
  }

 private:
  std::ofstream out_;
  std::string path_;
  std::uint64_t max_bytes_ = kDefaultMaxBytes;
  std::uint64_t bytes_ = 0;
  std::uint64_t dropped_ = 0;
  bool failed_ = false;
};

}  // namespace swarmsight::common
