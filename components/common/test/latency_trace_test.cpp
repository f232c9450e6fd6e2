#include "swarmsight/common/latency_trace.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace swarmsight::common {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + "_{id}.csv")).string();
}

TEST(LatencyTrace, OffWithoutAPath) {
  LatencyTrace t;
  EXPECT_FALSE(t.on());
  EXPECT_EQ(t.line("1,2"), LatencyTrace::Write::kOff);
  EXPECT_EQ(t.lines_dropped(), 0u);
}

TEST(LatencyTrace, WritesTheHeaderAndLinesToThePathWithTheDroneId) {
  const std::string tmpl = temp_path("trace_lines");
  {
    LatencyTrace t(tmpl, 7, "latency_trace", "a,b");
    EXPECT_EQ(t.line("1,2"), LatencyTrace::Write::kWritten);
    EXPECT_EQ(t.path().find("{id}"), std::string::npos);
  }
  std::string path = tmpl;
  path.replace(path.find("{id}"), 4, "7");
  EXPECT_EQ(read_all(path), "# a,b\n1,2\n");
  std::filesystem::remove(path);
}

// A trace left on must not fill the disk: past the bound lines are counted.
TEST(LatencyTrace, StopsAtItsSizeBoundAndCountsTheLinesNotWritten) {
  const std::string tmpl = temp_path("trace_bound");
  std::string path = tmpl;
  path.replace(path.find("{id}"), 4, "1");
  {
    LatencyTrace t(tmpl, 1, "latency_trace", "x", /*max_bytes=*/4 + 3 * 4);  // "# x\n" + three "abc\n"
    for (int i = 0; i < 3; ++i) EXPECT_EQ(t.line("abc"), LatencyTrace::Write::kWritten);
    const auto w = t.line("abc");
    EXPECT_EQ(w, LatencyTrace::Write::kFull);
    ASSERT_TRUE(t.first_drop_message(w).has_value());
    EXPECT_NE(t.first_drop_message(w)->find("size bound"), std::string::npos);
    const auto w2 = t.line("abc");
    EXPECT_EQ(w2, LatencyTrace::Write::kFull);
    EXPECT_FALSE(t.first_drop_message(w2).has_value()) << "logged once";
    EXPECT_EQ(t.lines_dropped(), 2u);
  }
  EXPECT_EQ(read_all(path), "# x\nabc\nabc\nabc\n");
  std::filesystem::remove(path);
}

TEST(LatencyTrace, AFileThatCannotBeCreatedOrWrittenIsAParameterError) {
  EXPECT_THROW(LatencyTrace("/nonexistent_dir/trace.csv", 0, "latency_trace", "h"), params::ParamError);
  if (std::filesystem::exists("/dev/full")) {  // every write fails with ENOSPC
    EXPECT_THROW(LatencyTrace("/dev/full", 0, "latency_trace", "h"), params::ParamError);
  }
}

}  // namespace
}  // namespace swarmsight::common
