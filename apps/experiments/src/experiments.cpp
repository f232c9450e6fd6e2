// The paper's experiments and our parameter studies (experiments.hpp).
#include "swarmsight/experiments/experiments.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "swarmsight/closed_loop/closed_loop.hpp"
#include "swarmsight/estimation/dense_reference_filter.hpp"
#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/estimation/synthetic_filter.hpp"
#include "swarmsight/planning/synthetic_swarm.hpp"
#include "swarmsight/planning/yaw_planner.hpp"
#include "swarmsight/sim/report.hpp"

namespace swarmsight::experiments {
namespace fs = std::filesystem;

namespace {

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

fs::path make_dir(const std::string& dir) {
  fs::path d = fs::absolute(dir);
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec) throw std::runtime_error("cannot create " + d.string() + ": " + ec.message());
  return d;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs gnuplot on `script` (already written) in `dir`; "" or the reason.
std::string run_gnuplot(const fs::path& dir, const std::string& script) {
  if (!sim::gnuplot_available()) return "gnuplot not found: plot skipped (install gnuplot-nox)";
  const std::string cmd = "cd " + shell_quote(dir.string()) + " && gnuplot " + shell_quote(script) + " > " +
                          shell_quote(script + ".log") + " 2>&1";
  if (std::system(cmd.c_str()) != 0) return "gnuplot failed on " + (dir / script).string() + " (see .log)";
  return "";
}

sim::Scenario with_seed(sim::Scenario s, std::int64_t seed, double distance) {
  s.header.seed = seed;
  if (distance > 0.0) s.flight.distance = distance;
  return s;
}

closed_loop::RunOptions quiet(double threshold = 0.0) {
  closed_loop::RunOptions o;
  o.progress_period = 0.0;
  o.progress = [](const std::string&) {};
  o.planner_threshold = threshold;
  return o;
}

void say(const ProgressFn& p, const std::string& line) {
  if (p) p(line); else std::fprintf(stderr, "%s\n", line.c_str());
}

template <class F>
double time_per_call_us(F&& f, double min_time_s) {
  using clock = std::chrono::steady_clock;
  // Median of 5 batches, each long enough to dwarf the clock's resolution.
  std::vector<double> batches;
  std::size_t reps = 1;
  for (;;) {  // find a batch size of about min_time_s / 5
    const auto t0 = clock::now();
    for (std::size_t k = 0; k < reps; ++k) f();
    const double dt = std::chrono::duration<double>(clock::now() - t0).count();
    if (dt >= min_time_s / 5.0 || reps > (1u << 24)) {
      batches.push_back(dt / static_cast<double>(reps));
      break;
    }
    reps *= 2;
  }
  for (int b = 0; b < 4; ++b) {
    const auto t0 = clock::now();
    for (std::size_t k = 0; k < reps; ++k) f();
    batches.push_back(std::chrono::duration<double>(clock::now() - t0).count() / static_cast<double>(reps));
  }
  std::sort(batches.begin(), batches.end());
  return 1e6 * batches[batches.size() / 2];
}

}  // namespace

// ------------------------------------------------------------------ robustness

double RobustnessCell::mean_active() const { return mean(rpe_active); }
double RobustnessCell::spread_active() const { return stats_of(rpe_active).spread; }
double RobustnessCell::mean_vio() const { return mean(rpe_vio); }

RobustnessResult run_robustness(const sim::Scenario& base, const RobustnessOptions& opt, const ProgressFn& progress) {
  if (opt.sigma_v.empty() || opt.sigma_d.empty()) throw std::invalid_argument("robustness: empty sigma grid");
  if (opt.seeds.empty()) throw std::invalid_argument("robustness: no seeds");
  for (double v : opt.sigma_v)
    if (!(v >= 0.0) || !std::isfinite(v)) throw std::invalid_argument("robustness: sigma_v must be >= 0");
  for (double v : opt.sigma_d)
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument("robustness: sigma_d must be > 0");
  for (double v : opt.turn_drift)
    if (!(v >= 0.0) || !std::isfinite(v)) throw std::invalid_argument("robustness: turn_drift must be >= 0");
  RobustnessResult r;
  r.scenario = base.name();
  r.drones = base.drones();
  r.options = opt;
  const std::size_t total = opt.sigma_v.size() * opt.sigma_d.size() * opt.seeds.size();
  std::size_t done = 0;
  for (double sv : opt.sigma_v) {
    // vio does not depend on sigma_d: one baseline per (sigma_v, seed).
    std::vector<double> vio;
    if (opt.with_vio_baseline)
      for (std::int64_t seed : opt.seeds) {
        sim::Scenario s = with_seed(base, seed, opt.distance);
        s.vio.position_noise = {sv, sv, sv};
        vio.push_back(closed_loop::run_mode(s, closed_loop::Mode::kVio, quiet()).summary.rpe_paper_final);
      }
    for (double sd : opt.sigma_d) {
      RobustnessCell c;
      c.sigma_v = sv;
      c.sigma_d = sd;
      c.rpe_vio = vio;
      for (std::int64_t seed : opt.seeds) {
        sim::Scenario s = with_seed(base, seed, opt.distance);
        s.vio.position_noise = {sv, sv, sv};
        s.detection.sigma = sd;
        // Realistic fidelity: sigma_d is the depth std at the reference range; the lateral one keeps its ratio.
        if (base.realism.sigma_depth_at_ref > 0.0)
          s.realism.sigma_lateral_at_ref = base.realism.sigma_lateral_at_ref * sd / base.realism.sigma_depth_at_ref;
        s.realism.sigma_depth_at_ref = sd;
        const sim::ModeReport m = closed_loop::run_mode(s, closed_loop::Mode::kActive, quiet());
        c.rpe_active.push_back(m.summary.rpe_paper_final);
        c.collisions += m.summary.collisions();
        if (r.distance_m == 0.0) r.distance_m = s.flight.distance;
        ++done;
        char line[200];
        std::snprintf(line, sizeof line, "[robustness] %zu/%zu  sigma_v %.3f m  sigma_d %.3f m  seed %lld: RPE %.3f m",
                      done, total, sv, sd, static_cast<long long>(seed), m.summary.rpe_paper_final);
        say(progress, line);
      }
      r.cells.push_back(std::move(c));
    }
  }
  // Turning drift (realism.vio_turn_drift) at the scenario's own noise: vio never turns, so only active is flown.
  for (double td : opt.turn_drift) {
    TurnDriftCell c;
    c.turn_drift = td;
    for (std::int64_t seed : opt.seeds) {
      sim::Scenario s = with_seed(base, seed, opt.distance);
      s.realism.vio_turn_drift = td;
      const sim::ModeReport m = closed_loop::run_mode(s, closed_loop::Mode::kActive, quiet());
      c.rpe_active.push_back(m.summary.rpe_paper_final);
      c.collisions += m.summary.collisions();
      char line[200];
      std::snprintf(line, sizeof line, "[robustness] turn drift %.3f m/rad  seed %lld: RPE %.3f m", td,
                    static_cast<long long>(seed), m.summary.rpe_paper_final);
      say(progress, line);
    }
    r.turn_sweep.push_back(std::move(c));
  }
  return r;
}

double TurnDriftCell::mean_active() const { return mean(rpe_active); }

nlohmann::json to_json(const RobustnessResult& r) {
  nlohmann::json j;
  j["experiment"] = "robustness";
  j["scenario"] = r.scenario;
  j["drones"] = r.drones;
  j["distance_m"] = r.distance_m;
  j["seeds"] = r.options.seeds;
  j["sigma_v_m"] = r.options.sigma_v;
  j["sigma_d_m"] = r.options.sigma_d;
  j["cells"] = nlohmann::json::array();
  for (const auto& c : r.cells) {
    nlohmann::json cj{{"sigma_v_m", c.sigma_v},
                      {"sigma_d_m", c.sigma_d},
                      {"rpe_paper_final_active", c.rpe_active},
                      {"mean_active", c.mean_active()},
                      {"spread_active", c.spread_active()},
                      {"collisions_active", c.collisions}};
    if (!c.rpe_vio.empty()) {
      cj["rpe_paper_final_vio"] = c.rpe_vio;
      cj["mean_vio"] = c.mean_vio();
    }
    j["cells"].push_back(cj);
  }
  if (!r.turn_sweep.empty()) {
    j["turn_drift"] = nlohmann::json::array();
    for (const auto& c : r.turn_sweep)
      j["turn_drift"].push_back({{"turn_drift_m_per_rad", c.turn_drift}, {"rpe_paper_final_active", c.rpe_active},
                                 {"mean_active", c.mean_active()}, {"collisions_active", c.collisions}});
  }
  return j;
}

std::string robustness_markdown(const RobustnessResult& r) {
  std::ostringstream o;
  o << "# Robustness: final paper-RPE [m] of the active method\n\n"
    << "Scenario `" << r.scenario << "` (" << r.drones << " drones, " << fmt(r.distance_m, 0)
    << " m), mean over seeds";
  for (std::size_t k = 0; k < r.options.seeds.size(); ++k) o << (k ? ", " : " ") << r.options.seeds[k];
  o << ". Rows: sigma_v (VIO white position noise per axis); columns: sigma_d (detection noise per axis)";
  if (r.options.seeds.size() > 1) o << "; each cell mean ± spread (population std over the seeds)";
  o << '.';
  if (r.options.with_vio_baseline) o << " Last column: the same flights without correction (vio).";
  o << "\n\n| sigma_v \\ sigma_d |";
  for (double d : r.options.sigma_d) o << ' ' << fmt(d, 2) << " m |";
  if (r.options.with_vio_baseline) o << " vio |";
  o << "\n|---|";
  for (std::size_t k = 0; k < r.options.sigma_d.size() + (r.options.with_vio_baseline ? 1 : 0); ++k) o << "---|";
  o << '\n';
  for (std::size_t iv = 0; iv < r.options.sigma_v.size(); ++iv) {
    o << "| " << fmt(r.options.sigma_v[iv], 2) << " m |";
    for (std::size_t id = 0; id < r.options.sigma_d.size(); ++id) {
      const RobustnessCell& c = r.cell(iv, id);
      o << ' ' << fmt(c.mean_active());
      if (c.rpe_active.size() > 1) o << " ± " << fmt(c.spread_active());
      o << " |";
    }
    if (r.options.with_vio_baseline) {
      const RobustnessCell& c = r.cell(iv, 0);
      o << ' ' << fmt(c.mean_vio());
      if (c.rpe_vio.size() > 1) o << " ± " << fmt(stats_of(c.rpe_vio).spread);
      o << " |";
    }
    o << '\n';
  }
  if (!r.turn_sweep.empty()) {
    o << "\nTurning drift (realism.vio_turn_drift; scenario's own noise), active final paper-RPE [m]:\n\n"
      << "| turn drift | active | collisions |\n|---|---|---|\n";
    for (const auto& c : r.turn_sweep)
      o << "| " << fmt(100.0 * c.turn_drift, 1) << " cm/rad | " << fmt(c.mean_active()) << " | " << c.collisions
        << " |\n";
  }
  return o.str();
}

std::vector<std::string> write_robustness(const std::string& dir, const RobustnessResult& r) {
  std::vector<std::string> warnings;
  const fs::path d = make_dir(dir);
  write_text(d / "robustness.json", to_json(r).dump(2) + "\n");
  write_text(d / "robustness.md", robustness_markdown(r));
  std::ostringstream csv;
  csv << std::setprecision(9) << "sigma_v_m,sigma_d_m,seed,rpe_paper_final_active,rpe_paper_final_vio\n";
  for (const auto& c : r.cells)
    for (std::size_t k = 0; k < c.rpe_active.size(); ++k) {
      csv << c.sigma_v << ',' << c.sigma_d << ',' << r.options.seeds[k] << ',' << c.rpe_active[k] << ',';
      if (k < c.rpe_vio.size()) csv << c.rpe_vio[k];
      csv << '\n';
    }
  write_text(d / "robustness.csv", csv.str());
  std::vector<std::string> xl, yl;
  for (double v : r.options.sigma_d) xl.push_back(fmt(v, 2));
  for (double v : r.options.sigma_v) yl.push_back(fmt(v, 2));
  std::vector<std::vector<double>> values(r.options.sigma_v.size());
  for (std::size_t iv = 0; iv < values.size(); ++iv)
    for (std::size_t id = 0; id < r.options.sigma_d.size(); ++id) values[iv].push_back(r.cell(iv, id).mean_active());
  const std::string err = sim::write_heatmap_png((d / "robustness.png").string(),
                                                 "Final RPE (paper) of the active method, " + r.scenario,
                                                 "sigma_d: detection noise [m]", "sigma_v: VIO noise [m]", xl, yl,
                                                 values, "RPE [m]");
  if (!err.empty()) warnings.push_back(err);
  return warnings;
}

// ------------------------------------------------------------------ seeds

int SeedRun::drones_improved() const {
  int k = 0;
  for (std::size_t i = 0; i < rmse_active.size() && i < rmse_vio.size(); ++i) k += rmse_active[i] < rmse_vio[i];
  return k;
}

double SeedStudy::mean_reduction() const {
  double a = 0.0, v = 0.0;
  for (const auto& r : runs) {
    a += r.rpe_active;
    v += r.rpe_vio;
  }
  return v > 0.0 ? 1.0 - a / v : 0.0;
}

double SeedStudy::min_reduction() const {
  double m = std::numeric_limits<double>::infinity();
  for (const auto& r : runs) m = std::min(m, r.reduction());
  return runs.empty() ? 0.0 : m;
}

double SeedStudy::mean_rpe_active() const {
  std::vector<double> v;
  for (const auto& r : runs) v.push_back(r.rpe_active);
  return mean(v);
}

ModeStats stats_of(const std::vector<double>& values) {
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  ModeStats st;
  if (v.empty()) {
    st.mean = st.worst = st.spread = std::numeric_limits<double>::quiet_NaN();
    return st;
  }
  st.mean = mean(v);
  st.worst = *std::max_element(v.begin(), v.end());
  double ss = 0.0;
  for (double x : v) ss += (x - st.mean) * (x - st.mean);
  st.spread = std::sqrt(ss / static_cast<double>(v.size()));
  return st;
}

std::vector<ModeStats> SeedStudy::rmse_stats(const std::string& mode) const {
  auto of = [&](const SeedRun& r) -> const std::vector<double>& {
    if (mode == "vio") return r.rmse_vio;
    if (mode == "active") return r.rmse_active;
    if (mode == "omni") return r.rmse_omni;
    throw std::invalid_argument("rmse_stats: mode '" + mode + "' is not vio|active|omni");
  };
  std::vector<ModeStats> out;
  if (runs.empty()) return out;
  std::size_t n = std::numeric_limits<std::size_t>::max();
  for (const auto& r : runs) n = std::min(n, of(r).size());
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> v;
    for (const auto& r : runs) v.push_back(of(r)[i]);
    out.push_back(stats_of(v));
  }
  return out;
}

double SeedStudy::mean_path_length() const {
  std::vector<double> v;
  for (const auto& r : runs) v.insert(v.end(), r.path_length.begin(), r.path_length.end());
  return mean(v);
}

ModeStats SeedStudy::stats(const std::string& mode, bool over_flight) const {
  std::vector<double> v;
  for (const auto& r : runs) {
    double x = std::numeric_limits<double>::quiet_NaN();
    if (mode == "vio")
      x = over_flight ? r.mean_rpe_vio : r.rpe_vio;
    else if (mode == "passive")
      x = over_flight ? r.mean_rpe_passive : r.rpe_passive;
    else if (mode == "active")
      x = over_flight ? r.mean_rpe_active : r.rpe_active;
    else if (mode == "omni")
      x = over_flight ? r.mean_rpe_omni : r.rpe_omni;
    v.push_back(x);
  }
  return stats_of(v);
}

namespace {

std::vector<double> series_of(const sim::ModeReport& m) {
  std::vector<double> v;
  v.reserve(m.rpe.size());
  for (const auto& p : m.rpe) v.push_back(p.rpe_paper);
  return v;
}

SeedRun fly_seed(const sim::Scenario& base, std::int64_t seed, double threshold, bool with_passive, double distance,
                 const SeedRun* shared_baselines) {
  const sim::Scenario s = with_seed(base, seed, distance);
  SeedRun run;
  run.seed = seed;
  if (shared_baselines) {
    run = *shared_baselines;
    run.seed = seed;
  } else {
    const sim::ModeReport vio = closed_loop::run_mode(s, closed_loop::Mode::kVio, quiet());
    run.rpe_vio = vio.summary.rpe_paper_final;
    run.mean_rpe_vio = vio.summary.rpe_paper_mean;
    run.rmse_vio = vio.summary.rmse_m;
    run.series_vio = series_of(vio);
    for (const auto& p : vio.rpe) run.t_s.push_back(p.t);
    run.rpe_passive = std::numeric_limits<double>::quiet_NaN();
    if (with_passive) {
      const sim::ModeReport pas = closed_loop::run_mode(s, closed_loop::Mode::kPassive, quiet());
      run.rpe_passive = pas.summary.rpe_paper_final;
      run.mean_rpe_passive = pas.summary.rpe_paper_mean;
      run.series_passive = series_of(pas);
      const sim::ModeReport omni = closed_loop::run_mode(s, closed_loop::Mode::kOmni, quiet());
      run.rpe_omni = omni.summary.rpe_paper_final;
      run.mean_rpe_omni = omni.summary.rpe_paper_mean;
      run.series_omni = series_of(omni);
      run.rmse_omni = omni.summary.rmse_m;
    }
  }
  const sim::ModeReport act = closed_loop::run_mode(s, closed_loop::Mode::kActive, quiet(threshold));
  run.rpe_active = act.summary.rpe_paper_final;
  run.mean_rpe_active = act.summary.rpe_paper_mean;
  run.rmse_active = act.summary.rmse_m;
  run.path_length = act.summary.path_length_m;
  run.series_active = series_of(act);
  run.collisions_active = act.summary.collisions();
  run.detections_active = act.detections_used.value_or(0);
  if (act.extra.contains("association")) run.association_error_active = act.extra["association"]["error_rate"];
  if (act.extra.contains("cannot_stop_in_known_map"))
    run.cannot_stop_ticks_active = act.extra["cannot_stop_in_known_map"]["ticks"];
  if (act.tasks) {
    run.tasks_sent = act.tasks->sent;
    run.tasks_completed = act.tasks->completed;
    run.tasks_rejected_safety = act.tasks->rejected_safety;
    run.tasks_rejected_visibility = act.tasks->rejected_visibility;
    run.tasks_aborted = act.tasks->aborted;
  }
  return run;
}

std::string seed_line(const SeedRun& r) {
  char line[320];
  std::snprintf(line, sizeof line,
                "seed %3lld: vio %.3f  passive %s  active %.3f  omni %s m  (active %.0f%% lower than vio, %d drones "
                "better, tasks %lld done / %lld safety / %lld visibility / %lld aborted of %lld, wrong assoc "
                "%.2f%%, %d collisions)",
                static_cast<long long>(r.seed), r.rpe_vio, fmt(r.rpe_passive).c_str(), r.rpe_active,
                fmt(r.rpe_omni).c_str(), 100.0 * r.reduction(), r.drones_improved(),
                static_cast<long long>(r.tasks_completed), static_cast<long long>(r.tasks_rejected_safety),
                static_cast<long long>(r.tasks_rejected_visibility), static_cast<long long>(r.tasks_aborted),
                static_cast<long long>(r.tasks_sent), 100.0 * r.association_error_active, r.collisions_active);
  return line;
}

}  // namespace

SeedStudy run_seeds(const sim::Scenario& base, const std::vector<std::int64_t>& seeds, double threshold,
                    bool with_passive, double distance, const ProgressFn& progress) {
  if (seeds.empty()) throw std::invalid_argument("seeds: no seeds");
  SeedStudy st;
  st.scenario = base.name();
  st.fidelity = base.header.fidelity;
  st.planner_threshold = threshold;
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    st.runs.push_back(fly_seed(base, seeds[k], threshold, with_passive, distance, nullptr));
    say(progress, "[seeds] " + std::to_string(k + 1) + "/" + std::to_string(seeds.size()) + "  " +
                      seed_line(st.runs.back()));
  }
  return st;
}

nlohmann::json to_json(const SeedStudy& s) {
  nlohmann::json j;
  j["scenario"] = s.scenario;
  j["fidelity"] = s.fidelity;
  j["planner_threshold_m2"] = s.planner_threshold;
  j["mean_reduction"] = s.mean_reduction();
  j["min_reduction"] = s.min_reduction();
  for (const char* m : {"vio", "passive", "active", "omni"}) {
    const ModeStats f = s.stats(m), o = s.stats(m, true);
    if (std::isfinite(f.mean))
      j["modes"][m] = {{"final_mean", f.mean}, {"final_worst", f.worst}, {"final_spread", f.spread},
                       {"over_flight_mean", o.mean}, {"over_flight_worst", o.worst}, {"over_flight_spread", o.spread}};
  }
  j["mean_path_length_m"] = s.mean_path_length();
  for (const char* m : {"vio", "active", "omni"})
    for (const ModeStats& d : s.rmse_stats(m))
      j["rmse_per_drone"][m].push_back({{"mean", d.mean}, {"worst", d.worst}, {"spread", d.spread}});
  j["runs"] = nlohmann::json::array();
  for (const auto& r : s.runs) {
    nlohmann::json rj{{"seed", r.seed},
                      {"rpe_paper_final_vio", r.rpe_vio},
                      {"rpe_paper_final_active", r.rpe_active},
                      {"rpe_paper_mean_vio", r.mean_rpe_vio},
                      {"rpe_paper_mean_active", r.mean_rpe_active},
                      {"reduction", r.reduction()},
                      {"rmse_m_vio", r.rmse_vio},
                      {"rmse_m_active", r.rmse_active},
                      {"path_length_m_active", r.path_length},
                      {"drones_improved", r.drones_improved()},
                      {"collisions_active", r.collisions_active},
                      {"tasks_sent", r.tasks_sent},
                      {"tasks_completed", r.tasks_completed},
                      {"tasks_rejected_safety", r.tasks_rejected_safety},
                      {"tasks_rejected_visibility", r.tasks_rejected_visibility},
                      {"tasks_aborted", r.tasks_aborted},
                      {"detections_used_active", r.detections_active},
                      {"association_error_rate_active", r.association_error_active},
                      {"cannot_stop_ticks_active", r.cannot_stop_ticks_active}};
    if (std::isfinite(r.rpe_passive)) {
      rj["rpe_paper_final_passive"] = r.rpe_passive;
      rj["rpe_paper_mean_passive"] = r.mean_rpe_passive;
    }
    if (std::isfinite(r.rpe_omni)) {
      rj["rmse_m_omni"] = r.rmse_omni;
      rj["rpe_paper_final_omni"] = r.rpe_omni;
      rj["rpe_paper_mean_omni"] = r.mean_rpe_omni;
    }
    j["runs"].push_back(rj);
  }
  return j;
}

namespace {

/// The paper's indoor table (Tab. RMSE): per drone, the RMSE of its estimated
/// position against the truth over the whole flight, VIO beside the method.
std::string per_drone_rmse_markdown(const SeedStudy& s) {
  const std::vector<ModeStats> vio = s.rmse_stats("vio"), act = s.rmse_stats("active"), omni = s.rmse_stats("omni");
  if (vio.empty() || act.size() != vio.size()) return "";
  const bool with_omni = omni.size() == vio.size();
  std::ostringstream o;
  o << "\nPer-drone RMSE sqrt(mean_t ‖x − x̂‖²) [m] over the flight (true path " << fmt(s.mean_path_length(), 1)
    << " m per drone, mean), mean ± spread (population std) over " << s.runs.size() << " seeds:\n\n"
    << "| drone | vio | active |" << (with_omni ? " omni |" : "") << " seeds with active < vio |\n"
    << "|---|---|---|" << (with_omni ? "---|" : "") << "---|\n";
  auto cell = [](const ModeStats& m) { return fmt(m.mean) + " ± " + fmt(m.spread); };
  std::vector<double> mv, ma, mo;
  for (std::size_t i = 0; i < vio.size(); ++i) {
    int better = 0;
    for (const auto& r : s.runs) better += r.rmse_active[i] < r.rmse_vio[i];
    o << "| " << i << " | " << cell(vio[i]) << " | " << cell(act[i]) << " |";
    if (with_omni) o << ' ' << cell(omni[i]) << " |";
    o << ' ' << better << "/" << s.runs.size() << " |\n";
    mv.push_back(vio[i].mean);
    ma.push_back(act[i].mean);
    if (with_omni) mo.push_back(omni[i].mean);
  }
  o << "| mean | " << fmt(mean(mv)) << " | " << fmt(mean(ma)) << " |" << (with_omni ? " " + fmt(mean(mo)) + " |" : "")
    << " |\n";
  return o.str();
}

}  // namespace

std::string seeds_markdown(const SeedStudy& s) {
  std::ostringstream o;
  o << "# Seeds: final paper-RPE [m], scenario `" << s.scenario << "`, fidelity " << s.fidelity << "\n\n"
    << "| seed | vio | passive | active | omni | active vs vio | active / omni (flight mean) | drones with lower "
       "RMSE | tasks done/safety/visibility/aborted of sent | wrong assoc. | collisions |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : s.runs)
    o << "| " << r.seed << " | " << fmt(r.rpe_vio) << " | " << fmt(r.rpe_passive) << " | " << fmt(r.rpe_active)
      << " | " << fmt(r.rpe_omni) << " | " << (r.reduction() >= 0.0 ? "−" : "+") << fmt(100.0 * std::abs(r.reduction()), 0)
      << "% | "
      << fmt(r.mean_rpe_active / r.mean_rpe_omni, 2) << " | " << r.drones_improved() << "/" << r.rmse_active.size()
      << " | " << r.tasks_completed << "/" << r.tasks_rejected_safety << "/" << r.tasks_rejected_visibility << "/"
      << r.tasks_aborted << " of " << r.tasks_sent << " | " << fmt(100.0 * r.association_error_active, 2) << "% | "
      << r.collisions_active << " |\n";
  o << "\n| mode | final mean | final worst | final spread | flight-mean mean | flight-mean worst | flight-mean spread |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (const char* m : {"vio", "passive", "active", "omni"}) {
    const ModeStats f = s.stats(m), v = s.stats(m, true);
    if (!std::isfinite(f.mean)) continue;
    o << "| " << m << " | " << fmt(f.mean) << " | " << fmt(f.worst) << " | " << fmt(f.spread) << " | " << fmt(v.mean)
      << " | " << fmt(v.worst) << " | " << fmt(v.spread) << " |\n";
  }
  o << "\nMean over " << s.runs.size() << " seeds: active " << fmt(100.0 * s.mean_reduction(), 1)
    << "% lower than vio (1 − mean active / mean vio); worst seed " << fmt(100.0 * s.min_reduction(), 1) << "%.\n";
  o << per_drone_rmse_markdown(s);
  return o.str();
}

std::vector<std::string> write_seeds(const std::string& dir, const SeedStudy& s) {
  const fs::path d = make_dir(dir);
  write_text(d / "seeds.json", to_json(s).dump(2) + "\n");
  write_text(d / "seeds.md", seeds_markdown(s));
  std::ostringstream dat;
  dat << std::setprecision(9) << "# seed vio passive active omni\n";
  auto or_missing = [](double v) { return std::isfinite(v) ? v : -1.0; };
  for (const auto& r : s.runs)
    dat << r.seed << ' ' << r.rpe_vio << ' ' << or_missing(r.rpe_passive) << ' ' << r.rpe_active << ' '
        << or_missing(r.rpe_omni) << '\n';
  write_text(d / "seeds.dat", dat.str());
  write_text(d / "seeds.gp",
             "set terminal pngcairo size 900,500 enhanced font 'Sans,11'\nset output 'seeds.png'\n"
             "set title 'Final RPE (paper) per seed, " + s.scenario + "'\nset xlabel 'seed'\nset ylabel 'RPE [m]'\n"
             "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
             "set key top left\nset yrange [0:*]\nset datafile missing '-1'\n"
             "plot 'seeds.dat' using 2:xtic(1) title 'vio', '' using 3 title 'passive', '' using 4 title 'active', "
             "'' using 5 title 'omni'\n");
  // RPE over time: the mean over seeds at each common sample (runs end within a sample of each other).
  std::size_t len = std::numeric_limits<std::size_t>::max();
  for (const auto& r : s.runs) {
    len = std::min({len, r.t_s.size(), r.series_vio.size(), r.series_active.size()});
    if (!r.series_passive.empty()) len = std::min(len, r.series_passive.size());
    if (!r.series_omni.empty()) len = std::min(len, r.series_omni.size());
  }
  if (s.runs.empty()) len = 0;
  std::ostringstream ts;
  ts << std::setprecision(9) << "# t_s vio passive active omni (mean paper-RPE over " << s.runs.size()
     << " seeds [m]; -1 = not flown)\n";
  for (std::size_t k = 0; k < len; ++k) {
    double v = 0, p = 0, a = 0, o = 0;
    bool hp = true, ho = true;
    for (const auto& r : s.runs) {
      v += r.series_vio[k];
      a += r.series_active[k];
      if (r.series_passive.empty()) hp = false; else p += r.series_passive[k];
      if (r.series_omni.empty()) ho = false; else o += r.series_omni[k];
    }
    const double n = static_cast<double>(s.runs.size());
    ts << s.runs[0].t_s[k] << ' ' << v / n << ' ' << (hp ? p / n : -1.0) << ' ' << a / n << ' ' << (ho ? o / n : -1.0)
       << '\n';
  }
  write_text(d / "rpe_over_time.dat", ts.str());
  write_text(d / "rpe_over_time.gp",
             "set terminal pngcairo size 900,500 enhanced font 'Sans,11'\nset output 'rpe_over_time.png'\n"
             "set title 'RPE (paper) over the flight, mean over " + std::to_string(s.runs.size()) + " seeds, " +
                 s.scenario + " (" + s.fidelity + ")'\nset xlabel 't [s]'\nset ylabel 'RPE [m]'\n"
             "set key top left\nset yrange [0:*]\nset datafile missing '-1'\nset grid\n"
             "plot 'rpe_over_time.dat' using 1:2 with lines lw 2 title 'vio', '' using 1:3 with lines lw 2 title "
             "'passive', '' using 1:4 with lines lw 2 title 'active', '' using 1:5 with lines lw 2 title 'omni'\n");
  std::vector<std::string> warnings;
  for (const char* gp : {"seeds.gp", "rpe_over_time.gp"}) {
    const std::string err = run_gnuplot(d, gp);
    if (!err.empty()) warnings.push_back(err);
  }
  return warnings;
}

// ------------------------------------------------------------------ threshold

ThresholdStudy run_threshold(const sim::Scenario& base, const std::vector<double>& thresholds,
                             const std::vector<std::int64_t>& seeds, double distance, const ProgressFn& progress) {
  if (thresholds.empty() || seeds.empty()) throw std::invalid_argument("threshold: need thresholds and seeds");
  for (double t : thresholds)
    if (!(t > 0.0) || !std::isfinite(t)) throw std::invalid_argument("threshold: values must be > 0");
  ThresholdStudy ts;
  ts.scenario = base.name();
  ts.thresholds = thresholds;
  // vio per seed once, shared by every threshold.
  std::vector<SeedRun> baselines;
  for (std::int64_t seed : seeds) {
    const sim::ModeReport vio = closed_loop::run_mode(with_seed(base, seed, distance), closed_loop::Mode::kVio, quiet());
    SeedRun b;
    b.rpe_vio = vio.summary.rpe_paper_final;
    b.rmse_vio = vio.summary.rmse_m;
    b.mean_rpe_vio = vio.summary.rpe_paper_mean;
    b.rpe_passive = std::numeric_limits<double>::quiet_NaN();
    baselines.push_back(b);
  }
  std::size_t done = 0;
  for (double th : thresholds) {
    SeedStudy st;
    st.scenario = base.name();
    st.fidelity = base.header.fidelity;
    st.planner_threshold = th;
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      st.runs.push_back(fly_seed(base, seeds[k], th, false, distance, &baselines[k]));
      ++done;
      say(progress, "[threshold " + fmt(th, 2) + " m²] " + std::to_string(done) + "/" +
                        std::to_string(thresholds.size() * seeds.size()) + "  " + seed_line(st.runs.back()));
    }
    ts.studies.push_back(std::move(st));
  }
  return ts;
}

std::string threshold_markdown(const ThresholdStudy& t) {
  std::ostringstream o;
  o << "# Planner threshold: final paper-RPE of the active method, scenario `" << t.scenario << "`\n\n"
    << "| threshold [m²] | mean active RPE [m] | mean reduction vs vio | worst seed | tasks sent (mean) | "
       "collisions |\n|---|---|---|---|---|---|\n";
  for (const auto& s : t.studies) {
    double sent = 0.0;
    int coll = 0;
    for (const auto& r : s.runs) {
      sent += static_cast<double>(r.tasks_sent);
      coll += r.collisions_active;
    }
    o << "| " << fmt(s.planner_threshold, 2) << " | " << fmt(s.mean_rpe_active()) << " | −"
      << fmt(100.0 * s.mean_reduction(), 1) << "% | −" << fmt(100.0 * s.min_reduction(), 1) << "% | "
      << fmt(sent / static_cast<double>(std::max<std::size_t>(1, s.runs.size())), 0) << " | " << coll << " |\n";
  }
  return o.str();
}

std::vector<std::string> write_threshold(const std::string& dir, const ThresholdStudy& t) {
  const fs::path d = make_dir(dir);
  nlohmann::json j;
  j["experiment"] = "threshold";
  j["scenario"] = t.scenario;
  j["studies"] = nlohmann::json::array();
  for (const auto& s : t.studies) j["studies"].push_back(to_json(s));
  write_text(d / "threshold.json", j.dump(2) + "\n");
  write_text(d / "threshold.md", threshold_markdown(t));
  std::ostringstream dat;
  dat << std::setprecision(9) << "# threshold mean_active_rpe mean_reduction_percent\n";
  for (const auto& s : t.studies)
    dat << s.planner_threshold << ' ' << s.mean_rpe_active() << ' ' << 100.0 * s.mean_reduction() << '\n';
  write_text(d / "threshold.dat", dat.str());
  write_text(d / "threshold.gp",
             "set terminal pngcairo size 900,500 enhanced font 'Sans,11'\nset output 'threshold.png'\n"
             "set title 'Planner threshold vs final RPE (paper), " + t.scenario + "'\n"
             "set xlabel 'tr_{ij} threshold [m^2]'\nset ylabel 'mean final RPE, active [m]'\nset logscale x\n"
             "set grid\nset key off\nplot 'threshold.dat' using 1:2 with linespoints lw 2 pt 7\n");
  std::vector<std::string> warnings;
  const std::string err = run_gnuplot(d, "threshold.gp");
  if (!err.empty()) warnings.push_back(err);
  return warnings;
}

// ------------------------------------------------------------------ scalability
// The workloads are the benchmark's (synthetic_filter.hpp, synthetic_swarm.hpp).

ScalabilityResult run_scalability(const ScalabilityOptions& opt, const ProgressFn& progress) {
  if (opt.sizes.empty()) throw std::invalid_argument("scalability: no sizes");
  for (int n : opt.sizes)
    if (n < 2 || n > 5000) throw std::invalid_argument("scalability: sizes must be in [2, 5000]");
  ScalabilityResult r;
  r.options = opt;
  for (int n : opt.sizes) {
    ScalabilityRow row;
    row.n = n;
    {
      estimation::DriftFilter f = estimation::synthetic::correlated_filter(n);
      std::mt19937 rng(7);
      std::uniform_int_distribution<int> pick(0, n - 1);
      row.filter_update_us = time_per_call_us(
          [&] {
            const auto i = static_cast<std::uint32_t>(pick(rng));
            auto j = static_cast<std::uint32_t>(pick(rng));
            if (j == i) j = (i + 1) % static_cast<std::uint32_t>(n);
            f.update(estimation::synthetic::consistent_measurement(f, i, j));
          },
          opt.min_time_s);
      if (n <= opt.dense_max_n) {
        estimation::DenseReferenceFilter dense(Eigen::Vector3d(0.004, 0.004, 0.001),
                                               Eigen::Vector3d(1e-5, 1e-5, 1e-6), 1e300);
        for (int k = 0; k < n; ++k) dense.add_drone(static_cast<std::uint32_t>(k), 0.0);
        dense.mutable_covariance() = f.covariance();
        const Eigen::Matrix3d N = 0.01 * Eigen::Matrix3d::Identity();
        row.dense_update_us = time_per_call_us(
            [&] {
              const auto i = static_cast<std::uint32_t>(pick(rng));
              auto j = static_cast<std::uint32_t>(pick(rng));
              if (j == i) j = (i + 1) % static_cast<std::uint32_t>(n);
              dense.update(i, j, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0),
                           Eigen::Vector3d(1, 0, 0), N);
            },
            opt.min_time_s);
      }
    }
    for (bool spread : {false, true}) {
      const planning::synthetic::Swarm in = spread ? planning::synthetic::spread_out(static_cast<std::size_t>(n))
                                                    : planning::synthetic::all_in_range(static_cast<std::size_t>(n));
      planning::YawPlanner planner({}, 1, 1);
      double t = 0.0;
      const double us = time_per_call_us(
          [&] {
            planner.reset();  // every cycle from scratch: all drones free (worst case)
            t += 0.1;
            planner.plan(t, in.drones, in.P);
          },
          opt.min_time_s);
      (spread ? row.planner_spread_us : row.planner_all_us) = us;
    }
    r.rows.push_back(row);
    char line[200];
    std::snprintf(line, sizeof line,
                  "[scalability] n = %4d: filter update %.2f us (dense %s us), planner cycle %.1f us all in range, "
                  "%.1f us spread",
                  n, row.filter_update_us, row.dense_update_us < 0 ? "-" : fmt(row.dense_update_us, 1).c_str(),
                  row.planner_all_us, row.planner_spread_us);
    say(progress, line);
  }
  return r;
}

std::string scalability_markdown(const ScalabilityResult& r) {
  std::ostringstream o;
  o << "# Scalability: time per operation [us] against the number of drones\n\n"
    << "| n | filter update | dense textbook update | planning cycle, all pairs in range | planning cycle, "
       "spread out |\n|---|---|---|---|---|\n";
  for (const auto& row : r.rows)
    o << "| " << row.n << " | " << fmt(row.filter_update_us, 2) << " | "
      << (row.dense_update_us < 0 ? std::string("-") : fmt(row.dense_update_us, 1)) << " | "
      << fmt(row.planner_all_us, 1) << " | " << fmt(row.planner_spread_us, 1) << " |\n";
  o << "\nMedian of 5 timed batches per cell (steady_clock, one thread). The formal numbers are the Google "
       "Benchmark ones in docs/benchmarks.md.\n";
  return o.str();
}

std::vector<std::string> write_scalability(const std::string& dir, const ScalabilityResult& r) {
  const fs::path d = make_dir(dir);
  nlohmann::json j;
  j["experiment"] = "scalability";
  j["rows"] = nlohmann::json::array();
  for (const auto& row : r.rows)
    j["rows"].push_back({{"n", row.n},
                         {"filter_update_us", row.filter_update_us},
                         {"dense_update_us", row.dense_update_us < 0 ? nlohmann::json() : nlohmann::json(row.dense_update_us)},
                         {"planner_all_in_range_us", row.planner_all_us},
                         {"planner_spread_us", row.planner_spread_us}});
  write_text(d / "scalability.json", j.dump(2) + "\n");
  write_text(d / "scalability.md", scalability_markdown(r));
  std::ostringstream dat;
  dat << std::setprecision(9) << "# n filter_us dense_us planner_all_us planner_spread_us\n";
  for (const auto& row : r.rows)
    dat << row.n << ' ' << row.filter_update_us << ' ' << (row.dense_update_us < 0 ? -1.0 : row.dense_update_us)
        << ' ' << row.planner_all_us << ' ' << row.planner_spread_us << '\n';
  write_text(d / "scalability.dat", dat.str());
  write_text(d / "scalability.gp",
             "set terminal pngcairo size 900,600 enhanced font 'Sans,11'\nset output 'scalability.png'\n"
             "set title 'Computation time against swarm size'\nset xlabel 'drones n'\nset ylabel 'time [us]'\n"
             "set logscale xy\nset grid\nset key top left\nset datafile missing '-1'\n"
             "plot 'scalability.dat' using 1:2 with linespoints lw 2 pt 7 title 'filter update (ours)', \\\n"
             "     '' using 1:($3 > 0 ? $3 : 1/0) with linespoints lw 2 pt 5 title 'filter update (dense textbook)', \\\n"
             "     '' using 1:4 with linespoints lw 2 pt 9 title 'planning cycle, all pairs in range', \\\n"
             "     '' using 1:5 with linespoints lw 2 pt 11 title 'planning cycle, spread out'\n");
  std::vector<std::string> warnings;
  const std::string err = run_gnuplot(d, "scalability.gp");
  if (!err.empty()) warnings.push_back(err);
  return warnings;
}

}  // namespace swarmsight::experiments
