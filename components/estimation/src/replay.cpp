#include "swarmsight/estimation/replay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "swarmsight/common/params.hpp"
#include "swarmsight/estimation/association.hpp"
#include "swarmsight/estimation/pose_history.hpp"

namespace swarmsight::estimation {
namespace {

using nlohmann::json;

// What is wrong with one line; the caller adds the line number.
struct LineError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A value for an error message: at most ~80 characters of its JSON text (a
// line may be megabytes long).
std::string brief(const json& v) {
  std::string s = v.dump();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

const json& field(const json& j, const char* key, const std::string& what) {
  const auto it = j.find(key);
  if (it == j.end()) throw LineError(what + ": missing '" + key + "'");
  return *it;
}

double number(const json& j, const char* key, const std::string& what) {
  const json& v = field(j, key, what);
  if (!v.is_number()) throw LineError(what + ": '" + key + "' must be a number, got " + brief(v));
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw LineError(what + ": '" + key + "' is not finite");
  return x;
}

DroneId drone_id(const json& v, const char* key, const std::string& what) {
  if (!v.is_number_integer() || v.get<std::int64_t>() < 0 ||
      v.get<std::int64_t>() > static_cast<std::int64_t>(std::numeric_limits<DroneId>::max()))
    throw LineError(what + ": '" + key + "' must be a drone id (integer >= 0), got " + brief(v));
  return static_cast<DroneId>(v.get<std::int64_t>());
}

template <int N>
Eigen::Matrix<double, N, 1> numbers(const json& j, const char* key, const std::string& what) {
  const json& v = field(j, key, what);
  if (!v.is_array() || v.size() != N)
    throw LineError(what + ": '" + key + "' must be an array of " + std::to_string(N) + " numbers, got " +
                    brief(v));
  Eigen::Matrix<double, N, 1> out;
  for (int k = 0; k < N; ++k) {
    if (!v[static_cast<std::size_t>(k)].is_number())
      throw LineError(what + ": '" + key + "'[" + std::to_string(k) + "] must be a number, got " +
                      brief(v[static_cast<std::size_t>(k)]));
    out[k] = v[static_cast<std::size_t>(k)].get<double>();
  }
  return out;
}

// JSON config line → YAML node, so the same params::load (types, rules,
// unknown keys) checks both the config file and the config line.
YAML::Node to_yaml(const json& v, const std::string& key) {
  if (v.is_array()) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const auto& e : v) seq.push_back(to_yaml(e, key));
    return seq;
  }
  if (v.is_object()) throw LineError("config: '" + key + "' must not be an object");
  if (v.is_string()) return YAML::Node(v.get<std::string>());
  return YAML::Node(v.dump());  // numbers keep their round-trip text; true/false
}

// A trace line nests 2 levels deep (the object, its arrays). nlohmann's
// parser is iterative, but copying, comparing and dump()ing a value recurse
// once per level: a line of 100k '[' overflowed the stack (SIGSEGV, issue 17).
// Lines are checked before parsing; the limit leaves room for any extra keys.
constexpr std::size_t kMaxJsonDepth = 32;

// Nesting depth of a JSON text ([ and { outside strings), stopping as soon as
// it exceeds `limit`. Malformed text is the parser's business: this only
// bounds the depth the parser and the code after it will see.
std::size_t json_depth_exceeding(const std::string& text, std::size_t limit) {
  std::size_t depth = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return depth;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return 0;
}

json parse_line(const std::string& text) {
  if (json_depth_exceeding(text, kMaxJsonDepth) > 0)
    throw LineError("JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                    " levels (a trace line needs 2): refused before parsing");
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw LineError(std::string("not valid JSON (") + e.what() + ")");
  }
}

struct Detection {
  double t = 0.0;
  DroneId observer = 0;
  std::optional<DroneId> target;
  Eigen::Vector3d p_OT_O;
  Eigen::Matrix3d N_O;
};

class Replayer {
 public:
  explicit Replayer(const DriftFilterParams& p) : filter_(p) {}

  void odometry(double t, DroneId id, const Eigen::Vector3d& p, const Eigen::Vector4d& wxyz) {
    if (!filter_.has_drone(id)) filter_.add_drone(id);
    filter_.propagate(id, t, p);
    // Offline, the whole odometry is kept (raw: a zero quaternion stays and
    // makes that observer's detections invalid in the filter). Appending is
    // the usual case; an out-of-order line is inserted in place.
    auto& h = history_[id];
    PoseSample s;
    s.t = t;
    s.p_WB = p;
    s.q_WB = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    const auto it = std::upper_bound(h.begin(), h.end(), t, [](double t, const PoseSample& a) { return t < a.t; });
    h.insert(it, s);
  }

  void detection(const Detection& d) {
    if (!d.target) {
      if (!frame_.empty() && (frame_.front().observer != d.observer || frame_.front().t != d.t)) flush_frame();
      frame_.push_back(d);
      return;
    }
    flush_frame();
    RelativeMeasurement m;
    m.observer = d.observer;
    m.target = *d.target;
    m.p_OT_O = d.p_OT_O;
    m.N_O = d.N_O;
    PoseSample po, pt;
    if (!pose(d.observer, d.t, &po) || !pose(*d.target, d.t, &pt)) return;
    m.p_WO_vio = po.p_WB;
    m.q_WO_vio = po.q_WB;
    m.p_WT_vio = pt.p_WB;
    count(filter_.update(m).outcome);
  }

  void flush_frame() {
    if (frame_.empty()) return;
    const Detection& f = frame_.front();
    PoseSample po;
    if (!pose(f.observer, f.t, &po, frame_.size())) {
      frame_.clear();
      return;
    }
    std::vector<AssociationCandidate> cands;
    for (DroneId id : filter_.drone_ids()) {
      PoseSample p;
      if (id != f.observer && latest_at_or_before(id, f.t, &p)) cands.push_back({id, p.p_WB});
    }
    std::vector<AnonymousDetection> dets;
    for (const auto& d : frame_) dets.push_back({d.p_OT_O, d.N_O});
    const AssociationResult a = associate(filter_, f.observer, po.p_WB, po.q_WB, cands, dets);
    out_.rejected_unassociated += a.unassociated;
    for (std::size_t k = 0; k < frame_.size(); ++k) {
      if (!a.target[k]) continue;
      RelativeMeasurement m;
      m.observer = f.observer;
      m.target = *a.target[k];
      m.p_OT_O = frame_[k].p_OT_O;
      m.N_O = frame_[k].N_O;
      m.p_WO_vio = po.p_WB;
      m.q_WO_vio = po.q_WB;
      for (const auto& c : cands)
        if (c.id == m.target) m.p_WT_vio = c.p_WT_vio;
      count(filter_.update(m).outcome);
    }
    frame_.clear();
  }

  ReplayOutput finish() {
    flush_frame();
    out_.drones = filter_.drone_ids();
    out_.drift = filter_.state();
    out_.covariance = filter_.covariance();
    return out_;
  }

 private:
  bool latest_at_or_before(DroneId id, double t, PoseSample* out) const {
    const auto it = history_.find(id);
    if (it == history_.end()) return false;
    const auto& h = it->second;
    const auto hi = std::upper_bound(h.begin(), h.end(), t, [](double t, const PoseSample& a) { return t < a.t; });
    if (hi == h.begin()) return false;
    *out = *(hi - 1);
    return true;
  }

  // The pose of `id` at or before t. A drone with no odometry by then does
  // not exist yet for the filter: `n` rejections count as unknown_drone.
  bool pose(DroneId id, double t, PoseSample* out, std::size_t n = 1) {
    if (latest_at_or_before(id, t, out)) return true;
    out_.rejected_unknown_drone += n;
    return false;
  }

  void count(UpdateOutcome o) {
    switch (o) {
      case UpdateOutcome::kOk:
        ++out_.updates_applied;
        break;
      case UpdateOutcome::kGated: ++out_.rejected_gate; break;
      case UpdateOutcome::kUnknownDrone: ++out_.rejected_unknown_drone; break;
      case UpdateOutcome::kInvalid:
      case UpdateOutcome::kSameDrone: ++out_.rejected_invalid; break;
    }
  }

  DriftFilter filter_;
  std::map<DroneId, std::vector<PoseSample>> history_;  // sorted by t
  std::vector<Detection> frame_;
  ReplayOutput out_;
};

}  // namespace

nlohmann::json ReplayOutput::to_json() const {
  json j;
  j["drones"] = drones;
  json drift_rows = json::array();
  for (Eigen::Index k = 0; k + 2 < drift.size(); k += 3) drift_rows.push_back({drift[k], drift[k + 1], drift[k + 2]});
  j["drift"] = drift_rows;
  json cov = json::array();
  for (Eigen::Index r = 0; r < covariance.rows(); ++r)
    for (Eigen::Index c = 0; c < covariance.cols(); ++c) cov.push_back(covariance(r, c));
  j["covariance"] = cov;
  j["updates_applied"] = updates_applied;
  j["updates_rejected"] = {{"gate", rejected_gate},
                           {"invalid", rejected_invalid},
                           {"unknown_drone", rejected_unknown_drone},
                           {"unassociated", rejected_unassociated}};
  return j;
}

std::string ReplayError::to_string() const {
  return line == 0 ? message : "line " + std::to_string(line) + ": " + message;
}

ReplayResult replay(std::istream& trace, const YAML::Node& config_file, const std::string& config_owner) {
  ReplayResult res;
  std::vector<std::string> lines;
  for (std::string s; std::getline(trace, s);) lines.push_back(s);

  auto blank = [](const std::string& s) { return s.find_first_not_of(" \t\r") == std::string::npos; };
  std::size_t first = 0;
  while (first < lines.size() && blank(lines[first])) ++first;

  // Parameters: config file, overridden key by key by a config first line.
  YAML::Node merged = config_file && config_file.IsMap() ? YAML::Clone(config_file) : YAML::Node(YAML::NodeType::Map);
  bool has_config_line = false;
  if (first < lines.size()) {
    try {
      const json j = parse_line(lines[first]);
      if (j.is_object() && j.value("type", "") == "config") {
        has_config_line = true;
        for (const auto& [key, value] : j.items())
          if (key != "type") merged[key] = to_yaml(value, key);
      }
    } catch (const json::exception&) {
      // e.g. a non-string "type": reported below with the line's other checks
    } catch (const LineError& e) {
      res.error = ReplayError{first + 1, e.what()};
      return res;
    }
  }
  DriftFilterParams params;
  if (config_file && !config_file.IsNull() && !config_file.IsMap()) {
    res.error = ReplayError{0, config_owner + ": parameters must be a YAML map"};
    return res;
  }
  try {
    params = params::load<DriftFilterParams>(
        merged, has_config_line ? config_owner + " + trace config line" : config_owner);
  } catch (const params::ParamError& e) {
    res.error = ReplayError{has_config_line ? first + 1 : 0, e.what()};
    return res;
  }

  Replayer rp(params);
  for (std::size_t k = has_config_line ? first + 1 : first; k < lines.size(); ++k) {
    if (blank(lines[k])) continue;
    try {
      const json j = parse_line(lines[k]);
      if (!j.is_object()) throw LineError("expected a JSON object, got " + brief(j));
      const json& type = field(j, "type", "line");
      if (!type.is_string()) throw LineError("'type' must be a string");
      const std::string t = type.get<std::string>();
      if (t == "odometry") {
        const double time = number(j, "t", t);
        const DroneId id = drone_id(field(j, "drone", t), "drone", t);
        const Eigen::Vector3d p = numbers<3>(j, "position", t);
        const Eigen::Vector4d q = numbers<4>(j, "orientation", t);
        rp.odometry(time, id, p, q);
      } else if (t == "detection") {
        Detection d;
        d.t = number(j, "t", t);
        d.observer = drone_id(field(j, "observer", t), "observer", t);
        const auto it = j.find("target");
        if (it != j.end() && !(it->is_number_integer() && it->get<std::int64_t>() == -1))
          d.target = drone_id(*it, "target", t);
        d.p_OT_O = numbers<3>(j, "position_body", t);
        const Eigen::Matrix<double, 9, 1> c = numbers<9>(j, "covariance", t);
        for (int r = 0; r < 3; ++r)
          for (int col = 0; col < 3; ++col) d.N_O(r, col) = c[3 * r + col];
        rp.detection(d);
      } else if (t == "config") {
        throw LineError("a config line is only allowed as the first line");
      } else {
        throw LineError("unknown type '" + t + "' (expected odometry or detection)");
      }
    } catch (const LineError& e) {
      res.error = ReplayError{k + 1, e.what()};
      return res;
    } catch (const json::exception& e) {
      res.error = ReplayError{k + 1, e.what()};
      return res;
    }
  }
  res.output = rp.finish();
  return res;
}

}  // namespace swarmsight::estimation
