// Fuzz harness: the leader's intake of swarmsight_msgs/DroneState and
// DetectionArray (drift_estimator_component.cpp on_state / on_detections ->
// fusion_msg.hpp -> LeaderFusion). The input is a sequence of messages with
// any field values (NaN, ±inf, huge, unknown/negative ids, stamps far off,
// any number of detections, duplicate targets) and any arrival times. After
// every message the filter must hold only finite numbers and a symmetric
// covariance; the pending queue stays within max_pending_frames.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <iostream>

#include "swarmsight/estimation/fusion_msg.hpp"
#include "msg_fill.hpp"

namespace se = swarmsight::estimation;
using swarmsight::fuzz::FuzzInput;

namespace {

swarmsight_msgs::msg::DroneState fill_state(FuzzInput& in, std::int32_t sec) {
  swarmsight_msgs::msg::DroneState m;
  m.header().stamp(swarmsight::fuzz::fill_time(in, sec));
  m.drone_id(in.flag() ? in.raw<std::uint32_t>() : in.range<std::uint32_t>(0, 4));
  m.seq(in.raw<std::uint64_t>());
  m.pose().position(swarmsight::fuzz::fill_point(in));
  auto& q = m.pose().orientation();
  if (in.flag()) {
    q.w(in.number()); q.x(in.number()); q.y(in.number()); q.z(in.number());
  }  // else identity (the IDL default w = 1)
  m.velocity().x(in.number());
  m.velocity().y(in.number());
  m.velocity().z(in.number());
  m.yaw(in.number());
  m.flight_yaw(in.number());
  return m;
}

swarmsight_msgs::msg::DetectionArray fill_detections(FuzzInput& in, std::int32_t sec) {
  swarmsight_msgs::msg::DetectionArray m;
  m.header().stamp(swarmsight::fuzz::fill_time(in, sec));
  m.observer_id(in.flag() ? in.raw<std::uint32_t>() : in.range<std::uint32_t>(0, 4));
  m.seq(in.raw<std::uint64_t>());
  const std::size_t n = in.flag() ? in.range<std::size_t>(0, 300) : in.range<std::size_t>(0, 6);
  for (std::size_t k = 0; k < n && !in.empty(); ++k) {
    swarmsight_msgs::msg::Detection d;
    d.target_id(in.flag() ? in.raw<std::int32_t>() : in.range<std::int32_t>(-2, 4));
    d.position_body(swarmsight::fuzz::fill_point(in));
    std::array<double, 9> N{0.04, 0, 0, 0, 0.04, 0, 0, 0, 0.04};
    if (in.flag())
      for (auto& v : N) v = in.number();
    d.covariance(N);
    d.confidence(static_cast<float>(in.number()));
    m.detections().push_back(d);
  }
  // The anonymous detections of a big frame are all copies of few values, so
  // association sees ties as a real crowded frame would.
  return m;
}

bool consistent(const se::DriftFilter& f) {
  const Eigen::MatrixXd P = f.covariance();
  bool ok = f.state().allFinite() && P.allFinite() && (P - P.transpose()).isZero(0.0);
  for (Eigen::Index i = 0; i < P.rows(); ++i) ok = ok && P(i, i) >= 0.0;
  if (!ok && std::getenv("FUZZ_VERBOSE")) {
    Eigen::IOFormat fmt(Eigen::FullPrecision);
    std::cerr << "inconsistent filter, x = " << f.state().transpose().format(fmt) << "\nP =\n" << P.format(fmt) << "\n";
  }
  return ok;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  se::LeaderFusionParams params;
  params.max_pending_frames = 8;
  se::LeaderFusion fusion(params);
  se::DriftFilter filter;
  const bool leader = in.flag();
  double now = 10.0;
  const std::int32_t sec = 10;
  for (int op = 0; op < 48 && !in.empty(); ++op) {
    se::FusionReport r;
    switch (in.u8() % 4) {
      case 0:
      case 1: {
        const auto m = fill_state(in, sec);
        fusion.on_state(swarmsight::components::fusion_state(m), leader ? &filter : nullptr, r);
        if (leader) fusion.process_pending(now, filter, r);
        break;
      }
      case 2: {
        if (!leader) break;  // the component ignores detections when not the leader
        const auto m = fill_detections(in, sec);
        fusion.on_detections(swarmsight::components::fusion_frame(m), now, filter, r);
        break;
      }
      default: {
        now += in.flag() ? in.number() : 0.01 * in.range<int>(0, 100);  // caller's clock, any value
        if (leader) fusion.process_pending(now, filter, r);
        break;
      }
    }
    if (std::getenv("FUZZ_VERBOSE")) {
      std::cerr << "op " << op << ": updates " << r.updates_applied << ", drops";
      for (const auto& d : r.drops) std::cerr << " [" << d.reason << ": " << d.detail << "]";
      std::cerr << "\n";
    }
    for (const auto& d : r.drops)
      if (d.reason.empty()) __builtin_trap();
    if (fusion.pending_frames() > static_cast<std::size_t>(params.max_pending_frames)) __builtin_trap();
    if (!consistent(filter)) __builtin_trap();
  }
  se::FusionReport r;
  fusion.flush_pending(filter, r);
  if (!consistent(filter)) __builtin_trap();
  return 0;
}
