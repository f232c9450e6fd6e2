#pragma once
// Parameters of the drift_estimator component: the filter's and the pose
// history's own fields (flat keys, forwarded to their visit()) plus the
// component's rates and the wait for late states.
#include <string>

#include "swarmsight/common/params.hpp"
#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/estimation/drift_send_policy.hpp"
#include "swarmsight/estimation/leader_fusion.hpp"
#include "swarmsight/estimation/pose_history.hpp"

namespace swarmsight::components {

struct DriftEstimatorParams {
  estimation::DriftFilterParams filter;    ///< q_distance, q_time, gate_probability, initial_variance
  estimation::PoseHistoryParams history;   ///< max_age, capacity, future_tolerance
  estimation::VioResetParams vio_reset;    ///< vio_reset_jump_m, vio_reset_accel, vio_reset_variance
  estimation::DriftSendParams send;        ///< drift_tolerance_m, drift_sigma_tolerance, drift_refresh_s
  double drift_rate_hz = 10.0;     ///< [Hz] /swarm/drift at least this often (also after every update)
  double snapshot_rate_hz = 1.0;   ///< [Hz] /swarm/filter_snapshot (failover)
  /// [B/s] the snapshots' share of the radio at most (SnapshotPacer): the
  /// period grows with the snapshot's size, ∝ n². 0 = no cap.
  double snapshot_max_bytes_per_s = 2000.0;
  /// [s] a detection newer than a drone's newest state waits this long (component clock) for
  /// the states that bracket its image time, then is tried anyway (and counted too_new).
  double detection_wait_s = 0.3;
  int max_pending_frames = 64;     ///< [1] waiting detection frames kept; the oldest is tried when full
  /// [1] distinct drone ids kept (pose history, filter); a state of a new id
  /// beyond this is dropped (too_many_drones), so a peer inventing ids cannot
  /// grow the O(n²) filter without bound (docs/security.md).
  int max_drones = 256;
  /// [s] a state stamped further than this ahead of this container's clock
  /// is dropped (future_state): one far-future stamp of an honest drone's id
  /// would make all its real states "too old" for ever.
  double max_state_future_s = 1.0;
  /// Evaluation: publish, per fused anonymous frame, the drone each applied
  /// detection was associated with (/swarm/associations), so a simulator
  /// that knows the truth can score the association (`swarmsight launch`).
  /// Off on a real swarm: nobody there knows the truth, and it costs radio.
  bool publish_associations = false;
  /// Keep a /swarm/detections reader while not the leader too (a hot standby
  /// for detections). Off: only the leader subscribes, so the detection
  /// writers send each frame to one drift_estimator rather than to all n
  /// (radio: n − 1 fewer copies and acknowledgements per frame; latency: one
  /// datagram and one woken process per frame), at the price of the new
  /// leader's reader matching the writers after a failover (docs/networking.md,
  /// "Who subscribes to detections"). Standbys do not fuse detections either way.
  bool standby_detections = false;
  /// Measurement only (scripts/scale_study.py): a CSV file (`{id}` = drone id)
  /// that gets one line per drift estimate sent after a fused frame:
  /// leader_id, term, seq, the DDS source time of the newest fused frame, the
  /// send time, and that frame's Fast DDS reception and executor take times
  /// (-1 when it was not the last frame received) (system time [s]). "" = off.
  std::string latency_trace;

  template <class V>
  void visit(V& v) {
    filter.visit(v);
    history.visit(v);
    vio_reset.visit(v);
    send.visit(v);
    v("drift_rate_hz", drift_rate_hz, "Hz", "drift estimates published at least this often",
      params::range(0.1, 1000));
    v("snapshot_rate_hz", snapshot_rate_hz, "Hz", "filter snapshots published per second (failover)",
      params::range(0.01, 100));
    v("snapshot_max_bytes_per_s", snapshot_max_bytes_per_s, "B/s",
      "filter snapshots put at most this many bytes per second on the radio (period grows with n^2; 0 = no cap)",
      params::non_negative());
    v("detection_wait_s", detection_wait_s, "s",
      "how long a detection newer than the states waits for the states around its image time",
      params::range(0, 10));
    v("max_pending_frames", max_pending_frames, "1", "detection frames kept waiting at most",
      params::range(1, 100000));
    v("max_drones", max_drones, "1", "distinct drone ids kept in the pose history and the filter",
      params::range(1, 100000));
    v("max_state_future_s", max_state_future_s, "s",
      "a state stamped further ahead of this container's clock is dropped", params::positive());
    v("publish_associations", publish_associations, "",
      "evaluation: publish the association of each fused anonymous frame on /swarm/associations");
    v("standby_detections", standby_detections, "",
      "subscribe to /swarm/detections while not the leader too (off: only the leader's reader exists, so "
      "detections travel to one drone; a new leader matches the writers after a failover)");
    v("latency_trace", latency_trace, "",
      "measurement: CSV of the drift estimates sent after a fused frame ({id} = drone id; empty = off; stops at "
      "256 MiB, lines past it or after a failed write counted as latency_trace_dropped)");
  }
};

}  // namespace swarmsight::components
