// `swarmsight perception dataset`: renders a detector training / test set
// with the camera simulator (detector_dataset.hpp). Layout under --out:
//   images/<split>/<stem>.png   gray, 8 bit
//   depth/<split>/<stem>.png    depth, 16 bit millimetres (0 = invalid)
//   labels/<split>/<stem>.txt   YOLO labels "0 cx cy w h" (normalised)
//   truth/<split>.csv           per box: pixels, occluded / edge-cut flags, true p_CT_C, range, bearing
//   dataset.txt                 camera, seeds, counts
// `swarmsight perception evaluate`: runs the box backends through the
// production DroneDetector on a split and prints precision, recall, range
// and bearing errors by range bin and for occluded / edge-cut drones.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "swarmsight/apps/cli.hpp"
#include "swarmsight/perception/detector_dataset.hpp"
#include "swarmsight/perception/detector_evaluation.hpp"
#include "swarmsight/perception/drone_detector_config.hpp"

namespace {

namespace fs = std::filesystem;
using namespace swarmsight::perception;

bool write_text(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
  return static_cast<bool>(f);
}

int run_dataset(const std::string& out, int frames, uint64_t seed) {
  const DatasetParams p;
  const char* splits[] = {"train", "val", "test"};
  try {
    for (const char* s : splits) {
      fs::create_directories(fs::path(out) / "images" / s);
      fs::create_directories(fs::path(out) / "depth" / s);
      fs::create_directories(fs::path(out) / "labels" / s);
    }
    fs::create_directories(fs::path(out) / "truth");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmsight perception dataset: cannot create '%s': %s\n", out.c_str(), e.what());
    return 1;
  }
  std::map<std::string, std::string> truth;
  std::map<std::string, int> n_frames, n_boxes, n_occluded, n_edge;
  for (const char* s : splits) truth[s] = truth_csv_header();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    const DatasetFrame f = make_dataset_frame(p, seed, i);
    char stem[32];
    std::snprintf(stem, sizeof stem, "%06d", i);
    const fs::path root(out);
    const std::string png = std::string(stem) + ".png";
    bool ok = cv::imwrite((root / "images" / f.split / png).string(), f.image.gray) &&
              cv::imwrite((root / "depth" / f.split / png).string(), depth_to_mm(f.image.depth_m)) &&
              write_text(root / "labels" / f.split / (std::string(stem) + ".txt"),
                         yolo_label_text(f.boxes, f.image.gray.cols, f.image.gray.rows));
    if (!ok) {
      std::fprintf(stderr, "swarmsight perception dataset: cannot write frame %s under '%s'\n", stem, out.c_str());
      return 1;
    }
    ++n_frames[f.split];
    for (const DatasetBox& b : f.boxes) {
      truth[f.split] += truth_csv_line(stem, b);
      ++n_boxes[f.split];
      n_occluded[f.split] += b.occluded;
      n_edge[f.split] += b.edge_cut;
    }
    if ((i + 1) % 500 == 0) std::fprintf(stderr, "  %d / %d frames\n", i + 1, frames);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string info =
      "swarmsight perception dataset\nseed: " + std::to_string(seed) + "\nframes: " + std::to_string(frames) + "\n";
  const CameraIntrinsics intr = p.camera.camera.intrinsics();
  char cam[200];
  std::snprintf(cam, sizeof cam, "camera: %dx%d fx %.1f fy %.1f cx %.1f cy %.1f, depth %.1f-%.1f m, noise k %.4f\n",
                intr.width, intr.height, intr.fx, intr.fy, intr.cx, intr.cy, p.camera.min_depth, p.camera.max_depth,
                p.camera.depth_noise_k);
  info += cam;
  for (const char* s : splits) {
    if (!write_text(fs::path(out) / "truth" / (std::string(s) + ".csv"), truth[s])) {
      std::fprintf(stderr, "swarmsight perception dataset: cannot write truth/%s.csv\n", s);
      return 1;
    }
    info += std::string(s) + ": " + std::to_string(n_frames[s]) + " frames, " + std::to_string(n_boxes[s]) +
            " boxes (" + std::to_string(n_occluded[s]) + " occluded, " + std::to_string(n_edge[s]) + " edge-cut)\n";
  }
  write_text(fs::path(out) / "dataset.txt", info);
  std::printf("%swrote %s in %.1f s\n", info.c_str(), out.c_str(), secs);
  return 0;
}

struct EvaluateOptions {
  std::string data;
  std::string split = "test";
  std::vector<std::string> detectors;
  std::string model;
  int max_frames = 0;
  std::string markdown;
};

int run_evaluate(EvaluateOptions o) {
  const char* who = "swarmsight perception evaluate";
  if (o.detectors.empty()) o.detectors = {"classical", "yolo"};
  const fs::path root(o.data);
  // Truth side file: boxes per stem.
  std::map<std::string, std::vector<DatasetBox>> truth;
  {
    std::ifstream in(root / "truth" / (o.split + ".csv"));
    if (!in) {
      std::fprintf(stderr, "%s: cannot read %s\n", who, (root / "truth" / (o.split + ".csv")).c_str());
      return 2;
    }
    std::string line;
    std::getline(in, line);  // header
    try {
      while (std::getline(in, line))
        if (!line.empty()) {
          TruthRow r = parse_truth_csv_line(line);
          truth[r.stem].push_back(r.box);
        }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", who, e.what());
      return 2;
    }
  }
  std::vector<std::string> stems;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root / "images" / o.split, ec))
    if (e.path().extension() == ".png") stems.push_back(e.path().stem().string());
  if (ec || stems.empty()) {
    std::fprintf(stderr, "%s: no frames under %s\n", who, (root / "images" / o.split).c_str());
    return 2;
  }
  std::sort(stems.begin(), stems.end());
  if (o.max_frames > 0 && static_cast<int>(stems.size()) > o.max_frames)
    stems.resize(static_cast<size_t>(o.max_frames));

  const DatasetParams dp;
  const CameraIntrinsics intr = dp.camera.camera.intrinsics();
  std::string md;
  for (const std::string& name : o.detectors) {
    DroneDetectorConfig c;
    c.backend = name;
    c.yolo.model_path = name == "yolo" ? o.model : "";
    if (name == "yolo" && !o.model.empty()) {
      c.yolo.input_width = kShippedYoloInputWidth;
      c.yolo.input_height = kShippedYoloInputHeight;
    }
    std::unique_ptr<DroneDetector> det;
    try {
      det = std::make_unique<DroneDetector>(make_drone_detector(c, dp.camera.camera.mount()));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", who, e.what());
      return 2;
    }
    DetectorEvaluation ev;
    for (const std::string& stem : stems) {
      const cv::Mat gray = cv::imread((root / "images" / o.split / (stem + ".png")).string(), cv::IMREAD_UNCHANGED);
      const cv::Mat depth = cv::imread((root / "depth" / o.split / (stem + ".png")).string(), cv::IMREAD_UNCHANGED);
      if (gray.empty() || depth.empty() || gray.type() != CV_8UC1 || depth.type() != CV_16UC1) {
        std::fprintf(stderr, "%s: frame %s: unreadable or wrong image type\n", who, stem.c_str());
        return 2;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const FrameResult r = det->process(depth, gray, intr);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!r.ok()) {
        std::fprintf(stderr, "%s: frame %s: %s\n", who, stem.c_str(), r.message.c_str());
        return 1;
      }
      auto it = truth.find(stem);
      ev.add_frame(it == truth.end() ? std::vector<DatasetBox>{} : it->second, r.detections, secs);
    }
    const std::string table = ev.markdown(name);
    std::printf("%s\n", table.c_str());
    md += table + "\n";
  }
  if (!o.markdown.empty() && !write_text(o.markdown, md)) {
    std::fprintf(stderr, "%s: cannot write %s\n", who, o.markdown.c_str());
    return 1;
  }
  return 0;
}

int run_perception(int argc, char** argv) {
  CLI::App app{"Rendered data sets for learned drone detectors and their evaluation", argv[0]};
  app.require_subcommand(1);
  auto* ds = app.add_subcommand("dataset", "Render a seeded train/val/test set with YOLO labels");
  std::string out;
  int frames = 1000;
  uint64_t seed = 1;
  ds->add_option("--out", out, "output directory (created)")->required();
  ds->add_option("--frames", frames, "number of frames (one seeded scene each)")->check(CLI::Range(1, 1000000));
  ds->add_option("--seed", seed, "base seed; frame i uses scene seed seed * 1000003 + i + 1");

  auto* ev = app.add_subcommand("evaluate", "Run the box backends on a split and print the metrics");
  EvaluateOptions eo;
  ev->add_option("--data", eo.data, "data set directory (from `perception dataset`)")->required();
  ev->add_option("--split", eo.split, "split to evaluate")->check(CLI::IsMember({"train", "val", "test"}));
  ev->add_option("--detector", eo.detectors, "backends: classical, yolo (repeatable; default both)")
      ->check(CLI::IsMember({"classical", "yolo"}));
  ev->add_option("--model", eo.model,
                 "YOLOv8-layout ONNX model for yolo, input 320x256 as the shipped one (default: the shipped model)");
  ev->add_option("--max-frames", eo.max_frames, "evaluate at most this many frames (0: all)");
  ev->add_option("--markdown", eo.markdown, "also write the tables as markdown to this file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (ds->parsed()) return run_dataset(out, frames, seed);
  return run_evaluate(eo);
}

}  // namespace

SWARMSIGHT_REGISTER_COMMAND(perception, "rendered detector data sets and backend evaluation", run_perception);
