// local_mapper: this drone's known map (OctoMap) for the observation
// executor's safety and visibility checks (paper section V-C, issue 4).
//
//   @component local_mapper
//   in:  ~/obstacles      sensor_msgs/PointCloud2  [sensor]  obstacle points, frame drone_<id>/odom (W)
//   in:  ~/vio/odometry   nav_msgs/Odometry        [sensor]  sensor origin of each insert
//   @endcomponent
//
// Owns the SharedKnownMap (swarmsight/mapping/shared_known_map.hpp) and puts
// it on the container blackboard under mapping::kSharedKnownMap in its
// constructor, so the observation_executor of the same container finds it
// whatever the load order. Each cloud is inserted from the drone's VIO
// position at the cloud's stamp (the nearest odometry sample within
// `pose_max_age`), which clears the free space along every ray: the simulator
// publishes the obstacle points its camera sees, so the rays are the camera's.
// Clouds in another frame, malformed ones (PointField layout), clouds without
// a pose and empty clouds are dropped with a reason. The depth-image path
// (KnownMap::insert_depth with detected drones masked) is not wired yet.
#include <cmath>
#include <deque>

#include "swarmsight/mapping/cloud_decode.hpp"
#include "swarmsight/mapping/mapper_component_params.hpp"
#include "swarmsight/mapping/shared_known_map.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;

struct LocalMapperParams {
  mapping::KnownMapParams map;        ///< the octree
  mapping::MapperComponentParams glue;  ///< sensor-origin lookup

  template <class V>
  void visit(V& v) {
    map.visit(v);
    glue.visit(v);
  }
  void check(params::Validator& v) const { map.check(v); }
};

class LocalMapper : public Component {
 public:
  explicit LocalMapper(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<LocalMapperParams>();
    frame_ = drone_ns(drone_id()) + "/odom";
    shared_ = std::make_shared<mapping::SharedKnownMap>(params_.map);
    blackboard().put(mapping::kSharedKnownMap, shared_);
    cloud_ = create_subscription<sensor_msgs::msg::PointCloud2>(
        "~/obstacles", QosPreset::kSensor,
        [this](const sensor_msgs::msg::PointCloud2& m, const MessageInfo&) { on_cloud(m); });
    odom_ = create_subscription<nav_msgs::msg::Odometry>(
        topics::kVioOdometry, QosPreset::kSensor,
        [this](const nav_msgs::msg::Odometry& m, const MessageInfo&) { on_odom(m); });
  }

  std::string summary() const override {
    std::lock_guard<std::mutex> lock(shared_->mu);
    return std::to_string(clouds_inserted_) + " clouds inserted (" + std::to_string(points_inserted_) +
           " points), " + std::to_string(shared_->map.leaf_count()) + " octree leaves";
  }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    return {{"clouds_inserted", clouds_inserted_}, {"points_inserted", points_inserted_}};
  }

 private:
  void on_odom(const nav_msgs::msg::Odometry& m) {
    const auto& p = m.pose().pose().position();
    const Eigen::Vector3d p_W(p.x(), p.y(), p.z());
    const double t = from_msg_time(m.header().stamp());
    if (!p_W.allFinite() || !std::isfinite(t)) return drop("nan_odometry", "VIO odometry with NaN/Inf");
    if (!poses_.empty() && t < poses_.back().first) poses_.clear();  // clock jumped back (sim restart)
    poses_.emplace_back(t, p_W);
    while (!poses_.empty() && poses_.front().first < t - params_.glue.pose_history_s) poses_.pop_front();
  }

  void on_cloud(const sensor_msgs::msg::PointCloud2& m) {
    if (m.header().frame_id() != frame_)
      return drop("wrong_frame", "cloud in frame '" + m.header().frame_id() + "', expected '" + frame_ + "'");
    const double t = from_msg_time(m.header().stamp());
    const Eigen::Vector3d* origin = nullptr;
    double best = params_.glue.pose_max_age;
    for (const auto& [tp, p] : poses_)
      if (std::abs(tp - t) <= best) {
        best = std::abs(tp - t);
        origin = &p;
      }
    if (!origin)
      return drop("no_pose", "no VIO odometry within " + std::to_string(params_.glue.pose_max_age) +
                                 " s of the cloud stamp " + std::to_string(t));
    mapping::CloudLayout layout;
    layout.height = m.height();
    layout.width = m.width();
    layout.point_step = m.point_step();
    layout.row_step = m.row_step();
    layout.is_bigendian = m.is_bigendian();
    for (const auto& f : m.fields()) layout.fields.push_back({f.name(), f.offset(), f.datatype(), f.count()});
    auto decoded = mapping::decode_xyz(layout, m.data().data(), m.data().size());
    if (!decoded.ok()) return drop("malformed_cloud_" + decoded.error, decoded.detail);
    if (decoded.points.empty()) return drop("empty_cloud", "cloud without points");
    mapping::InsertResult r;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      r = shared_->map.insert_point_cloud(decoded.points, *origin);
      if (r.ok() && r.points_inserted > 0) {
        ++shared_->inserts;
        shared_->t_last_insert = t;
      }
    }
    if (r.pixels_invalid > 0)
      drop("invalid_points", std::to_string(r.pixels_invalid) + " NaN/Inf points skipped");
    if (!r.ok()) return drop(std::string("insert_") + mapping::to_string(r.error), "cloud not inserted");
    ++clouds_inserted_;
    points_inserted_ += r.points_inserted;
  }

  LocalMapperParams params_;
  std::string frame_;
  std::shared_ptr<mapping::SharedKnownMap> shared_;
  std::shared_ptr<Subscription<sensor_msgs::msg::PointCloud2>> cloud_;
  std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> odom_;
  std::deque<std::pair<double, Eigen::Vector3d>> poses_;
  uint64_t clouds_inserted_ = 0;
  uint64_t points_inserted_ = 0;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::LocalMapper, "local_mapper")
