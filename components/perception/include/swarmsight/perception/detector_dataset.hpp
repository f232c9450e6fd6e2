#pragma once
// Training / evaluation data for learned drone detectors, made by the camera
// simulator (pure, no DDS, no file I/O): one seeded scene per frame (a random
// forest patch, an observer pose, a formation of other drones ahead of it),
// rendered with the camera_sim noise model, and one box per drone from the
// renderer's drone-id mask.
//
// A drone with at least min_visible_px pixels in the mask gets a box, also
// when partly hidden (behind a trunk or another drone) or cut by the image
// border; fully hidden drones get none. Each box records what an evaluation
// needs: visible and unoccluded pixel counts, the occluded / edge-cut flags
// and the true centre in the camera frame (range, bearing).
//
// Everything depends only on the frame seed: the same seed gives the same
// frames and labels, byte for byte, on any machine with the same build.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/camera_renderer.hpp"
#include "swarmsight/perception/scene.hpp"

namespace swarmsight::perception {

struct DatasetParams {
  CameraSimParams camera;  ///< camera, mount and noise model (its seed is replaced per frame)
  int min_drones = 1;      ///< other drones per frame
  int max_drones = 5;
  double min_range = 0.4;           ///< [m] distance camera -> drone centre
  double max_range = 4.5;           ///< [m] (depth is invalid beyond camera.max_depth = 5 m)
  double max_azimuth = 0.85;        ///< [rad] |bearing| drawn; beyond the 0.71 rad half FoV: edge-cut or unseen
  double max_elevation = 0.45;      ///< [rad] (half vertical FoV 0.56 rad)
  double min_trees_per_m2 = 0.015;  ///< the paper's forest is 0.03 (75 trees in 100 x 25 m)
  double max_trees_per_m2 = 0.09;
  double forest_half_size = 12.0;     ///< [m] square patch around the observer
  double occluder_probability = 0.3;  ///< per drone: a trunk placed next to its sight line
  int min_visible_px = 4;             ///< [px] fewer drone pixels: no box (fully or nearly fully hidden)
  double occluded_fraction = 0.9;     ///< visible / unoccluded pixels below this: flagged occluded
  int val_every = 10;                 ///< frame index % val_every == val_every - 2: val, == val_every - 1: test

  template <class V>
  void visit(V& v) {
    v("min_drones", min_drones, "1", "other drones per frame (min)", params::range(0, 20));
    v("max_drones", max_drones, "1", "other drones per frame (max)", params::range(0, 20));
    v("min_range", min_range, "m", "closest drone centre", params::positive());
    v("max_range", max_range, "m", "farthest drone centre", params::positive());
    v("max_azimuth", max_azimuth, "rad", "largest |azimuth| drawn", params::range(0.0, 1.5));
    v("max_elevation", max_elevation, "rad", "largest |elevation| drawn", params::range(0.0, 1.5));
    v("min_trees_per_m2", min_trees_per_m2, "1/m^2", "sparsest forest", params::non_negative());
    v("max_trees_per_m2", max_trees_per_m2, "1/m^2", "densest forest", params::non_negative());
    v("occluder_probability", occluder_probability, "1", "chance per drone of a trunk beside its sight line",
      params::range(0.0, 1.0));
  }
  void check(params::Validator& v) const {
    if (min_drones > max_drones) v.fail_rule("max_drones", std::to_string(max_drones), ">= min_drones");
    if (!(min_range < max_range)) v.fail_rule("max_range", std::to_string(max_range), "> min_range");
  }
};

/// One drone's box in a frame. Pixel box [x, x + width) x [y, y + height).
struct DatasetBox {
  int drone_id = 0;
  PixelBox box;
  int visible_px = 0;     ///< drone pixels in the mask of the full scene
  int unoccluded_px = 0;  ///< drone pixels when rendered alone (same camera): the in-image silhouette
  bool occluded = false;  ///< visible_px < occluded_fraction * unoccluded_px
  bool edge_cut = false;  ///< the silhouette rendered alone touches the image border
  Eigen::Vector3d p_CT_C = Eigen::Vector3d::Zero();  ///< [m] true drone centre in the camera frame
  double range() const { return p_CT_C.norm(); }
  /// [rad] horizontal bearing, positive to the right (camera x).
  double azimuth() const;
  /// [rad] vertical bearing, positive down (camera y).
  double elevation() const;
};

struct DatasetFrame {
  uint64_t seed = 0;
  std::string split;  ///< "train", "val" or "test"
  RenderedFrame image;
  std::vector<DatasetBox> boxes;
};

/// Seed of frame `index` of a data set made with `base_seed` (distinct for
/// distinct (base_seed, index) up to 10^6 frames per set).
uint64_t dataset_frame_seed(uint64_t base_seed, int index);
/// Split of frame `index`: the split follows the frame (= scene) seed.
std::string dataset_split(const DatasetParams& p, int index);

/// The scene of one frame and the observer's pose (deterministic in seed).
struct DatasetScene {
  Scene scene;
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
};
DatasetScene make_dataset_scene(const DatasetParams& p, uint64_t seed);

/// Renders frame `index` and extracts its boxes.
DatasetFrame make_dataset_frame(const DatasetParams& p, uint64_t base_seed, int index);

/// Boxes of every drone but observer_id from a drone-id mask, given the mask
/// each drone leaves when rendered alone (for the occlusion / edge flags).
std::vector<DatasetBox> boxes_from_mask(const cv::Mat& drone_id, const std::vector<cv::Mat>& solo_masks,
                                        const std::vector<int>& solo_ids, const DatasetParams& p);

/// YOLO label text: one line "0 cx cy w h" per box, normalised to the image
/// size (6 decimals), in box order.
std::string yolo_label_text(const std::vector<DatasetBox>& boxes, int width, int height);

/// The side file's header and one line per box (CSV): everything the
/// evaluation needs that the YOLO label cannot hold.
std::string truth_csv_header();
std::string truth_csv_line(const std::string& stem, const DatasetBox& b);

/// Parses truth_csv_line output back (throws std::runtime_error naming the problem).
struct TruthRow {
  std::string stem;
  DatasetBox box;
};
TruthRow parse_truth_csv_line(const std::string& line);

}  // namespace swarmsight::perception
