// A ROS 2 user's first minutes on a running container (issue 15), over real DDS between a
// real `swarmsight container` process and this test's participant:
//  * parameter services: a client written from rmw_fastrtps's service convention (not from
//    our server) lists, gets and sets the yaw_planner's threshold; the planner's behaviour
//    changes, /parameter_events announces it, an out-of-range value is refused with the rule;
//  * /rosout: a component's warning arrives as rcl_interfaces/msg/Log with the node's logger
//    name and WARN severity;
//  * every endpoint announces its type's RIHS01 hash in USER_DATA, as rmw_fastrtps does.
//
// The leader's drift filter is the FAKE fake_drift_filter component (components/planning/
// test): two drones with a drift variance of 0.1 m² per axis each and no correlation, so the
// pair's tr_ij = tr(P_ii + P_jj) = 0.3 + 0.3 = 0.6 m²: a threshold of 1.0 m² plans nothing and
// 0.5 m² plans that pair. Everything else is real.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/common/WriteParams.h>

#include "container_test.hpp"

namespace swarmsight {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace rcl = rcl_interfaces::msg;
namespace srv = rcl_interfaces::srv;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
using runtime::QosPreset;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

/// A ROS 2 service client as rmw_fastrtps builds one, written from its source
/// (rmw_fastrtps_cpp/src/rmw_client.cpp, rmw_fastrtps_shared_cpp/src/rmw_request.cpp and
/// rmw_response.cpp), not from our server:
///  * topics "rq" + service + "Request" (request writer) and "rr" + service + "Reply" (reply
///    reader), types <pkg>::srv::dds_::<Srv>_Request_ / _Response_;
///  * QoS rmw_qos_profile_services_default: reliable, volatile, keep last 10;
///  * send: write with WriteParams.related_sample_identity.writer_guid = the reply reader's
///    GUID; the request's sequence number is the one write() puts in sample_identity;
///  * take: a reply is ours if its related_sample_identity.writer_guid is our reader's or our
///    writer's GUID and its sequence number is the request's.
template <class Req, class Resp>
class RmwFastrtpsClient {
 public:
  RmwFastrtpsClient(testing::TestParticipant& tp, const std::string& service) : tp_(tp) {
    dds::TypeSupport req_t(new typename msgs::Traits<Req>::PubSubType());
    dds::TypeSupport resp_t(new typename msgs::Traits<Resp>::PubSubType());
    auto* rq = tp.topics().get("rq" + service + "Request", req_t);
    auto* rr = tp.topics().get("rr" + service + "Reply", resp_t);
    dds::DataWriterQos wq = dds::DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    wq.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 10;
    wq.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    dds::DataReaderQos rdq = dds::DATAREADER_QOS_DEFAULT;
    rdq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    rdq.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    rdq.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    rdq.history().depth = 10;
    rdq.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    writer_ = tp.publisher()->create_datawriter(rq, wq);
    reader_ = tp.subscriber()->create_datareader(rr, rdq);
  }
  ~RmwFastrtpsClient() {
    if (reader_) tp_.subscriber()->delete_datareader(reader_);
    if (writer_) tp_.publisher()->delete_datawriter(writer_);
  }
  bool valid() const { return writer_ && reader_; }
  /// rclcpp's wait_for_service: both the request reader and the reply writer are matched.
  bool wait_for_service(std::chrono::milliseconds deadline) {
    return testing::wait_until(
        [&] {
          dds::PublicationMatchedStatus p;
          dds::SubscriptionMatchedStatus s;
          writer_->get_publication_matched_status(p);
          reader_->get_subscription_matched_status(s);
          return p.current_count > 0 && s.current_count > 0;
        },
        deadline);
  }
  std::optional<Resp> call(const Req& req, std::chrono::milliseconds deadline = 5s) {
    rtps::WriteParams wp;
    wp.related_sample_identity().writer_guid() = reader_->guid();
    if (!writer_->write(const_cast<Req*>(&req), wp)) return std::nullopt;
    const rtps::SequenceNumber_t seq = wp.sample_identity().sequence_number();
    std::optional<Resp> out;
    testing::wait_until(
        [&] {
          Resp r;
          dds::SampleInfo si;
          while (reader_->take_next_sample(&r, &si) == ReturnCode_t::RETCODE_OK) {
            if (!si.valid_data) continue;
            const auto& rel = si.related_sample_identity;
            if ((rel.writer_guid() == reader_->guid() || rel.writer_guid() == writer_->guid()) &&
                rel.sequence_number() == seq) {
              out = r;
              return true;
            }
          }
          return false;
        },
        deadline);
    return out;
  }

 private:
  testing::TestParticipant& tp_;
  dds::DataWriter* writer_ = nullptr;
  dds::DataReader* reader_ = nullptr;
};

rcl::Parameter double_param(const std::string& name, double v) {
  rcl::Parameter p;
  p.name(name);
  p.value().type(3);  // rcl_interfaces/msg/ParameterType PARAMETER_DOUBLE
  p.value().double_value(v);
  return p;
}

uint64_t counter(const swarmsight_msgs::msg::ComponentStatus& s, const std::string& name) {
  for (size_t k = 0; k < s.counter_names().size(); ++k)
    if (s.counter_names()[k] == name) return s.counter_values()[k];
  return 0;
}

class Ros2Graph : public testing::ContainerTest {
 protected:
  Ros2Graph() : ContainerTest(PLANNER_FAKE_COMPONENT_DIR) {}
};

TEST_F(Ros2Graph, ParameterClientListsGetsAndSetsThePlannerThresholdOnARunningContainer) {
  testing::TestParticipant tp;
  testing::Probe<swarmsight_msgs::msg::ObservationTask> tasks(tp, runtime::topics::kObservationTasks,
                                                              QosPreset::kCommand);
  testing::Probe<swarmsight_msgs::msg::ComponentStatus> status(tp, runtime::topics::kStatus, QosPreset::kStatus);
  testing::Probe<rcl::ParameterEvent> events(tp, "/parameter_events", QosPreset::kParameterEvents);
  const std::string node = "/drone_1/yaw_planner";
  RmwFastrtpsClient<srv::ListParameters_Request, srv::ListParameters_Response> list(tp, node + "/list_parameters");
  RmwFastrtpsClient<srv::GetParameters_Request, srv::GetParameters_Response> get(tp, node + "/get_parameters");
  RmwFastrtpsClient<srv::SetParameters_Request, srv::SetParameters_Response> set(tp, node + "/set_parameters");
  RmwFastrtpsClient<srv::DescribeParameters_Request, srv::DescribeParameters_Response> describe(
      tp, node + "/describe_parameters");
  ASSERT_TRUE(list.valid() && get.valid() && set.valid() && describe.valid());

  start_drone(1, write_config("leader.yaml",
                              "container: {leader: 'on', status_period_s: 0.2}\n"
                              "components:\n"
                              "  - component: fake_drift_filter\n"
                              "    params: {id_a: 1, id_b: 2, p_a: [0, 0, 1], p_b: [2, 0, 1], yaw_a: 3.14159,\n"
                              "             yaw_b: 1.5708, variance: 0.1}\n"
                              "  - component: yaw_planner\n"
                              "    params: {threshold: 1.0}\n"));
  ASSERT_TRUE(list.wait_for_service(20s) && get.wait_for_service(5s) && set.wait_for_service(5s) &&
              describe.wait_for_service(5s))
      << log_of(1);

  // list: every field of the planner's params struct, plus the node built-ins.
  srv::ListParameters_Request lq;
  const auto listed = list.call(lq);
  ASSERT_TRUE(listed) << "no list_parameters reply\n" << log_of(1);
  EXPECT_THAT(listed->result().names(),
              ::testing::IsSupersetOf({"threshold", "sensing_range", "period_s", "log_level", "use_sim_time"}));

  // get: the configured value.
  srv::GetParameters_Request gq;
  gq.names({"threshold", "no_such_parameter"});
  auto got = get.call(gq);
  ASSERT_TRUE(got && got->values().size() == 2);
  EXPECT_EQ(got->values()[0].type(), 3);
  EXPECT_DOUBLE_EQ(got->values()[0].double_value(), 1.0);
  EXPECT_EQ(got->values()[1].type(), 0) << "an unknown name reads as PARAMETER_NOT_SET";

  srv::DescribeParameters_Request dq;
  dq.names({"threshold", "sensing_range"});
  const auto described = describe.call(dq);
  ASSERT_TRUE(described && described->descriptors().size() == 2);
  EXPECT_FALSE(described->descriptors()[0].read_only());
  EXPECT_EQ(described->descriptors()[0].additional_constraints(), "> 0");
  EXPECT_TRUE(described->descriptors()[1].read_only());

  // With 1.0 m² above the pair's 0.6 m² the planner runs but plans nothing.
  ASSERT_TRUE(status.wait_for(
      [](const auto& v) {
        for (const auto& s : v)
          if (s.component_name() == "yaw_planner" && counter(s, "cycles") >= 10) return true;
        return false;
      },
      10s))
      << log_of(1);
  EXPECT_TRUE(tasks.samples().empty());

  // set 0.5 m²: accepted, announced on /parameter_events, and the planner plans the pair.
  srv::SetParameters_Request sq;
  sq.parameters({double_param("threshold", 0.5)});
  auto res = set.call(sq);
  ASSERT_TRUE(res && res->results().size() == 1) << log_of(1);
  EXPECT_TRUE(res->results()[0].successful()) << res->results()[0].reason();
  ASSERT_TRUE(events.wait_for(
      [&](const auto& v) {
        for (const auto& e : v)
          for (const auto& p : e.changed_parameters())
            if (e.node() == node && p.name() == "threshold" && p.value().double_value() == 0.5) return true;
        return false;
      },
      5s));
  ASSERT_TRUE(tasks.wait_for([](const auto& v) { return !v.empty(); }, 10s)) << log_of(1);
  EXPECT_EQ(tasks.samples().front().leader_id(), 1u);
  got = get.call(gq);
  ASSERT_TRUE(got);
  EXPECT_DOUBLE_EQ(got->values()[0].double_value(), 0.5);

  // Out of range: refused with the rule, nothing changes, no event.
  const size_t events_before = events.samples().size();
  sq.parameters({double_param("threshold", -1.0)});
  res = set.call(sq);
  ASSERT_TRUE(res && res->results().size() == 1);
  EXPECT_FALSE(res->results()[0].successful());
  EXPECT_THAT(res->results()[0].reason(), HasSubstr("parameter 'threshold' = -1 violates rule: > 0"));
  // Read-only: refused with the reason.
  sq.parameters({double_param("sensing_range", 5.0)});
  res = set.call(sq);
  ASSERT_TRUE(res && res->results().size() == 1);
  EXPECT_FALSE(res->results()[0].successful());
  EXPECT_THAT(res->results()[0].reason(), HasSubstr("parameter 'sensing_range' is read-only"));
  got = get.call(gq);
  ASSERT_TRUE(got);
  EXPECT_DOUBLE_EQ(got->values()[0].double_value(), 0.5);
  EXPECT_EQ(events.samples().size(), events_before);
}

TEST_F(Ros2Graph, ComponentWarningArrivesOnRosoutWithTheNodeNameAndSeverity) {
  testing::TestParticipant tp;
  testing::Probe<rcl::Log> rosout(tp, "/rosout", QosPreset::kRosout);
  testing::Injector<nav_msgs::msg::Odometry> vio(tp, "/drone_2/vio/odometry", QosPreset::kSensor);
  start_drone(2, write_config("drone.yaml",
                              "container: {status_period_s: 0}\n"
                              "components:\n"
                              "  - component: state_publisher\n"));
  // The container's own start-up lines reach a late reader (transient local).
  ASSERT_TRUE(rosout.wait_for(
      [](const auto& v) {
        for (const auto& m : v)
          if (m.name() == "drone_2.container" && m.level() == 20 && m.msg().find("loaded component") != std::string::npos)
            return true;
        return false;
      },
      20s))
      << log_of(2);
  ASSERT_TRUE(testing::wait_until([&] { return vio.matched() > 0; }, 10s));
  nav_msgs::msg::Odometry bad;
  bad.pose().pose().position().x(std::numeric_limits<double>::quiet_NaN());
  bad.pose().pose().orientation().w(1.0);
  std::optional<rcl::Log> warning;
  ASSERT_TRUE(testing::wait_until(
      [&] {
        vio.publish(bad);  // best effort: repeat until one is taken
        for (const auto& m : rosout.samples())
          if (m.msg().find("nan_odometry") != std::string::npos) {
            warning = m;
            return true;
          }
        return false;
      },
      10s, 100ms))
      << log_of(2);
  EXPECT_EQ(warning->name(), "drone_2.state_publisher");
  EXPECT_EQ(warning->level(), 30) << "WARN";
  EXPECT_THAT(warning->msg(), HasSubstr("dropped input (nan_odometry"));
  EXPECT_GT(warning->stamp().sec(), 1600000000) << "stamped with the system time of the line";
}

/// Records every remote endpoint's topic, type and USER_DATA as discovery reports them.
class EndpointRecorder : public dds::DomainParticipantListener {
 public:
  struct Endpoint {
    std::string type, user_data;
  };
  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    record(writers_, info.info.topicName().to_string(), info.info.typeName().to_string(),
           info.info.m_qos.m_userData.data_vec());
  }
  void on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    record(readers_, info.info.topicName().to_string(), info.info.typeName().to_string(),
           info.info.m_qos.m_userData.data_vec());
  }
  std::map<std::string, Endpoint> writers() const {
    std::lock_guard<std::mutex> l(mu_);
    return writers_;
  }
  std::map<std::string, Endpoint> readers() const {
    std::lock_guard<std::mutex> l(mu_);
    return readers_;
  }

 private:
  void record(std::map<std::string, Endpoint>& m, const std::string& topic, const std::string& type,
              const std::vector<rtps::octet>& ud) {
    std::lock_guard<std::mutex> l(mu_);
    m[topic] = {type, std::string(ud.begin(), ud.end())};
  }
  mutable std::mutex mu_;
  std::map<std::string, Endpoint> writers_, readers_;
};

TEST_F(Ros2Graph, EveryEndpointAnnouncesItsTypeHashInUserData) {
  EndpointRecorder rec;
  runtime::ParticipantIdentity id{99, false, "tool"};
  auto* p = runtime::create_participant(runtime::DdsConfig{}, "hash_probe", id, &rec);
  ASSERT_NE(p, nullptr);
  start_drone(3, write_config("drone.yaml",
                              "container: {status_period_s: 1.0}\n"
                              "components:\n"
                              "  - component: state_publisher\n"));
  auto hash_of = [](const char* ros_type) { return std::string("typehash=") + msgs::type_hash(ros_type) + ";"; };
  const bool all = testing::wait_until(
      [&] {
        const auto w = rec.writers();
        const auto r = rec.readers();
        return w.count("rt/swarm/states") && w.count("rt/rosout") && w.count("rt/parameter_events") &&
               w.count("rt/swarm/status") && w.count("rr/drone_3/state_publisher/get_parametersReply") &&
               r.count("rt/drone_3/vio/odometry") && r.count("rq/drone_3/state_publisher/get_parametersRequest");
      },
      20s);
  const auto w = rec.writers();
  const auto r = rec.readers();
  dds::DomainParticipantFactory::get_instance()->delete_participant(p);
  ASSERT_TRUE(all) << log_of(3);
  EXPECT_EQ(w.at("rt/swarm/states").user_data, hash_of("swarmsight_msgs/msg/DroneState"));
  EXPECT_EQ(w.at("rt/rosout").user_data, hash_of("rcl_interfaces/msg/Log"));
  // rosbag2's recorded bag states this one for rcl_interfaces/msg/Log (see idl/test/type_hash_test.cpp).
  EXPECT_EQ(w.at("rt/rosout").user_data,
            "typehash=RIHS01_e28ce254ca8abc06abf92773b74602cdbf116ed34fbaf294fb9f81da9f318eac;");
  EXPECT_EQ(w.at("rt/parameter_events").user_data, hash_of("rcl_interfaces/msg/ParameterEvent"));
  EXPECT_EQ(w.at("rt/swarm/status").user_data, hash_of("swarmsight_msgs/msg/ComponentStatus"));
  EXPECT_EQ(r.at("rt/drone_3/vio/odometry").user_data, hash_of("nav_msgs/msg/Odometry"));
  EXPECT_EQ(r.at("rq/drone_3/state_publisher/get_parametersRequest").user_data,
            hash_of("rcl_interfaces/srv/GetParameters_Request"));
  EXPECT_EQ(r.at("rq/drone_3/state_publisher/get_parametersRequest").type,
            "rcl_interfaces::srv::dds_::GetParameters_Request_");
  EXPECT_EQ(w.at("rr/drone_3/state_publisher/get_parametersReply").user_data,
            hash_of("rcl_interfaces/srv/GetParameters_Response"));
  if (w.count("ros_discovery_info"))
    EXPECT_EQ(w.at("ros_discovery_info").user_data, hash_of("rmw_dds_common/msg/ParticipantEntitiesInfo"));
}

}  // namespace
}  // namespace swarmsight
