#include "swarmsight/sim/report.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace swarmsight::sim {
namespace fs = std::filesystem;

namespace {

// JSON has no Inf/NaN: write them as null (nlohmann does, but say so here).
nlohmann::json num(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

std::string fixed(double x, int digits = 3) {
  if (!std::isfinite(x)) return "n/a";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("report: cannot write " + path.string());
  out << text;
  if (!out) throw std::runtime_error("report: error writing " + path.string());
}

/// Quoted for a POSIX shell.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// Quoted as a gnuplot string (single quotes, '' escapes ').
std::string gp_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// Runs gnuplot on `script` in directory `dir`; "" on success, else the reason.
std::string run_gnuplot(const std::string& gnuplot, const fs::path& dir, const fs::path& script) {
  const fs::path log = dir / (script.stem().string() + ".log");
  const std::string cmd = "cd " + shell_quote(dir.string()) + " && " + shell_quote(gnuplot) + " " +
                          shell_quote(script.filename().string()) + " > " + shell_quote(log.filename().string()) +
                          " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    return "gnuplot failed on " + script.string() + " (exit " + std::to_string(rc) + "): " + text.str();
  }
  return "";
}

template <class T>
std::size_t stride_for(const std::vector<T>& v, std::size_t max_points) {
  return max_points == 0 || v.size() <= max_points ? 1 : (v.size() + max_points - 1) / max_points;
}

/// A mode name made safe for a file name.
std::string file_token(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out.empty() ? std::string("mode") : out;
}

bool ends_with_png(const fs::path& p) { return fs::exists(p) && fs::file_size(p) > 0; }

}  // namespace

ModeReport make_mode_report(const std::string& mode, const MetricsAccumulator& metrics) {
  ModeReport r;
  r.mode = mode;
  r.summary = metrics.summary();
  r.rpe = metrics.rpe_series();
  r.tracks = metrics.tracks();
  return r;
}

nlohmann::json report_json(const ReportInput& in) {
  nlohmann::json j;
  j["scenario"] = in.scenario;
  j["drones"] = in.drones;
  j["seed"] = in.seed;
  j["duration_s"] = num(in.duration_s);
  j["distance_m"] = num(in.distance_m);
  nlohmann::json modes = nlohmann::json::object();
  for (const auto& m : in.modes) {
    const auto& s = m.summary;
    nlohmann::json o;
    o["rpe_paper_final"] = num(s.rpe_paper_final);
    o["rpe_paper_mean"] = num(s.rpe_paper_mean);
    o["rpe_paper_max"] = num(s.rpe_paper_max);
    o["rpe_pair_mean_final"] = num(s.rpe_pair_mean_final);
    o["rpe_pair_mean_mean"] = num(s.rpe_pair_mean_mean);
    nlohmann::json rmse = nlohmann::json::array();
    for (double x : s.rmse_m) rmse.push_back(num(x));
    o["rmse_m"] = rmse;
    nlohmann::json path = nlohmann::json::array();
    for (double x : s.path_length_m) path.push_back(num(x));
    o["path_length_m"] = path;
    o["formation_error_m"] = num(s.formation_error_m);
    o["formation_error_max_m"] = num(s.formation_error_max_m);
    o["formation_error_final_m"] = num(s.formation_error_final_m);
    o["min_separation_m"] = num(s.min_separation_m);
    o["collisions"] = s.collisions();
    o["collisions_drone_drone"] = s.collisions_drone_drone;
    o["collisions_drone_tree"] = s.collisions_drone_tree;
    o["samples"] = s.samples;
    o["metrics_duration_s"] = num(s.duration_s);
    if (m.tasks) {
      const auto& t = *m.tasks;
      o["tasks"] = {{"sent", t.sent},
                    {"accepted", t.accepted},
                    {"rejected_safety", t.rejected_safety},
                    {"rejected_visibility", t.rejected_visibility},
                    {"completed", t.completed},
                    {"aborted", t.aborted}};
    }
    if (m.detections_used) o["detections_used"] = *m.detections_used;
    if (m.extra.is_object()) o.update(m.extra);
    modes[m.mode] = o;
  }
  j["modes"] = modes;
  if (in.extra.is_object()) j.update(in.extra);
  return j;
}

std::string rpe_csv(const ReportInput& in) {
  std::ostringstream s;
  s << std::setprecision(10);
  s << "mode,t,rpe_paper,rpe_pair_mean,formation_error\n";
  for (const auto& m : in.modes)
    for (const auto& r : m.rpe)
      s << m.mode << ',' << r.t << ',' << r.rpe_paper << ',' << r.rpe_pair_mean << ',' << r.formation_error << '\n';
  return s.str();
}

std::string summary_markdown(const ReportInput& in) {
  std::ostringstream s;
  s << "# " << in.scenario << ": " << in.drones << " drones, seed " << in.seed << ", " << fixed(in.distance_m, 1)
    << " m in " << fixed(in.duration_s, 1) << " s\n\n";
  s << "RMSE of each drone's estimated position against the truth over the flight (as in the paper's table),\n"
       "and the relative position error RPE = sum over ordered pairs of |(x_i - x_j) - (x^_i - x^_j)|.\n\n";
  s << "| |";
  for (const auto& m : in.modes) s << ' ' << m.mode << " |";
  s << "\n|---|";
  for (std::size_t k = 0; k < in.modes.size(); ++k) s << "---|";
  s << '\n';
  auto row = [&](const std::string& name, auto get) {
    s << "| " << name << " |";
    for (const auto& m : in.modes) s << ' ' << get(m) << " |";
    s << '\n';
  };
  row("Traj length", [](const ModeReport& m) {
    double sum = 0.0;
    for (double x : m.summary.path_length_m) sum += x;
    return fixed(m.summary.path_length_m.empty() ? 0.0 : sum / m.summary.path_length_m.size(), 2) + " m";
  });
  const std::size_t n = static_cast<std::size_t>(std::max(0, in.drones));
  const std::size_t shown = std::min<std::size_t>(n, 20);
  for (std::size_t i = 0; i < shown; ++i)
    row("RMSE of drone " + std::to_string(i), [&](const ModeReport& m) {
      return i < m.summary.rmse_m.size() ? fixed(m.summary.rmse_m[i]) + " m" : std::string("n/a");
    });
  if (shown < n)
    row("RMSE, mean of all drones", [](const ModeReport& m) {
      double sum = 0.0;
      for (double x : m.summary.rmse_m) sum += x;
      return fixed(m.summary.rmse_m.empty() ? 0.0 : sum / m.summary.rmse_m.size()) + " m";
    });
  row("final RPE (paper)", [](const ModeReport& m) { return fixed(m.summary.rpe_paper_final) + " m"; });
  row("mean RPE (paper)", [](const ModeReport& m) { return fixed(m.summary.rpe_paper_mean) + " m"; });
  row("final RPE per pair", [](const ModeReport& m) { return fixed(m.summary.rpe_pair_mean_final) + " m"; });
  row("formation error (mean)", [](const ModeReport& m) { return fixed(m.summary.formation_error_m) + " m"; });
  row("min separation", [](const ModeReport& m) { return fixed(m.summary.min_separation_m) + " m"; });
  row("collisions (drone-drone / drone-tree)", [](const ModeReport& m) {
    return std::to_string(m.summary.collisions_drone_drone) + " / " + std::to_string(m.summary.collisions_drone_tree);
  });
  bool any_tasks = false;
  for (const auto& m : in.modes) any_tasks = any_tasks || m.tasks.has_value();
  if (any_tasks) {
    auto task_row = [&](const std::string& name, std::int64_t TaskCounts::*field) {
      row(name, [&](const ModeReport& m) { return m.tasks ? std::to_string((*m.tasks).*field) : std::string("-"); });
    };
    task_row("tasks sent", &TaskCounts::sent);
    task_row("tasks accepted", &TaskCounts::accepted);
    task_row("rejected (safety)", &TaskCounts::rejected_safety);
    task_row("rejected (visibility)", &TaskCounts::rejected_visibility);
    task_row("tasks completed", &TaskCounts::completed);
    task_row("tasks aborted", &TaskCounts::aborted);
  }
  bool any_det = false;
  for (const auto& m : in.modes) any_det = any_det || m.detections_used.has_value();
  if (any_det)
    row("detections used", [](const ModeReport& m) {
      return m.detections_used ? std::to_string(*m.detections_used) : std::string("-");
    });
  s << "\nPlots: `rpe.png` (RPE over time), `trajectories.png` (top-down, true solid, estimated dashed, trees "
       "as circles).\n";
  return s.str();
}

bool gnuplot_available(const std::string& gnuplot) {
  const std::string cmd = shell_quote(gnuplot) + " --version > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

ReportFiles write_report(const std::string& dir_text, const ReportInput& in, const ReportOptions& options) {
  ReportFiles files;
  const fs::path dir(dir_text);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("report: cannot create " + dir.string() + ": " + ec.message());

  auto put = [&](const fs::path& p, const std::string& text) {
    write_text(p, text);
    files.written.push_back(p.string());
  };
  put(dir / "report.json", report_json(in).dump(2) + "\n");
  put(dir / "rpe.csv", rpe_csv(in));
  put(dir / "summary.md", summary_markdown(in));
  if (!options.plots) return files;
  if (!gnuplot_available(options.gnuplot)) {
    files.warnings.push_back("'" + options.gnuplot + "' not found: plots skipped (install gnuplot-nox)");
    return files;
  }

  const fs::path pdir = dir / "plots";
  fs::create_directories(pdir, ec);
  if (ec) {
    files.warnings.push_back("cannot create " + pdir.string() + ": plots skipped");
    return files;
  }

  // --- RPE over time, one line per mode --------------------------------------
  {
    std::ostringstream gp;
    gp << "set terminal pngcairo size 1000,560 enhanced font 'Sans,11'\n"
       << "set output '../rpe.png'\n"
       << "set title " << gp_quote("Relative position error (paper RPE): " + in.scenario + ", " +
                                   std::to_string(in.drones) + " drones, seed " + std::to_string(in.seed))
       << "\nset xlabel 'time [s]'\nset ylabel 'RPE (sum over ordered pairs) [m]'\n"
       << "set grid\nset key top left\n";
    std::string plot = "plot ";
    bool first = true;
    for (const auto& m : in.modes) {
      const std::string name = "rpe_" + file_token(m.mode) + ".dat";
      std::ostringstream dat;
      dat << std::setprecision(8) << "# t rpe_paper rpe_pair_mean formation_error\n";
      const std::size_t stride = stride_for(m.rpe, options.max_plot_points);
      for (std::size_t k = 0; k < m.rpe.size(); k += stride)
        dat << m.rpe[k].t << ' ' << m.rpe[k].rpe_paper << ' ' << m.rpe[k].rpe_pair_mean << ' '
            << m.rpe[k].formation_error << '\n';
      if (m.rpe.empty()) dat << "NaN NaN NaN NaN\n";
      write_text(pdir / name, dat.str());
      plot += std::string(first ? "" : ", ") + gp_quote(name) + " using 1:2 with lines lw 2 title " + gp_quote(m.mode);
      first = false;
    }
    gp << (in.modes.empty() ? "plot NaN notitle" : plot) << "\n";
    write_text(pdir / "rpe.gp", gp.str());
    const std::string err = run_gnuplot(options.gnuplot, pdir, pdir / "rpe.gp");
    if (!err.empty()) files.warnings.push_back(err);
    else if (ends_with_png(dir / "rpe.png")) files.written.push_back((dir / "rpe.png").string());
  }

  // --- Top-down trajectories with trees, one panel per mode ------------------
  {
    double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
    auto grow = [&](double x, double y) {
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    };
    for (const auto& m : in.modes)
      for (const auto& track : m.tracks)
        for (const auto& p : track) {
          grow(p.p_true.x(), p.p_true.y());
          grow(p.p_est.x(), p.p_est.y());
        }
    if (x_lo > x_hi) {
      x_lo = 0.0, x_hi = 1.0, y_lo = -1.0, y_hi = 1.0;
    }
    x_lo -= 2.0, x_hi += 2.0, y_lo -= 3.0, y_hi += 3.0;
    // Show the trees across the corridor's width next to the flown stretch.
    if (in.forest)
      for (const auto& t : in.forest->trees())
        if (t.x >= x_lo && t.x <= x_hi) {
          y_lo = std::min(y_lo, t.y - t.radius - 0.5);
          y_hi = std::max(y_hi, t.y + t.radius + 0.5);
        }
    {
      std::ostringstream trees;
      trees << "# x y radius\n";
      if (in.forest)
        for (const auto& t : in.forest->trees())
          if (t.x + t.radius >= x_lo && t.x - t.radius <= x_hi && t.y + t.radius >= y_lo && t.y - t.radius <= y_hi)
            trees << t.x << ' ' << t.y << ' ' << t.radius << '\n';
      trees << "NaN NaN NaN\n";
      write_text(pdir / "trees.dat", trees.str());
    }
    const double panel_w = 1400.0;
    const double aspect = (y_hi - y_lo) / std::max(1e-6, x_hi - x_lo);
    const int panel_h = static_cast<int>(std::clamp(panel_w * aspect, 220.0, 900.0)) + 60;
    const std::size_t n_panels = std::max<std::size_t>(1, in.modes.size());
    std::ostringstream gp;
    gp << "set terminal pngcairo size " << static_cast<int>(panel_w) << ',' << panel_h * n_panels
       << " enhanced font 'Sans,10'\n"
       << "set output '../trajectories.png'\n"
       << "set multiplot layout " << n_panels << ",1 title "
       << gp_quote("Top-down trajectories: " + in.scenario + " (true solid, estimated dashed, trees grey)") << "\n"
       << "set xrange [" << x_lo << ':' << x_hi << "]\nset yrange [" << y_lo << ':' << y_hi << "]\n"
       << "set size ratio -1\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset grid\nset key outside right top\n"
       << "set style fill solid 0.6 noborder\n";
    if (in.modes.empty()) gp << "plot 'trees.dat' using 1:2:3 with circles lc rgb '#707070' title 'trees'\n";
    for (const auto& m : in.modes) {
      const std::string name = "tracks_" + file_token(m.mode) + ".dat";
      std::ostringstream dat;
      dat << std::setprecision(8) << "# blocks per drone: t x_true y_true x_est y_est\n";
      for (std::size_t i = 0; i < m.tracks.size(); ++i) {
        const auto& tr = m.tracks[i];
        dat << "# drone " << i << '\n';
        const std::size_t stride = stride_for(tr, options.max_plot_points);
        for (std::size_t k = 0; k < tr.size(); k += stride)
          dat << tr[k].t << ' ' << tr[k].p_true.x() << ' ' << tr[k].p_true.y() << ' ' << tr[k].p_est.x() << ' '
              << tr[k].p_est.y() << '\n';
        if (!tr.empty() && (tr.size() - 1) % stride != 0)
          dat << tr.back().t << ' ' << tr.back().p_true.x() << ' ' << tr.back().p_true.y() << ' '
              << tr.back().p_est.x() << ' ' << tr.back().p_est.y() << '\n';
        if (tr.empty()) dat << "NaN NaN NaN NaN NaN\n";
        dat << "\n\n";
      }
      write_text(pdir / name, dat.str());
      const std::size_t n = m.tracks.size();
      gp << "set title " << gp_quote("mode " + m.mode) << "\n";
      gp << "plot 'trees.dat' using 1:2:3 with circles lc rgb '#707070' title 'trees'";
      if (n > 0) {
        gp << ", for [i=0:" << n - 1 << "] " << gp_quote(name)
           << " index i using 2:3 with lines lw 1.5 lc (i%8)+1 notitle"
           << ", for [i=0:" << n - 1 << "] " << gp_quote(name)
           << " index i using 4:5 with lines lw 1.2 dt 2 lc (i%8)+1 notitle"
           << ", NaN with lines lw 1.5 lc rgb 'black' title 'true', NaN with lines lw 1.2 dt 2 lc rgb 'black' "
              "title 'estimated'";
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
    write_text(pdir / "trajectories.gp", gp.str());
    const std::string err = run_gnuplot(options.gnuplot, pdir, pdir / "trajectories.gp");
    if (!err.empty()) files.warnings.push_back(err);
    else if (ends_with_png(dir / "trajectories.png")) files.written.push_back((dir / "trajectories.png").string());
  }
  return files;
}

std::string write_heatmap_png(const std::string& png_path, const std::string& title, const std::string& x_label,
                              const std::string& y_label, const std::vector<std::string>& x_labels,
                              const std::vector<std::string>& y_labels,
                              const std::vector<std::vector<double>>& values, const std::string& value_label,
                              const std::string& gnuplot) {
  if (values.size() != y_labels.size()) return "heatmap: values has " + std::to_string(values.size()) +
                                                " rows but there are " + std::to_string(y_labels.size()) + " y labels";
  for (const auto& row : values)
    if (row.size() != x_labels.size()) return "heatmap: a row has " + std::to_string(row.size()) +
                                              " values but there are " + std::to_string(x_labels.size()) + " x labels";
  if (!gnuplot_available(gnuplot)) return "'" + gnuplot + "' not found";
  const fs::path png = fs::absolute(png_path);
  const fs::path dir = png.parent_path();
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string stem = png.stem().string();
  std::ostringstream dat;
  dat << std::setprecision(8) << "# column row value\n";
  for (std::size_t r = 0; r < values.size(); ++r) {
    for (std::size_t c = 0; c < values[r].size(); ++c) dat << c << ' ' << r << ' ' << values[r][c] << '\n';
    dat << '\n';
  }
  try {
    write_text(dir / (stem + ".dat"), dat.str());
  } catch (const std::exception& e) {
    return e.what();
  }
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,700 enhanced font 'Sans,11'\n"
     << "set output " << gp_quote(png.filename().string()) << "\n"
     << "set title " << gp_quote(title) << "\nset xlabel " << gp_quote(x_label) << "\nset ylabel "
     << gp_quote(y_label) << "\n"
     << "set xrange [-0.5:" << x_labels.size() - 0.5 << "]\nset yrange [-0.5:" << y_labels.size() - 0.5 << "]\n"
     << "set palette rgbformulae 22,13,-31\nset cblabel " << gp_quote(value_label) << "\nunset key\n"
     << "set style textbox opaque fc rgb 'white' noborder\n";
  gp << "set xtics (";
  for (std::size_t c = 0; c < x_labels.size(); ++c) gp << (c ? ", " : "") << gp_quote(x_labels[c]) << ' ' << c;
  gp << ")\nset ytics (";
  for (std::size_t r = 0; r < y_labels.size(); ++r) gp << (r ? ", " : "") << gp_quote(y_labels[r]) << ' ' << r;
  gp << ")\n";
  const std::string d = gp_quote(stem + ".dat");
  gp << "plot " << d << " using 1:2:3 with image, " << d
     << " using 1:2:(sprintf('%.2f', $3)) with labels boxed font 'Sans,10'\n";
  try {
    write_text(dir / (stem + ".gp"), gp.str());
  } catch (const std::exception& e) {
    return e.what();
  }
  const std::string err = run_gnuplot(gnuplot, dir, dir / (stem + ".gp"));
  if (!err.empty()) return err;
  return ends_with_png(png) ? "" : "heatmap: gnuplot wrote no " + png.string();
}

}  // namespace swarmsight::sim
