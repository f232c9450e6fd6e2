#include "swarmsight/perception/detector_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

namespace swarmsight::perception {
namespace {

Eigen::Matrix3d rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Pixel count and bounding box of `id` in a drone-id mask.
struct MaskStats {
  int count = 0;
  int u0 = 0, v0 = 0, u1 = -1, v1 = -1;  // inclusive
};
MaskStats mask_stats(const cv::Mat& mask, int id) {
  MaskStats s;
  s.u0 = mask.cols;
  s.v0 = mask.rows;
  for (int v = 0; v < mask.rows; ++v) {
    const int32_t* row = mask.ptr<int32_t>(v);
    for (int u = 0; u < mask.cols; ++u) {
      if (row[u] != id) continue;
      ++s.count;
      s.u0 = std::min(s.u0, u);
      s.u1 = std::max(s.u1, u);
      s.v0 = std::min(s.v0, v);
      s.v1 = std::max(s.v1, v);
    }
  }
  return s;
}

}  // namespace

double DatasetBox::azimuth() const { return std::atan2(p_CT_C.x(), p_CT_C.z()); }
double DatasetBox::elevation() const { return std::atan2(p_CT_C.y(), std::hypot(p_CT_C.x(), p_CT_C.z())); }

uint64_t dataset_frame_seed(uint64_t base_seed, int index) {
  return base_seed * 1000003ull + static_cast<uint64_t>(index) + 1ull;
}

std::string dataset_split(const DatasetParams& p, int index) {
  const int r = index % p.val_every;
  if (r == p.val_every - 1) return "test";
  if (r == p.val_every - 2) return "val";
  return "train";
}

DatasetScene make_dataset_scene(const DatasetParams& p, uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  DatasetScene out;
  out.p_WB = {uni(10.0, 90.0), uni(-5.0, 5.0), uni(0.8, 2.2)};
  out.R_WB = rpy(uni(-0.12, 0.12), uni(-0.12, 0.12), uni(-M_PI, M_PI));
  const CameraMount mount = p.camera.camera.mount();
  const Eigen::Matrix3d R_WC = out.R_WB * mount.R_BC;
  const Eigen::Vector3d p_WC = out.p_WB + out.R_WB * mount.p_BC;

  Scene& s = out.scene;
  s.ground = true;
  s.drones.push_back({0, out.p_WB, out.R_WB, {0.15, 0.15, 0.05}});
  const int n = std::uniform_int_distribution<int>(p.min_drones, p.max_drones)(rng);
  std::vector<Eigen::Vector3d> keep = {out.p_WB};
  for (int k = 0; k < n; ++k) {
    // Up to 20 tries for a position apart from the others and above the ground.
    for (int attempt = 0; attempt < 20; ++attempt) {
      const double r = uni(p.min_range, p.max_range), az = uni(-p.max_azimuth, p.max_azimuth),
                   el = uni(-p.max_elevation, p.max_elevation);
      const Eigen::Vector3d p_C(r * std::sin(az) * std::cos(el), r * std::sin(el), r * std::cos(az) * std::cos(el));
      const Eigen::Vector3d p_W = p_WC + R_WC * p_C;
      const Eigen::Matrix3d R_WD = rpy(uni(-0.15, 0.15), uni(-0.15, 0.15), uni(-M_PI, M_PI));
      bool ok = p_W.z() > 0.2;
      for (const auto& q : keep) ok = ok && (q - p_W).norm() > 0.4;
      if (!ok) continue;
      s.drones.push_back({static_cast<int>(s.drones.size()), p_W, R_WD, {0.15, 0.15, 0.05}});
      keep.push_back(p_W);
      break;
    }
  }
  ForestSpec f;
  const double h = p.forest_half_size;
  f.x_min = out.p_WB.x() - h;
  f.x_max = out.p_WB.x() + h;
  f.y_min = out.p_WB.y() - h;
  f.y_max = out.p_WB.y() + h;
  f.r_min = 0.1;
  f.r_max = 0.3;
  f.clearance = 0.4;
  f.n_trees = static_cast<int>(std::lround(uni(p.min_trees_per_m2, p.max_trees_per_m2) * 4.0 * h * h));
  s.trees = random_forest(f, seed ^ 0x9e3779b97f4a7c15ull, keep);
  // Random trees 0.4 m clear of the drones rarely stand in a sight line of
  // at most 4.5 m: with probability occluder_probability a trunk is put next
  // to the line camera -> drone, so partly hidden drones are common enough
  // to learn and to measure.
  for (size_t k = 1; k < s.drones.size(); ++k) {
    if (uni(0.0, 1.0) >= p.occluder_probability) continue;
    const Eigen::Vector2d c(p_WC.x(), p_WC.y()), d(s.drones[k].p_WD.x(), s.drones[k].p_WD.y());
    const Eigen::Vector2d along = d - c;
    if (along.norm() < 0.8) continue;
    const Eigen::Vector2d side = Eigen::Vector2d(-along.y(), along.x()).normalized();
    const double r = uni(0.08, 0.25);
    const Eigen::Vector2d q = c + uni(0.3, 0.8) * along + uni(-1.0, 1.0) * (r + 0.15) * side;
    bool ok = true;
    for (const auto& o : keep) ok = ok && std::hypot(o.x() - q.x(), o.y() - q.y()) > r + 0.25;
    if (ok) s.trees.push_back({q.x(), q.y(), r, 0.0, f.height});
  }
  return out;
}

std::vector<DatasetBox> boxes_from_mask(const cv::Mat& drone_id, const std::vector<cv::Mat>& solo_masks,
                                        const std::vector<int>& solo_ids, const DatasetParams& p) {
  std::vector<DatasetBox> out;
  for (size_t k = 0; k < solo_ids.size(); ++k) {
    const MaskStats vis = mask_stats(drone_id, solo_ids[k]);
    if (vis.count < p.min_visible_px) continue;
    const MaskStats solo = mask_stats(solo_masks[k], solo_ids[k]);
    DatasetBox b;
    b.drone_id = solo_ids[k];
    b.box = {vis.u0, vis.v0, vis.u1 - vis.u0 + 1, vis.v1 - vis.v0 + 1};
    b.visible_px = vis.count;
    b.unoccluded_px = solo.count;
    b.occluded = vis.count < p.occluded_fraction * solo.count;
    b.edge_cut = solo.count > 0 &&
                 (solo.u0 == 0 || solo.v0 == 0 || solo.u1 == drone_id.cols - 1 || solo.v1 == drone_id.rows - 1);
    out.push_back(b);
  }
  return out;
}

DatasetFrame make_dataset_frame(const DatasetParams& p, uint64_t base_seed, int index) {
  DatasetFrame f;
  f.seed = dataset_frame_seed(base_seed, index);
  f.split = dataset_split(p, index);
  const DatasetScene ds = make_dataset_scene(p, f.seed);
  CameraSimParams cp = p.camera;
  cp.seed = static_cast<int>(f.seed % 1000000000ull);
  const CameraMount mount = cp.camera.mount();
  CameraRenderer renderer(cp, mount);
  renderer.render(ds.scene, 0, ds.p_WB, ds.R_WB, f.image);

  // Each drone alone (no trees, ground or other drones): its unoccluded
  // in-image silhouette. The mask does not depend on the noise.
  // One renderer for these (its noise table is costly to make, and the mask
  // does not depend on its state).
  static thread_local std::unique_ptr<CameraRenderer> solo_renderer;
  auto same_camera = [](const CameraParams& a, const CameraParams& b) {
    return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy &&
           a.p_BC == b.p_BC;
  };
  if (!solo_renderer || !same_camera(solo_renderer->params().camera, cp.camera))
    solo_renderer = std::make_unique<CameraRenderer>(cp, mount);
  CameraRenderer& solo = *solo_renderer;
  std::vector<cv::Mat> solo_masks;
  std::vector<int> ids;
  RenderedFrame tmp;
  for (size_t k = 1; k < ds.scene.drones.size(); ++k) {
    Scene alone;
    alone.ground = false;
    alone.drones = {ds.scene.drones[0], ds.scene.drones[k]};
    solo.render(alone, 0, ds.p_WB, ds.R_WB, tmp);
    solo_masks.push_back(tmp.drone_id.clone());
    ids.push_back(ds.scene.drones[k].id);
  }
  f.boxes = boxes_from_mask(f.image.drone_id, solo_masks, ids, p);
  const Eigen::Matrix3d R_CW = (ds.R_WB * mount.R_BC).transpose();
  const Eigen::Vector3d p_WC = ds.p_WB + ds.R_WB * mount.p_BC;
  for (DatasetBox& b : f.boxes) b.p_CT_C = R_CW * (ds.scene.drones[static_cast<size_t>(b.drone_id)].p_WD - p_WC);
  return f;
}

std::string yolo_label_text(const std::vector<DatasetBox>& boxes, int width, int height) {
  std::string out;
  char line[128];
  for (const DatasetBox& b : boxes) {
    std::snprintf(line, sizeof line, "0 %.6f %.6f %.6f %.6f\n", (b.box.x + 0.5 * b.box.width) / width,
                  (b.box.y + 0.5 * b.box.height) / height, double(b.box.width) / width, double(b.box.height) / height);
    out += line;
  }
  return out;
}

std::string truth_csv_header() {
  return "stem,drone_id,x,y,width,height,visible_px,unoccluded_px,occluded,edge_cut,x_C,y_C,z_C,range,azimuth,"
         "elevation\n";
}

std::string truth_csv_line(const std::string& stem, const DatasetBox& b) {
  char line[320];
  std::snprintf(line, sizeof line, "%s,%d,%d,%d,%d,%d,%d,%d,%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", stem.c_str(),
                b.drone_id, b.box.x, b.box.y, b.box.width, b.box.height, b.visible_px, b.unoccluded_px,
                b.occluded ? 1 : 0, b.edge_cut ? 1 : 0, b.p_CT_C.x(), b.p_CT_C.y(), b.p_CT_C.z(), b.range(),
                b.azimuth(), b.elevation());
  return line;
}

TruthRow parse_truth_csv_line(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) f.push_back(cell);
  if (f.size() < 13) throw std::runtime_error("truth csv: expected 16 fields, got " + std::to_string(f.size()));
  TruthRow r;
  try {
    r.stem = f[0];
    r.box.drone_id = std::stoi(f[1]);
    r.box.box = {std::stoi(f[2]), std::stoi(f[3]), std::stoi(f[4]), std::stoi(f[5])};
    r.box.visible_px = std::stoi(f[6]);
    r.box.unoccluded_px = std::stoi(f[7]);
    r.box.occluded = f[8] == "1";
    r.box.edge_cut = f[9] == "1";
    r.box.p_CT_C = {std::stod(f[10]), std::stod(f[11]), std::stod(f[12])};
  } catch (const std::exception& e) {
    throw std::runtime_error("truth csv: bad number in line '" + line + "': " + e.what());
  }
  return r;
}

}  // namespace swarmsight::perception
