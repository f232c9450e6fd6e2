// FAKE component, for the yaw_planner integration tests only (never installed
// in lib/swarmsight): stands in for the drift_estimator by putting a
// SharedDriftFilter on the container blackboard with two drones at fixed VIO
// positions and yaws, zero drift and a large per-axis drift variance (so the
// pair's tr_ij is far above the planner's threshold). Their `latest` stamps
// are refreshed every 0.1 s so the planner sees them as fresh.
#include "swarmsight/estimation/shared_filter.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::fakes {

using namespace swarmsight::runtime;

struct FakeFilterParams {
  int id_a = 1, id_b = 2;
  std::array<double, 3> p_a{0.0, 0.0, 1.0}, p_b{2.0, 0.0, 1.0};  ///< [m] VIO positions
  double yaw_a = 0.0, yaw_b = 0.0;                             ///< [rad]
  double variance = 0.1;                                       ///< [m²] per axis, per drone

  template <class V>
  void visit(V& v) {
    v("id_a", id_a, "1", "first drone", params::range(1, 1000000));
    v("id_b", id_b, "1", "second drone", params::range(1, 1000000));
    v("p_a", p_a, "m", "VIO position of the first drone");
    v("p_b", p_b, "m", "VIO position of the second drone");
    v("yaw_a", yaw_a, "rad", "yaw of the first drone");
    v("yaw_b", yaw_b, "rad", "yaw of the second drone");
    v("variance", variance, "m^2", "per-axis drift variance of each drone", params::non_negative());
  }
};

class FakeDriftFilter : public Component {
 public:
  explicit FakeDriftFilter(ComponentContext ctx) : Component(std::move(ctx)) {
    p_ = load_params<FakeFilterParams>();
    shared_ = std::make_shared<estimation::SharedDriftFilter>();
    shared_->filter.add_drone(p_.id_a, p_.variance);
    shared_->filter.add_drone(p_.id_b, p_.variance);
    refresh();
    share(estimation::kSharedDriftFilter, shared_, "estimation::SharedDriftFilter");
    create_timer(0.1, [this] { refresh(); });
  }

 private:
  void refresh() {
    std::lock_guard<std::mutex> lock(shared_->mu);
    auto& a = shared_->latest[p_.id_a];
    a.t = now();
    a.p_WB_vio = {p_.p_a[0], p_.p_a[1], p_.p_a[2]};
    a.yaw = a.flight_yaw = p_.yaw_a;
    auto& b = shared_->latest[p_.id_b];
    b.t = now();
    b.p_WB_vio = {p_.p_b[0], p_.p_b[1], p_.p_b[2]};
    b.yaw = b.flight_yaw = p_.yaw_b;
  }
  FakeFilterParams p_;
  std::shared_ptr<estimation::SharedDriftFilter> shared_;
};

}  // namespace swarmsight::fakes

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::fakes::FakeDriftFilter, "fake_drift_filter")
