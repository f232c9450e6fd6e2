// A node's ROS 2 parameters from a validated params struct (pure logic, no DDS).
#include <gtest/gtest.h>

#include "swarmsight/runtime/parameters.hpp"
#include "swarmsight/runtime/topics.hpp"

namespace {

using namespace swarmsight;
using namespace swarmsight::runtime;

struct DemoParams {
  double threshold = 0.2;  ///< [m^2]
  int depth = 3;
  std::string mode = "a";
  std::vector<double> gains{1.0, 2.0};
  bool enabled = true;
  template <class V>
  void visit(V& v) {
    v("threshold", threshold, "m^2", "pair threshold", params::positive());
    v("depth", depth, "", "search depth", params::range(1, 10));
    v("mode", mode, "", "mode", params::one_of({"a", "b"}));
    v("gains", gains, "1", "gains", params::non_negative());
    v("enabled", enabled, "", "on/off");
  }
};

rcl::Parameter param(const std::string& name, double d) {
  rcl::Parameter p;
  p.name(name);
  p.value().type(kParamDouble);
  p.value().double_value(d);
  return p;
}

struct Fixture {
  NodeParameters node;
  std::shared_ptr<StructParameters<DemoParams>> demo = std::make_shared<StructParameters<DemoParams>>(DemoParams{}, "component 'demo'");
  std::vector<double> applied;
  Fixture() {
    node.add(demo);
    demo->allow_runtime_change({"threshold"}, [this](const DemoParams& p) { applied.push_back(p.threshold); });
  }
};

TEST(NodeParameters, ListsEveryFieldWithItsRosType) {
  Fixture f;
  const auto r = f.node.list({}, 0);
  EXPECT_EQ(r.names(), (std::vector<std::string>{"depth", "enabled", "gains", "mode", "threshold"}));
  EXPECT_EQ(f.node.get("threshold").type(), kParamDouble);
  EXPECT_DOUBLE_EQ(f.node.get("threshold").double_value(), 0.2);
  EXPECT_EQ(f.node.get("depth").type(), kParamInteger);
  EXPECT_EQ(f.node.get("depth").integer_value(), 3);
  EXPECT_EQ(f.node.get("mode").string_value(), "a");
  EXPECT_EQ(f.node.get("gains").double_array_value(), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(f.node.get("enabled").type(), kParamBool);
  EXPECT_EQ(f.node.get("nope").type(), kParamNotSet);
}

TEST(NodeParameters, DescribeGivesDocUnitRuleAndReadOnly) {
  Fixture f;
  const auto t = f.node.describe("threshold");
  EXPECT_EQ(t.type(), kParamDouble);
  EXPECT_FALSE(t.read_only());
  EXPECT_EQ(t.additional_constraints(), "> 0");
  EXPECT_NE(t.description().find("[m^2]"), std::string::npos);
  EXPECT_TRUE(f.node.describe("depth").read_only());
}

TEST(NodeParameters, SettableFieldChangesAfterValidationAndReportsTheChange) {
  Fixture f;
  std::vector<rcl::Parameter> changed;
  const auto r = f.node.set({param("threshold", 0.5)}, &changed);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].successful()) << r[0].reason();
  EXPECT_DOUBLE_EQ(f.node.get("threshold").double_value(), 0.5);
  EXPECT_EQ(f.applied, (std::vector<double>{0.5}));
  ASSERT_EQ(changed.size(), 1u);
  EXPECT_EQ(changed[0].name(), "threshold");
}

TEST(NodeParameters, OutOfRangeValueIsRefusedWithTheRuleAndNothingChanges) {
  Fixture f;
  const auto r = f.node.set({param("threshold", -1.0)});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(r[0].successful());
  EXPECT_NE(r[0].reason().find("parameter 'threshold' = -1 violates rule: > 0"), std::string::npos) << r[0].reason();
  EXPECT_DOUBLE_EQ(f.node.get("threshold").double_value(), 0.2);
  EXPECT_TRUE(f.applied.empty());
}

TEST(NodeParameters, ReadOnlyAndUnknownAndWrongTypeAreRefusedWithAReason) {
  Fixture f;
  rcl::Parameter depth;
  depth.name("depth");
  depth.value().type(kParamInteger);
  depth.value().integer_value(5);
  auto r = f.node.set({depth});
  EXPECT_FALSE(r[0].successful());
  EXPECT_NE(r[0].reason().find("read-only"), std::string::npos) << r[0].reason();
  r = f.node.set({param("nope", 1.0)});
  EXPECT_NE(r[0].reason().find("not declared"), std::string::npos) << r[0].reason();
  rcl::Parameter s;
  s.name("threshold");
  s.value().type(kParamString);
  s.value().string_value("big");
  r = f.node.set({s});
  EXPECT_NE(r[0].reason().find("wrong type: expected double, got string"), std::string::npos) << r[0].reason();
}

TEST(NodeParameters, IntegerIsAcceptedForADoubleField) {
  Fixture f;
  rcl::Parameter p;
  p.name("threshold");
  p.value().type(kParamInteger);
  p.value().integer_value(2);
  EXPECT_TRUE(f.node.set({p})[0].successful());
  EXPECT_EQ(f.node.get("threshold").type(), kParamDouble);
  EXPECT_DOUBLE_EQ(f.node.get("threshold").double_value(), 2.0);
}

TEST(NodeParameters, SetAtomicallyAppliesNothingIfOneFails) {
  Fixture f;
  const auto r = f.node.set_atomically({param("threshold", 0.7), param("nope", 1.0)});
  EXPECT_FALSE(r.successful());
  EXPECT_DOUBLE_EQ(f.node.get("threshold").double_value(), 0.2);
  EXPECT_TRUE(f.applied.empty());
}

struct Dotted {
  double a = 1, b = 2, c = 3;
  template <class V>
  void visit(V& v) {
    v("top", a, "", "");
    v("filter.q", b, "", "");
    v("filter.gate.p", c, "", "");
  }
};

TEST(NodeParameters, ListHonoursPrefixesAndDepth) {
  NodeParameters node;
  node.add(std::make_shared<StructParameters<Dotted>>(Dotted{}, "x"));
  EXPECT_EQ(node.list({}, 1).names(), (std::vector<std::string>{"top"}));
  EXPECT_EQ(node.list({"filter"}, 1).names(), (std::vector<std::string>{"filter.q"}));
  const auto all = node.list({"filter"}, 0);
  EXPECT_EQ(all.names(), (std::vector<std::string>{"filter.gate.p", "filter.q"}));
  EXPECT_EQ(all.prefixes(), (std::vector<std::string>{"filter.gate", "filter"}));
}

TEST(BuiltinParameters, LogLevelIsSettableAndValidatedUseSimTimeIsReadOnly) {
  auto logger = make_logger("parameters_test.node", "info");
  NodeParameters node;
  node.add(make_builtin_parameters(logger, false));
  EXPECT_EQ(node.get("log_level").string_value(), "info");
  rcl::Parameter lv;
  lv.name("log_level");
  lv.value().type(kParamString);
  lv.value().string_value("debug");
  EXPECT_TRUE(node.set({lv})[0].successful());
  EXPECT_EQ(logger->level(), spdlog::level::debug);
  lv.value().string_value("loud");
  const auto r = node.set({lv});
  EXPECT_FALSE(r[0].successful());
  EXPECT_NE(r[0].reason().find("unknown log level 'loud'"), std::string::npos) << r[0].reason();
  rcl::Parameter st;
  st.name("use_sim_time");
  st.value().type(kParamBool);
  st.value().bool_value(true);
  EXPECT_NE(node.set({st})[0].reason().find("read-only"), std::string::npos);
}

TEST(ServiceTopics, AreRmwFastrtpsNames) {
  EXPECT_EQ(dds_request_topic("/drone_3/yaw_planner/get_parameters"), "rq/drone_3/yaw_planner/get_parametersRequest");
  EXPECT_EQ(dds_reply_topic("/drone_3/yaw_planner/get_parameters"), "rr/drone_3/yaw_planner/get_parametersReply");
}

}  // namespace
