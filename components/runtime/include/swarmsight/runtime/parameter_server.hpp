#pragma once
// ROS 2 parameter services of a node, on the wire exactly as rmw_fastrtps serves them, so
// `ros2 param list/get/set/describe` work on every component:
//
//   in:  rq/<node>/<service>Request  rcl_interfaces::srv::dds_::<Service>_Request_   [service]
//   out: rr/<node>/<service>Reply    rcl_interfaces::srv::dds_::<Service>_Response_  [service]
//   for <service> in list_parameters, get_parameters, set_parameters,
//   set_parameters_atomically, describe_parameters, get_parameter_types
//   out: /parameter_events  rcl_interfaces/msg/ParameterEvent  [parameter_events] (one writer per container)
//
// Request/reply matching is rmw_fastrtps's (rmw_request.cpp / rmw_response.cpp): a client
// writes its request with WriteParams.related_sample_identity.writer_guid = the GUID of its
// reply reader; the server answers with related_sample_identity = (that reader GUID, the
// request's sequence number), or (request writer GUID, sequence number) when the client sent
// no reader GUID. When the named reply reader is not matched yet (discovery of a fresh client
// still running), the reply waits until it is, at most kReplyWaitS, as rmw_fastrtps waits for it.
//
// Requests run on the container's main executor; a set that passes validation is applied to
// the component through its on_change callback on the component's own executor.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "swarmsight/msgs.hpp"
#include "swarmsight/runtime/component.hpp"
#include "swarmsight/runtime/dds.hpp"
#include "swarmsight/runtime/parameters.hpp"
#include "swarmsight/runtime/topic_cache.hpp"

namespace swarmsight::runtime {

/// How long a reply waits for its client's reply reader to match [s].
inline constexpr double kReplyWaitS = 5.0;

/// /parameter_events: what changed, stamped with the container clock.
class ParameterEventPublisher {
 public:
  ParameterEventPublisher(eprosima::fastdds::dds::Publisher* pub, TopicCache& topics, const QosTuning& tuning,
                          Clock& clock);
  ~ParameterEventPublisher();
  /// node = the node's full name ("/drone_3/yaw_planner").
  void publish(const std::string& node, const std::vector<rcl::Parameter>& new_params,
               const std::vector<rcl::Parameter>& changed);
  eprosima::fastrtps::rtps::GUID_t writer_guid() const { return writer_->guid(); }

 private:
  eprosima::fastdds::dds::Publisher* pub_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  Clock& clock_;
};

class ServiceBase;

class ParameterServer {
 public:
  /// node_namespace "/drone_3", node_name "yaw_planner". Throws std::runtime_error if DDS
  /// refuses an endpoint. Announces every parameter as new on /parameter_events (rclcpp does
  /// so as it declares them).
  ParameterServer(eprosima::fastdds::dds::Publisher* pub, eprosima::fastdds::dds::Subscriber* sub, TopicCache& topics,
                  Executor& executor, const QosTuning& tuning, const std::string& node_namespace,
                  const std::string& node_name, std::shared_ptr<NodeParameters> params,
                  ParameterEventPublisher* events);
  ~ParameterServer();
  ParameterServer(const ParameterServer&) = delete;
  ParameterServer& operator=(const ParameterServer&) = delete;

  const std::string& node() const { return node_; }
  /// Request readers / reply writers (ros_discovery_info lists them under the node).
  std::vector<eprosima::fastrtps::rtps::GUID_t> reader_guids() const;
  std::vector<eprosima::fastrtps::rtps::GUID_t> writer_guids() const;
  /// Requests answered, and replies given up on (client's reader never matched).
  uint64_t answered() const;
  uint64_t replies_dropped() const;

 private:
  std::string node_;
  std::shared_ptr<NodeParameters> params_;
  ParameterEventPublisher* events_;
  std::vector<std::shared_ptr<ServiceBase>> services_;
};

}  // namespace swarmsight::runtime
