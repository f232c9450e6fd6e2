#include "swarmsight/sim/mode_report_io.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace swarmsight::sim {
namespace {

using nlohmann::json;

json num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

double get_num(const json& j, const char* key, const std::string& source, double if_null) {
  if (!j.contains(key)) throw std::runtime_error(source + ": missing field '" + key + "'");
  const json& v = j.at(key);
  if (v.is_null()) return if_null;
  if (!v.is_number()) throw std::runtime_error(source + ": field '" + key + "' is not a number");
  return v.get<double>();
}

json vec3(const Eigen::Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }
Eigen::Vector3d vec3(const json& j, const std::string& source) {
  if (!j.is_array() || j.size() != 3) throw std::runtime_error(source + ": a position is not [x, y, z]");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

}  // namespace

json mode_report_to_json(const ModeReport& r) {
  const MetricsSummary& s = r.summary;
  json sj = {{"samples", s.samples},
             {"duration_s", num(s.duration_s)},
             {"rpe_paper_final", num(s.rpe_paper_final)},
             {"rpe_paper_mean", num(s.rpe_paper_mean)},
             {"rpe_paper_max", num(s.rpe_paper_max)},
             {"rpe_pair_mean_final", num(s.rpe_pair_mean_final)},
             {"rpe_pair_mean_mean", num(s.rpe_pair_mean_mean)},
             {"formation_error_m", num(s.formation_error_m)},
             {"formation_error_max_m", num(s.formation_error_max_m)},
             {"formation_error_final_m", num(s.formation_error_final_m)},
             {"min_separation_m", num(s.min_separation_m)},
             {"collisions_drone_drone", s.collisions_drone_drone},
             {"collisions_drone_tree", s.collisions_drone_tree}};
  json rmse = json::array(), path = json::array();
  for (double x : s.rmse_m) rmse.push_back(num(x));
  for (double x : s.path_length_m) path.push_back(num(x));
  sj["rmse_m"] = rmse;
  sj["path_length_m"] = path;
  // Series as columns: compact and quick to parse.
  json t = json::array(), rp = json::array(), pm = json::array(), fe = json::array();
  for (const RpeSample& x : r.rpe) {
    t.push_back(x.t);
    rp.push_back(num(x.rpe_paper));
    pm.push_back(num(x.rpe_pair_mean));
    fe.push_back(num(x.formation_error));
  }
  json tracks = json::array();
  for (const auto& track : r.tracks) {
    json tt = json::array(), pt = json::array(), pe = json::array();
    for (const TrackPoint& p : track) {
      tt.push_back(p.t);
      pt.push_back(vec3(p.p_true));
      pe.push_back(vec3(p.p_est));
    }
    tracks.push_back({{"t", tt}, {"p_true", pt}, {"p_est", pe}});
  }
  json j = {{"mode", r.mode},
            {"summary", sj},
            {"rpe", {{"t", t}, {"rpe_paper", rp}, {"rpe_pair_mean", pm}, {"formation_error", fe}}},
            {"tracks", tracks},
            {"extra", r.extra}};
  if (r.tasks) {
    const TaskCounts& c = *r.tasks;
    j["tasks"] = {{"sent", c.sent},
                  {"accepted", c.accepted},
                  {"rejected_safety", c.rejected_safety},
                  {"rejected_visibility", c.rejected_visibility},
                  {"completed", c.completed},
                  {"aborted", c.aborted}};
  }
  if (r.detections_used) j["detections_used"] = *r.detections_used;
  return j;
}

ModeReport mode_report_from_json(const json& j, const std::string& source) {
  try {
    ModeReport r;
    r.mode = j.at("mode").get<std::string>();
    const json& sj = j.at("summary");
    const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
    MetricsSummary& s = r.summary;
    s.samples = sj.at("samples").get<std::size_t>();
    s.duration_s = get_num(sj, "duration_s", source, nan);
    s.rpe_paper_final = get_num(sj, "rpe_paper_final", source, nan);
    s.rpe_paper_mean = get_num(sj, "rpe_paper_mean", source, nan);
    s.rpe_paper_max = get_num(sj, "rpe_paper_max", source, nan);
    s.rpe_pair_mean_final = get_num(sj, "rpe_pair_mean_final", source, nan);
    s.rpe_pair_mean_mean = get_num(sj, "rpe_pair_mean_mean", source, nan);
    s.formation_error_m = get_num(sj, "formation_error_m", source, nan);
    s.formation_error_max_m = get_num(sj, "formation_error_max_m", source, nan);
    s.formation_error_final_m = get_num(sj, "formation_error_final_m", source, nan);
    s.min_separation_m = get_num(sj, "min_separation_m", source, inf);
    s.collisions_drone_drone = sj.at("collisions_drone_drone").get<int>();
    s.collisions_drone_tree = sj.at("collisions_drone_tree").get<int>();
    for (const json& x : sj.at("rmse_m")) s.rmse_m.push_back(x.is_null() ? nan : x.get<double>());
    for (const json& x : sj.at("path_length_m")) s.path_length_m.push_back(x.is_null() ? nan : x.get<double>());
    const json& rj = j.at("rpe");
    const json &t = rj.at("t"), &rp = rj.at("rpe_paper"), &pm = rj.at("rpe_pair_mean"), &fe = rj.at("formation_error");
    if (rp.size() != t.size() || pm.size() != t.size() || fe.size() != t.size())
      throw std::runtime_error("rpe columns of different lengths");
    auto d = [&](const json& x) { return x.is_null() ? nan : x.get<double>(); };
    for (std::size_t k = 0; k < t.size(); ++k) r.rpe.push_back({t[k].get<double>(), d(rp[k]), d(pm[k]), d(fe[k])});
    for (const json& tj : j.at("tracks")) {
      const json &tt = tj.at("t"), &pt = tj.at("p_true"), &pe = tj.at("p_est");
      if (pt.size() != tt.size() || pe.size() != tt.size()) throw std::runtime_error("track columns of different lengths");
      std::vector<TrackPoint> track;
      for (std::size_t k = 0; k < tt.size(); ++k) track.push_back({tt[k].get<double>(), vec3(pt[k], source), vec3(pe[k], source)});
      r.tracks.push_back(std::move(track));
    }
    if (j.contains("tasks")) {
      const json& c = j.at("tasks");
      r.tasks = TaskCounts{c.at("sent").get<std::int64_t>(),          c.at("accepted").get<std::int64_t>(),
                           c.at("rejected_safety").get<std::int64_t>(), c.at("rejected_visibility").get<std::int64_t>(),
                           c.at("completed").get<std::int64_t>(),      c.at("aborted").get<std::int64_t>()};
    }
    if (j.contains("detections_used")) r.detections_used = j.at("detections_used").get<std::int64_t>();
    if (j.contains("extra")) r.extra = j.at("extra");
    return r;
  } catch (const json::exception& e) {
    throw std::runtime_error(source + ": not a mode report: " + e.what());
  }
}

void write_json_atomically(const std::string& path, const json& j) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw std::runtime_error("cannot write " + tmp);
    f << j.dump() << "\n";
    if (!f) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot rename " + tmp + " to " + path);
}

}  // namespace swarmsight::sim
