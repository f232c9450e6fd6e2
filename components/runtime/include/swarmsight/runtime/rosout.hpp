#pragma once
// /rosout: every log line of a container's components (and of the container itself) as
// rcl_interfaces/msg/Log, the way rcl's rosout publisher sends them, so rqt_console,
// `ros2 topic echo /rosout` and Foxglove's log panel show them.
//
//   out: /rosout  rcl_interfaces/msg/Log  [rosout: reliable, transient local, keep last 1000, lifespan 10 s]
//
// A spdlog sink on each component's logger turns a line into a Log: stamp = the line's
// (system) time, level = DEBUG 10 / INFO 20 / WARN 30 / ERROR 40 / FATAL 50 (spdlog trace and
// debug -> DEBUG, critical -> FATAL), name = the node's logger name as rcl forms it
// (node /drone_3/yaw_planner -> "drone_3.yaw_planner"), msg = the text, file/function/line
// from spdlog's source location (empty unless the SPDLOG_ macros were used). The logger's level
// filters lines before the sink, so /rosout carries what the console shows. One writer per
// container (rcl has one per node): the node is in `name`.
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <spdlog/sinks/sink.h>

#include "swarmsight/msgs.hpp"
#include "swarmsight/runtime/component.hpp"
#include "swarmsight/runtime/dds.hpp"
#include "swarmsight/runtime/logging.hpp"
#include "swarmsight/runtime/topic_cache.hpp"

namespace swarmsight::runtime {

/// rcl's logger name of a node: "/drone_3" + "yaw_planner" -> "drone_3.yaw_planner".
std::string ros_logger_name(const std::string& node_namespace, const std::string& node_name);

/// rcl_interfaces/msg/Log level of an spdlog level.
uint8_t rosout_level(spdlog::level::level_enum l);

class RosoutPublisher {
 public:
  RosoutPublisher(eprosima::fastdds::dds::Publisher* pub, TopicCache& topics, const QosTuning& tuning);
  ~RosoutPublisher();
  RosoutPublisher(const RosoutPublisher&) = delete;
  RosoutPublisher& operator=(const RosoutPublisher&) = delete;

  /// Forwards every line `logger` lets through to /rosout with Log.name = `name`.
  void attach(const Logger& logger, const std::string& name);
  /// Removes every sink this publisher attached (before the writer goes away).
  void detach_all();
  eprosima::fastrtps::rtps::GUID_t writer_guid() const { return writer_->guid(); }
  uint64_t published() const;

  struct Channel;

 private:
  eprosima::fastdds::dds::Publisher* pub_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::shared_ptr<Channel> channel_;
  std::vector<std::pair<Logger, spdlog::sink_ptr>> attached_;
};

}  // namespace swarmsight::runtime
