#pragma once
// A GoogleTest fixture for tests that run real `swarmsight container`
// processes: its own temporary folder and DDS domain, config files written
// there, one log per drone, and every container stopped (and stale Fast DDS
// shared memory removed) when the test ends.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>

#include "test_support.hpp"

namespace swarmsight::testing {

class ContainerTest : public ::testing::Test {
 protected:
  /// component_path: extra folder searched for component libraries (fakes); "" = none.
  explicit ContainerTest(std::string component_path = "") : component_path_(std::move(component_path)) {}

  void SetUp() override {
    unique_domain();
    dir_ = temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    group_.stop_all(std::chrono::seconds(3));
    runtime::clean_stale_shm();
  }
  std::string write_config(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  size_t start_drone(uint32_t id, const std::string& config) {
    std::vector<std::string> env;
    if (!component_path_.empty()) env.push_back("SWARMSIGHT_COMPONENT_PATH=" + component_path_);
    return group_.spawn("drone_" + std::to_string(id),
                        {swarmsight_binary(), "container", "--drone-id", std::to_string(id), "--config", config}, env,
                        dir_ + "/drone_" + std::to_string(id) + ".log");
  }
  std::string log_of(uint32_t id) { return read_file(dir_ + "/drone_" + std::to_string(id) + ".log"); }

  std::string dir_;
  runtime::ProcessGroup group_;

 private:
  std::string component_path_;
};

}  // namespace swarmsight::testing
