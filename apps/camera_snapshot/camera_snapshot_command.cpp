// `swarmsight camera-snapshot`: renders one camera frame in a random forest
// with a few drones ahead, runs the classical detector on it and writes
// depth (16-bit PNG, mm), gray, and an overlay with the boxes; prints the
// detections against the truth. For looking at what the simulator and the
// detector do; no DDS.
#include <cstdio>
#include <memory>
#include <random>
#include <string>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "swarmsight/apps/cli.hpp"
#include "swarmsight/perception/camera_renderer.hpp"
#include "swarmsight/perception/classical_box_detector.hpp"
#include "swarmsight/perception/drone_detector.hpp"

namespace {

using namespace swarmsight::perception;

int run_camera_snapshot(int argc, char** argv) {
  CLI::App app{"Render one simulated depth + gray frame and run the drone detector on it"};
  std::string out = ".";
  int seed = 1, drones = 3;
  double yaw = 0.0;
  app.add_option("--out", out, "output directory (must exist)");
  app.add_option("--seed", seed, "forest, placement and noise seed");
  app.add_option("--drones", drones, "other drones placed 1-4 m ahead")->check(CLI::Range(0, 20));
  app.add_option("--yaw", yaw, "observer yaw [rad]");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  const Eigen::Vector3d p_WB(20.0, 0.0, 1.5);
  const Eigen::Matrix3d R_WB = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::mt19937_64 rng(static_cast<uint64_t>(seed));
  std::uniform_real_distribution<double> ux(1.0, 4.0), uy(-1.5, 1.5), uz(-0.3, 0.3);
  Scene scene;
  scene.drones.push_back({0, p_WB, R_WB, {0.15, 0.15, 0.05}});
  std::vector<Eigen::Vector3d> keep = {p_WB};
  for (int i = 1; i <= drones; ++i) {
    const Eigen::Vector3d p = p_WB + R_WB * Eigen::Vector3d(ux(rng), uy(rng), uz(rng));
    scene.drones.push_back({i, p, Eigen::Matrix3d::Identity(), {0.15, 0.15, 0.05}});
    keep.push_back(p);
  }
  scene.trees = random_forest(ForestSpec{}, static_cast<uint64_t>(seed), keep);

  CameraSimParams cp;
  cp.seed = seed;
  CameraRenderer renderer(cp, CameraMount{});
  const RenderedFrame f = renderer.render(scene, 0, p_WB, R_WB);
  DroneDetector detector(DroneDetectorParams{}, CameraMount{}, std::make_unique<ClassicalBoxDetector>());
  const FrameResult r = detector.process(f.depth_m, f.gray, renderer.intrinsics());
  std::vector<Detection> dets = r.detections;
  attach_true_ids(dets, f.drone_id);

  cv::Mat overlay;
  cv::cvtColor(f.gray, overlay, cv::COLOR_GRAY2BGR);
  std::printf("%zu detection(s)\n", dets.size());
  for (const Detection& d : dets) {
    cv::rectangle(overlay, cv::Rect(d.box.x, d.box.y, d.box.width, d.box.height), cv::Scalar(0, 0, 255), 1);
    std::printf("  id %d  p_BT_B = (%.3f, %.3f, %.3f) m", d.target_id, d.p_BT_B.x(), d.p_BT_B.y(), d.p_BT_B.z());
    if (d.target_id > 0) {
      const Eigen::Vector3d truth = R_WB.transpose() * (scene.drones[d.target_id].p_WD - p_WB);
      std::printf("  truth (%.3f, %.3f, %.3f)  error %.3f m", truth.x(), truth.y(), truth.z(),
                  (d.p_BT_B - truth).norm());
    }
    std::printf("\n");
  }
  const bool ok = cv::imwrite(out + "/depth_mm.png", depth_to_mm(f.depth_m)) &&
                  cv::imwrite(out + "/gray.png", f.gray) && cv::imwrite(out + "/overlay.png", overlay);
  if (!ok) {
    std::fprintf(stderr, "swarmsight camera-snapshot: cannot write images to '%s'\n", out.c_str());
    return 1;
  }
  std::printf("wrote %s/{depth_mm,gray,overlay}.png\n", out.c_str());
  return 0;
}

}  // namespace

SWARMSIGHT_REGISTER_COMMAND_AS(camera_snapshot, "camera-snapshot",
                               "render a simulated camera frame and run the drone detector on it",
                               run_camera_snapshot);
