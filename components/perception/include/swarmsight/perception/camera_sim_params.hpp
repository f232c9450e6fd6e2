#pragma once
// Parameters of the camera_sim DDS component: which drone it renders for,
// the world (scenario + seed), the output encoding, the truth-age rule, and
// the renderer's CameraSimParams (rate_hz, width, height, fx ... noise). One
// flat YAML map, one visit(). The renderer's own noise `seed` is listed as
// `noise_seed` here, because `seed` is the scenario (forest) seed.
#include <array>
#include <cstring>
#include <string>
#include <utility>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/camera_renderer.hpp"

namespace swarmsight::perception {

namespace detail {
/// Forwards a visit with one key renamed (lets a nested struct's field list be reused).
template <class V>
struct RenameKey {
  V& v;
  const char* from;
  const char* to;
  template <class T, class... Rest>
  void operator()(const char* key, T& value, Rest&&... rest) {
    v(std::strcmp(key, from) == 0 ? to : key, value, std::forward<Rest>(rest)...);
  }
};
}  // namespace detail

struct CameraSimComponentParams {
  int drone = 0;              ///< the drone rendered for (topics /drone_<drone>/camera/...)
  std::string scenario;       ///< scenario YAML whose forest is rendered; "" = no trees (drones and ground only)
  int seed = 0;               ///< forest seed; 0 = the scenario's `seed`
  std::string encoding = "16UC1";  ///< depth encoding: 16UC1 [mm] (RealSense) or 32FC1 [m]
  double truth_max_age = 0.2;  ///< [s] sim time: own truth older than this renders nothing; others are not drawn
  std::array<double, 3> drone_semi_axes{0.15, 0.15, 0.05};  ///< [m] drone spheroid (0.3 m wide, 0.1 m tall)
  bool ground = true;         ///< render the ground plane z = 0
  /// Renderer parameters; `seed` here is the noise seed (key noise_seed, 0 = 1000 + drone).
  CameraSimParams sim = [] {
    CameraSimParams p;
    p.seed = 0;
    return p;
  }();

  template <class V>
  void visit(V& v) {
    v("drone", drone, "1", "id of the drone this camera belongs to (topics /drone_<drone>/camera/...)",
      params::range(0, 100000));
    v("scenario", scenario, "", "scenario YAML whose seeded forest is rendered (\"\" = no trees)");
    v("seed", seed, "1", "forest seed (0 = the scenario's seed)", params::range(0, 2147483647));
    v("encoding", encoding, "", "depth image encoding", params::one_of({"16UC1", "32FC1"}));
    v("truth_max_age", truth_max_age, "s",
      "own truth older than this (sim time) renders no frame; other drones this far from it are not drawn",
      params::positive());
    v("drone_semi_axes", drone_semi_axes, "m", "semi-axes of the drone spheroids (body x, y, z)",
      params::open_range(0.0, 10.0));
    v("ground", ground, "", "render the ground plane z = 0");
    detail::RenameKey<V> renamed{v, "seed", "noise_seed"};
    sim.visit(renamed);
  }
  void check(params::Validator& v) const { sim.check(v); }

  /// The renderer's parameters with the noise seed resolved (0 -> 1000 + drone).
  CameraSimParams renderer_params() const {
    CameraSimParams p = sim;
    if (p.seed == 0) p.seed = 1000 + drone;
    return p;
  }
};

}  // namespace swarmsight::perception
