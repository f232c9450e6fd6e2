// Measures the image pipeline's detection error (render -> classical boxes ->
// depth rule) per range, the data behind the defaults of DepthRuleParams
// (surface_to_centre, depth_bias_k) and DetectionNoiseModel. Prints, per
// range, the mean and std of the error along the ray and perpendicular to it.
//   build-*/bin/calibrate_detection_noise [samples per range]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "swarmsight/perception/camera_renderer.hpp"
#include "swarmsight/perception/classical_box_detector.hpp"
#include "swarmsight/perception/drone_detector.hpp"

using namespace swarmsight::perception;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 200;
  DroneDetectorParams dp;
  dp.depth_rule.surface_to_centre = argc > 2 ? std::atof(argv[2]) : dp.depth_rule.surface_to_centre;
  dp.depth_rule.depth_bias_k = argc > 3 ? std::atof(argv[3]) : dp.depth_rule.depth_bias_k;
  std::printf("surface_to_centre %.4f depth_bias_k %.4f\n", dp.depth_rule.surface_to_centre,
              dp.depth_rule.depth_bias_k);
  std::printf("range  found  mean_u  mean_v  mean_ray   std_u   std_v  std_ray  (m; u,v,ray in C)  std_u_px std_v_px\n");
  CameraSimParams cp;
  CameraRenderer renderer(cp, CameraMount{});
  const CameraIntrinsics K = renderer.intrinsics();
  DroneDetector det(dp, CameraMount{}, std::make_unique<ClassicalBoxDetector>());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), yaw(-3.14159, 3.14159);
  const Eigen::Vector3d p_WB(0.0, 0.0, 1.5);
  for (double range : {0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5}) {
    std::vector<Eigen::Vector3d> e;
    int found = 0;
    for (int i = 0; i < n; ++i) {
      Scene s;
      s.ground = false;
      const double lat = jitter(rng) * range * 0.6, up = jitter(rng) * range * 0.3;
      const Eigen::Vector3d p_WT(range, lat, 1.5 + up);
      s.drones.push_back({0, p_WB, Eigen::Matrix3d::Identity(), {0.15, 0.15, 0.05}});
      s.drones.push_back({1, p_WT, Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                          {0.15, 0.15, 0.05}});
      const RenderedFrame f = renderer.render(s, 0, p_WB, Eigen::Matrix3d::Identity());
      const FrameResult r = det.process(f.depth_m, f.gray, K);
      if (r.detections.size() != 1) continue;
      ++found;
      const Eigen::Vector3d p_CT_C = CameraMount{}.R_BC.transpose() * (p_WT - p_WB - CameraMount{}.p_BC);
      const Eigen::Matrix3d B = DetectionNoiseModel::ray_basis_C(p_CT_C);
      e.push_back(B.transpose() * (r.detections[0].p_CT_C - p_CT_C));
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero(), var = Eigen::Vector3d::Zero();
    for (const auto& x : e) mean += x;
    mean /= std::max<size_t>(1, e.size());
    for (const auto& x : e) var += (x - mean).cwiseAbs2();
    var /= std::max<size_t>(1, e.size() - 1);
    const Eigen::Vector3d sd = var.cwiseSqrt();
    std::printf("%5.2f  %4d/%d  %+.4f %+.4f %+.4f   %.4f  %.4f  %.4f   %.3f %.3f\n", range, found, n, mean.x(),
                mean.y(), mean.z(), sd.x(), sd.y(), sd.z(), sd.x() * K.fx / range, sd.y() * K.fy / range);
  }
}
