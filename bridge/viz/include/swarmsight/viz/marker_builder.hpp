#pragma once
// Pure marker building for the viz bridge (no DDS): swarm states, drift
// estimates and observation tasks in, one visualization_msgs/MarkerArray out.
//
// Every marker is in one world frame (`frame_id`, default "swarm/odom"): the
// drones' VIO worlds W = drone_<id>/odom all start aligned (DESIGN.md,
// "Frames"), so the shared frame is their common W.
//
//   ns "swarmsight/ellipsoid"  id = drone id   SPHERE  95% confidence ellipsoid of the corrected
//                                                      position p = p_vio − d̂ (χ²(3) = 7.815, 3-D)
//   ns "swarmsight/label"      id = drone id   TEXT_VIEW_FACING  "drone_<id>" above it
//   ns "swarmsight/task"       id = task id    ARROW   observer → target while the task is open;
//                                                      DELETE once when it is done/rejected/aborted
//   ns "swarmsight/formation"  id = 0          LINE_LIST  every pair closer than link_range
//
// Every ADD has `lifetime`, so markers of a drone that went silent (or of a
// bridge that stopped) vanish from rviz2 by themselves.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <set>
#include <string>

#include "swarmsight/common/params.hpp"
#include "swarmsight/msgs.hpp"

namespace swarmsight::viz {

struct VizParams {
  std::string frame_id = "swarm/odom";
  double rate_hz = 5.0;         ///< [Hz] MarkerArray rate
  double lifetime_s = 1.0;      ///< [s] marker lifetime (> 1/rate_hz)
  double stale_after_s = 1.0;   ///< [s] a drone whose last state is older is not drawn
  double chi2 = 7.815;          ///< χ²(3 dof, 95%): 3-D ellipsoid of the 3×3 position covariance
  double link_range = 4.5;      ///< [m] formation lines between drones closer than this
  double task_timeout_s = 3.0;  ///< [s] after turn + hold: an open task with no status is dropped
  double label_height = 0.6;    ///< [m] text above the drone

  template <class V>
  void visit(V& v) {
    v("frame_id", frame_id, "", "world frame of every marker (the shared VIO world)");
    v("rate_hz", rate_hz, "Hz", "marker array rate", params::range(0.1, 100));
    v("lifetime_s", lifetime_s, "s", "marker lifetime: stale markers vanish", params::range(0.05, 60));
    v("stale_after_s", stale_after_s, "s", "drones silent this long are not drawn", params::range(0.05, 60));
    v("chi2", chi2, "1", "chi-square quantile of the ellipsoid (7.815 = 95% in 3-D)", params::range(0.01, 100));
    v("link_range", link_range, "m", "formation lines between drones closer than this", params::range(0, 1000));
    v("task_timeout_s", task_timeout_s, "s", "open task without status dropped after turn+hold+this",
      params::range(0, 600));
    v("label_height", label_height, "m", "label above the drone", params::range(0, 10));
  }
  void check(params::Validator& v) const {
    if (lifetime_s * rate_hz < 1.0)
      v.fail_rule("lifetime_s", std::to_string(lifetime_s), ">= 1 / rate_hz (markers would blink)");
  }
};

/// A confidence ellipsoid: semi-axes along the columns of R_WE (right-handed).
struct Ellipsoid {
  Eigen::Vector3d semi_axes;  ///< [m] sqrt(χ² λ_k), eigenvalues ascending
  Eigen::Quaterniond q_WE;    ///< orientation of the principal axes in W
};
/// Eigen-decomposition of a symmetric PSD covariance P [m²]: semi-axis k = sqrt(χ² λ_k)
/// along eigenvector k. Returns false for NaN/Inf, asymmetric or indefinite P.
bool confidence_ellipsoid(const Eigen::Matrix3d& P, double chi2, Ellipsoid* out);

/// What a drop means for the caller's counters.
enum class Input { kOk, kNonFinite, kBadCovariance, kStale };
const char* to_string(Input i);

class MarkerBuilder {
 public:
  explicit MarkerBuilder(VizParams p) : p_(std::move(p)) {}

  Input on_state(const swarmsight_msgs::msg::DroneState& s, double now);
  /// Replaces the drift of every drone listed (an estimate lists the whole swarm).
  Input on_drift(const swarmsight_msgs::msg::DriftEstimate& d);
  void on_task(const swarmsight_msgs::msg::ObservationTask& t, double now);
  void on_task_status(const swarmsight_msgs::msg::TaskStatus& s);

  /// Markers at time `now` [s]; consumes pending DELETEs.
  visualization_msgs::msg::MarkerArray build(double now);

  size_t open_tasks() const;

 private:
  struct Drone {
    Eigen::Vector3d p_vio = Eigen::Vector3d::Zero();
    double stamp = 0.0;  ///< when we received it (our clock)
    bool have_drift = false;
    Eigen::Vector3d drift = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    Eigen::Vector3d corrected() const { return p_vio - drift; }
  };
  struct Task {
    uint32_t observer = 0, target = 0;
    double deadline = 0.0;  ///< our clock: dropped (DELETE) after this without a final status
    bool finished = false;  ///< final status seen: DELETE pending
  };
  visualization_msgs::msg::Marker base(const std::string& ns, int32_t id, double now) const;

  VizParams p_;
  std::map<uint32_t, Drone> drones_;
  std::map<uint64_t, Task> tasks_;
  /// Ids whose final status was seen (a task message arriving after its status is not drawn).
  static constexpr size_t kFinishedMemory = 1024;
  std::set<uint64_t> finished_ids_;
};

/// Marker id of a task (Marker ids are int32).
inline int32_t task_marker_id(uint64_t task_id) { return static_cast<int32_t>(task_id & 0x7fffffffu); }

}  // namespace swarmsight::viz
