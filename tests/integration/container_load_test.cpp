// Loading components into an in-process container: every failure is a
// LoadError naming the component and the reason, never a crash or a hang.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "swarmsight/runtime/container.hpp"
#include "swarmsight/runtime/registry.hpp"
#include "test_support.hpp"

namespace swarmsight::runtime {
namespace {

using ::testing::HasSubstr;

class ContainerLoad : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::unique_domain();
    setenv("SWARMSIGHT_COMPONENT_PATH", SWARMSIGHT_FAKE_COMPONENT_DIR, 1);
  }
  static ContainerConfig config(const std::string& components_yaml, const std::string& extra = "") {
    return ContainerConfig::from_yaml(YAML::Load("{container: {status_period_s: 0" + extra + "}, components: " +
                                                 components_yaml + "}"),
                                      "inline.yaml", 5);
  }
  static std::string load_error(const ContainerConfig& cfg) {
    Container sut(cfg);
    try {
      sut.load();
    } catch (const LoadError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(ContainerLoad, UnknownComponentNamesTheLibraryAndWhereItLooked) {
  const auto msg = load_error(config("[{component: no_such_thing}]"));
  EXPECT_THAT(msg, HasSubstr("component 'no_such_thing': library libswarmsight_no_such_thing.so not found in ["));
  EXPECT_THAT(msg, HasSubstr(SWARMSIGHT_FAKE_COMPONENT_DIR));
}

TEST_F(ContainerLoad, ThrowingConstructorIsReportedWithNameAndReason) {
  const auto msg = load_error(config("[{component: fake_throwing}]"));
  EXPECT_THAT(msg, HasSubstr("component 'fake_throwing' (fake_throwing): constructor failed: fake failure: camera not connected"));
}

TEST_F(ContainerLoad, LibraryThatRegistersAnotherNameIsAnError) {
  EXPECT_THAT(load_error(config("[{component: fake_misnamed}]")),
              HasSubstr("loaded but registered no component named 'fake_misnamed'"));
}

TEST_F(ContainerLoad, CorruptLibraryGivesTheLoaderMessage) {
  const auto msg = load_error(config("[{component: fake_corrupt}]"));
  EXPECT_THAT(msg, HasSubstr("component 'fake_corrupt': cannot load"));
  EXPECT_THAT(msg, HasSubstr("libswarmsight_fake_corrupt.so"));
}

TEST_F(ContainerLoad, BadParameterNamesComponentKeyValueAndRule) {
  const auto msg = load_error(config("[{component: state_publisher, params: {rate_hz: -5}}]"));
  EXPECT_THAT(msg, HasSubstr("component 'state_publisher' (inline.yaml): parameter 'rate_hz' = -5 violates rule: in [0.1, 200]"));
}

TEST_F(ContainerLoad, UnknownParameterNamesComponentAndKey) {
  const auto msg = load_error(config("[{component: swarm_monitor, name: mon, params: {dead_after: 1}}]"));
  EXPECT_THAT(msg, HasSubstr("component 'mon' (inline.yaml): unknown parameter 'dead_after'"));
}

TEST_F(ContainerLoad, ContinueModeRunsWithoutTheBrokenComponent) {
  Container sut(config("[{component: fake_throwing}, {component: swarm_monitor}]", ", on_load_error: continue"));
  ASSERT_NO_THROW(sut.load());
  ASSERT_EQ(sut.failures().size(), 1u);
  EXPECT_THAT(sut.failures()[0], HasSubstr("fake_throwing"));
  ASSERT_EQ(sut.components().size(), 1u);
  EXPECT_EQ(sut.components()[0]->name(), "swarm_monitor");
  sut.start();
  sut.shutdown();
}

TEST_F(ContainerLoad, DeclaredPortsAreListed) {
  Container sut(config("[{component: state_publisher}]"));
  sut.load();
  const auto& ports = sut.find("state_publisher")->ports();
  ASSERT_EQ(ports.size(), 2u);
  EXPECT_EQ(ports[0].ros_topic, "/swarm/states");
  EXPECT_EQ(ports[0].direction, PortInfo::Direction::kOut);
  EXPECT_EQ(ports[1].ros_topic, "/drone_5/vio/odometry");
  EXPECT_EQ(ports[1].qos, QosPreset::kSensor);
}

TEST_F(ContainerLoad, PerComponentLogLevelAndDedicatedThread) {
  Container sut(config("[{component: state_publisher, log_level: debug, dedicated_thread: true,"
                       " params: {source: hover}}, {component: swarm_monitor, log_level: error}]"));
  sut.load();
  EXPECT_EQ(spdlog::get("drone_5.state_publisher")->level(), spdlog::level::debug);
  EXPECT_EQ(spdlog::get("drone_5.swarm_monitor")->level(), spdlog::level::err);
  EXPECT_NE(&sut.find("state_publisher")->context().executor, &sut.find("swarm_monitor")->context().executor);
  EXPECT_NE(sut.find("state_publisher")->context().executor, sut.find("swarm_monitor")->context().executor);
  sut.start();
  sut.shutdown();
}

}  // namespace
}  // namespace swarmsight::runtime
