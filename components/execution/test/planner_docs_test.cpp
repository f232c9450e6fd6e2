// docs/algorithms_planner.md lists every parameter of the planner, executor
// and known map; this keeps it in step with the visit() field lists.
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "swarmsight/execution/observation_executor_params.hpp"
#include "swarmsight/execution/executor_params.hpp"
#include "swarmsight/mapping/local_mapper_params.hpp"
#include "swarmsight/mapping/known_map.hpp"
#include "swarmsight/planning/yaw_planner_params.hpp"
#include "swarmsight/planning/planner_params.hpp"

namespace swarmsight {
namespace {

std::string read_doc() {
  std::ifstream f(std::string(SWARMSIGHT_SOURCE_DIR) + "/docs/algorithms_planner.md");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(PlannerDocs, ListPlannerParametersAsInTheCode) {
  EXPECT_NE(read_doc().find(params::markdown_table<planning::PlannerParams>()), std::string::npos)
      << "regenerate the PlannerParams table in docs/algorithms_planner.md:\n"
      << params::markdown_table<planning::PlannerParams>();
}

TEST(PlannerDocs, ListExecutorParametersAsInTheCode) {
  EXPECT_NE(read_doc().find(params::markdown_table<execution::ExecutorParams>()), std::string::npos)
      << params::markdown_table<execution::ExecutorParams>();
}

TEST(PlannerDocs, ListKnownMapParametersAsInTheCode) {
  EXPECT_NE(read_doc().find(params::markdown_table<mapping::KnownMapParams>()), std::string::npos)
      << params::markdown_table<mapping::KnownMapParams>();
}

TEST(PlannerDocs, ListTheComponentsOwnParametersAsInTheCode) {
  const std::string doc = read_doc();
  EXPECT_NE(doc.find(params::markdown_table<planning::PlannerComponentParams>()), std::string::npos)
      << params::markdown_table<planning::PlannerComponentParams>();
  EXPECT_NE(doc.find(params::markdown_table<execution::ExecutorComponentParams>()), std::string::npos)
      << params::markdown_table<execution::ExecutorComponentParams>();
  EXPECT_NE(doc.find(params::markdown_table<mapping::MapperComponentParams>()), std::string::npos)
      << params::markdown_table<mapping::MapperComponentParams>();
}

}  // namespace
}  // namespace swarmsight
