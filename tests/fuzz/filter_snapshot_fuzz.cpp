// Fuzz harness: restoring the drift filter from a swarmsight_msgs/FilterSnapshot
// (drift_estimator_component.cpp import_best -> snapshot_msg.hpp from_msg ->
// DriftFilter::import_snapshot), as a new leader does with what the last one
// published. Sequences of any lengths (wrong dimensions, n up to 40 drones),
// any numbers, duplicate ids. A refused snapshot must leave the filter as it
// was; an accepted one must give a finite, symmetric filter that round-trips
// and keeps working (propagate + update).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "msg_fill.hpp"
#include "swarmsight/estimation/snapshot_msg.hpp"

namespace se = swarmsight::estimation;
using swarmsight::fuzz::FuzzInput;

namespace {

template <class T, class F>
std::vector<T> fill_seq(FuzzInput& in, std::size_t expected, F value) {
  // Mostly the right length (so the deep checks run), sometimes any.
  std::size_t n = expected;
  if (in.u8() % 4 == 0) n = in.range<std::size_t>(0, 2 * expected + 3);
  std::vector<T> v;
  v.reserve(n);
  for (std::size_t i = 0; i < n; ++i) v.push_back(value());
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  swarmsight_msgs::msg::FilterSnapshot m;
  m.leader_id(in.raw<std::uint32_t>());
  m.leader_term(in.raw<std::uint64_t>());
  m.seq(in.raw<std::uint64_t>());
  const std::size_t n = in.range<std::size_t>(0, 40);
  m.drone_ids(fill_seq<std::uint32_t>(in, n, [&] { return in.flag() ? in.raw<std::uint32_t>() : in.range<std::uint32_t>(0, 8); }));
  m.drift(fill_seq<double>(in, 3 * n, [&] { return in.number(); }));
  const std::size_t d = 3 * n;
  const bool diag_only = in.flag();  // a plausible P: positive diagonal, zero elsewhere
  std::size_t row = 0, col = 0;
  m.covariance_upper(fill_seq<double>(in, d * (d + 1) / 2, [&] {
    const bool on_diag = row == col;
    if (++col == d) col = ++row;
    if (diag_only) return on_diag ? std::abs(in.number()) + 0.01 : 0.0;
    return in.number();
  }));
  m.last_time(fill_seq<double>(in, n, [&] { return in.number(); }));
  m.last_position(fill_seq<double>(in, 3 * n, [&] { return in.number(); }));
  m.counters(fill_seq<std::uint64_t>(in, swarmsight::components::kSnapshotCounterNames.size(),
                                     [&] { return in.raw<std::uint64_t>(); }));

  se::DriftFilter filter;
  filter.add_drone(100);
  const Eigen::VectorXd x_before = filter.state();
  const Eigen::MatrixXd P_before = filter.covariance();

  std::string error;
  const auto s = swarmsight::components::from_msg(m, error);
  if (!s) {
    if (error.empty()) __builtin_trap();
    return 0;
  }
  const auto st = filter.import_snapshot(*s);
  if (!st.ok()) {
    // Refused: unchanged.
    if (st.detail().empty() || filter.state() != x_before || filter.covariance() != P_before) __builtin_trap();
    return 0;
  }
  const Eigen::MatrixXd P = filter.covariance();
  if (!filter.state().allFinite() || !P.allFinite() || !(P - P.transpose()).isZero(0.0)) __builtin_trap();
  if (filter.size() != s->drone_ids.size()) __builtin_trap();
  // Round trip through the message.
  swarmsight_msgs::msg::FilterSnapshot back;
  swarmsight::components::to_msg(filter.export_snapshot(), back);
  std::string error2;
  if (!swarmsight::components::from_msg(back, error2)) __builtin_trap();
  // Keeps working: one propagation and one update between the first two drones.
  if (filter.size() >= 2) {
    const auto ids = filter.drone_ids();
    filter.propagate(ids[0], 1e3, Eigen::Vector3d(in.number(), in.number(), in.number()));
    se::RelativeMeasurement rm;
    rm.observer = ids[0];
    rm.target = ids[1];
    rm.p_OT_O = Eigen::Vector3d(in.number(), in.number(), in.number());
    rm.N_O = Eigen::Matrix3d::Identity() * 0.04;
    filter.update(rm);
    if (!filter.state().allFinite() || !filter.covariance().allFinite()) __builtin_trap();
  }
  return 0;
}
