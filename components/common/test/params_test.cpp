#include "swarmsight/common/params.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace swarmsight::params {
namespace {

using ::testing::HasSubstr;

struct ExampleParams {
  double rate_hz = 20.0;
  int history = 10;
  bool enabled = true;
  std::string mode = "active";
  std::array<double, 3> sigma{0.1, 0.1, 0.05};
  template <class V>
  void visit(V& v) {
    v("rate_hz", rate_hz, "Hz", "publication rate", positive());
    v("history", history, "1", "samples kept", range(1, 100));
    v("enabled", enabled, "", "on or off");
    v("mode", mode, "", "operating mode", one_of({"active", "passive"}));
    v("sigma", sigma, "m", "noise per axis", non_negative());
  }
  void check(Validator& v) {
    if (mode == "passive" && rate_hz > 100.0)
      v.fail_rule("rate_hz", std::to_string(rate_hz), "<= 100 when mode is passive");
  }
};

std::string error_of(const std::string& yaml) {
  try {
    load<ExampleParams>(YAML::Load(yaml), "component 'example'");
  } catch (const ParamError& e) {
    return e.what();
  }
  return "";
}

TEST(Params, NullNodeGivesDefaults) {
  const auto sut = load<ExampleParams>(YAML::Node(), "component 'example'");
  EXPECT_DOUBLE_EQ(sut.rate_hz, 20.0);
  EXPECT_EQ(sut.mode, "active");
}

TEST(Params, ReadsEveryFieldType) {
  const auto sut = load<ExampleParams>(
      YAML::Load("{rate_hz: 5.5, history: 3, enabled: false, mode: passive, sigma: [1, 2, 3]}"), "x");
  EXPECT_DOUBLE_EQ(sut.rate_hz, 5.5);
  EXPECT_EQ(sut.history, 3);
  EXPECT_FALSE(sut.enabled);
  EXPECT_EQ(sut.mode, "passive");
  EXPECT_DOUBLE_EQ(sut.sigma[2], 3.0);
}

TEST(Params, UnknownKeyNamesKeyOwnerAndKnownKeys) {
  const auto msg = error_of("{rate_hz: 5, rat_hz: 3}");
  EXPECT_THAT(msg, HasSubstr("component 'example'"));
  EXPECT_THAT(msg, HasSubstr("unknown parameter 'rat_hz'"));
  EXPECT_THAT(msg, HasSubstr("known: enabled, history, mode, rate_hz, sigma"));
}

TEST(Params, WrongTypeNamesKeyValueAndExpectedType) {
  const auto msg = error_of("{history: 2.5}");
  EXPECT_THAT(msg, HasSubstr("parameter 'history' = 2.5 has the wrong type: expected integer"));
  EXPECT_THAT(error_of("{rate_hz: fast}"), HasSubstr("'rate_hz' = fast has the wrong type: expected number"));
  EXPECT_THAT(error_of("{sigma: [1, 2]}"), HasSubstr("'sigma' = a list has the wrong type"));
}

TEST(Params, OutOfRangeNamesKeyValueAndRule) {
  EXPECT_THAT(error_of("{rate_hz: -1}"), HasSubstr("parameter 'rate_hz' = -1 violates rule: > 0"));
  EXPECT_THAT(error_of("{history: 0}"), HasSubstr("parameter 'history' = 0 violates rule: in [1, 100]"));
  EXPECT_THAT(error_of("{mode: sleepy}"),
              HasSubstr("parameter 'mode' = sleepy violates rule: one of {active, passive}"));
  EXPECT_THAT(error_of("{sigma: [0, -1, 0]}"),
              HasSubstr("parameter 'sigma' = [0, -1, 0] violates rule: >= 0 (every element)"));
}

TEST(Params, NanIsRejectedByEveryNumericRule) {
  EXPECT_THAT(error_of("{rate_hz: .nan}"), HasSubstr("'rate_hz' = nan violates rule"));
}

TEST(Params, CrossFieldCheckRuns) {
  EXPECT_THAT(error_of("{mode: passive, rate_hz: 200}"), HasSubstr("<= 100 when mode is passive"));
}

TEST(Params, NonMapIsAnError) {
  EXPECT_THAT(error_of("[1, 2]"), HasSubstr("parameters must be a YAML map"));
}

TEST(Params, MarkdownTableListsEveryField) {
  const auto md = markdown_table<ExampleParams>();
  EXPECT_THAT(md, HasSubstr("| `rate_hz` | number | Hz | 20 | > 0 | publication rate |"));
  EXPECT_THAT(md, HasSubstr("| `sigma` | list | m | [0.1, 0.1, 0.05]"));
}

}  // namespace
}  // namespace swarmsight::params
