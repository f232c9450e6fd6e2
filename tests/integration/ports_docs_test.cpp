// Ports that cannot drift from the docs (issue 13 item 5): every component is
// loaded into a real container (config/containers/ports.yaml) and
// `swarmsight container --list-ports` prints what the code declared. That
// must equal
//   * the component's `@component ... @endcomponent` block in its source
//     (`in:` / `out:` topic type [preset], `shares:` / `uses:` blackboard
//     objects), and
//   * docs/ports.md between its generated markers (scripts/gen_port_docs.sh).
// Per-drone topics are compared as /drone_<i>/ ("~/x", "/drone_3/x",
// "/drone_<drone>/x" alike).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <tuple>

#include "test_support.hpp"

namespace swarmsight {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// (direction, topic or blackboard:name, type, preset)
using Port = std::tuple<std::string, std::string, std::string, std::string>;
using PortsByComponent = std::map<std::string, std::set<Port>>;

std::string normalise_topic(std::string t) {
  if (!t.empty() && t[0] == '~') t = "/drone_<i>" + t.substr(1);
  return std::regex_replace(t, std::regex("^/drone_(<[a-z]+>|[0-9]+)/"), "/drone_<i>/");
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The @component blocks of every *_component.cpp under components/ and bridge/.
PortsByComponent blocks_in_sources() {
  PortsByComponent out;
  const std::regex head(R"re(^//\s+@component\s+([a-z_0-9]+))re");
  const std::regex port(R"re(^//\s+(in|out):\s+([~/][^\s]*)\s+([a-z_0-9]+/[A-Za-z0-9]+)\s+\[([a-z_]+)\])re");
  const std::regex shared(R"re(^//\s+(shares|uses):\s+"?([a-z_0-9.]+)"?\s+([A-Za-z_0-9:]+))re");
  for (const char* root : {"components", "bridge"}) {
    for (const auto& e : fs::recursive_directory_iterator(fs::path(testing::source_dir()) / root)) {
      const std::string name = e.path().filename().string();
      if (!e.is_regular_file() || name.size() < 14 || name.substr(name.size() - 14) != "_component.cpp") continue;
      if (e.path().string().find("/test/") != std::string::npos) continue;  // test fakes
      std::ifstream in(e.path());
      std::string line, current;
      while (std::getline(in, line)) {
        std::smatch m;
        if (std::regex_search(line, m, head)) {
          current = m[1];
          out[current];
        } else if (line.find("@endcomponent") != std::string::npos) {
          current.clear();
        } else if (!current.empty() && std::regex_search(line, m, port)) {
          out[current].insert({m[1] == "in" ? "in" : "out", normalise_topic(m[2]), m[3], m[4]});
        } else if (!current.empty() && std::regex_search(line, m, shared)) {
          out[current].insert({m[1] == "uses" ? "uses" : "shares", "blackboard:" + std::string(m[2]), m[3], "-"});
        }
      }
    }
  }
  return out;
}

/// `--list-ports` text lines: "<name> <-|->|=>|<= topic type [preset]".
PortsByComponent parse_listing(const std::string& text) {
  PortsByComponent out;
  const std::regex line_re(R"re(^([a-z_0-9]+) (<-|->|=>|<=) ([^\s]+) ([^\s]+) \[([a-z_]+)\]$)re");
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, line_re)) continue;
    const std::string dir = m[2] == "<-" ? "in" : m[2] == "->" ? "out" : m[2] == "=>" ? "shares" : "uses";
    const bool bb = dir == "shares" || dir == "uses";
    // The code names types "pkg/msg/Type" (rosidl); the blocks write "pkg/Type".
    const std::string type = bb ? std::string(m[4]) : std::regex_replace(std::string(m[4]), std::regex("/msg/"), "/");
    out[m[1]].insert({dir, bb ? std::string(m[3]) : normalise_topic(m[3]), type, bb ? "-" : std::string(m[5])});
  }
  return out;
}

std::string describe(const std::set<Port>& ports) {
  std::string s;
  for (const auto& [d, t, ty, q] : ports) s += "  " + d + " " + t + " " + ty + " [" + q + "]\n";
  return s;
}

class PortsDocs : public ::testing::Test {
 protected:
  void SetUp() override {
    // ports.yaml names the scenario relative to the repository root.
    std::string cfg = read_file(fs::path(testing::source_dir()) / "config/containers/ports.yaml");
    cfg = std::regex_replace(cfg, std::regex("scenario: config/"), "scenario: " + testing::source_dir() + "/config/");
    config_ = fs::temp_directory_path() / ("swarmsight_ports_" + std::to_string(getpid()) + ".yaml");
    std::ofstream(config_) << cfg;
  }
  void TearDown() override { fs::remove(config_); }

  std::string list(const std::string& format) {
    const fs::path out = fs::temp_directory_path() / ("swarmsight_ports_" + std::to_string(getpid()) + ".out");
    const std::string cmd = testing::swarmsight_binary() + " container --drone-id 0 --config " + config_.string() +
                            " --domain " + std::to_string(testing::unique_domain()) +
                            " --list-ports --list-format " + format + " --duration 0.05 > " + out.string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    std::string text = read_file(out);
    fs::remove(out);
    EXPECT_EQ(rc, 0) << text;
    return text;
  }
  fs::path config_;
};

TEST_F(PortsDocs, EveryComponentBlockListsExactlyThePortsItsCodeDeclares) {
  const PortsByComponent code = parse_listing(list("text"));
  const PortsByComponent blocks = blocks_in_sources();
  ASSERT_GE(code.size(), 12u) << "ports.yaml should load every component";
  for (const auto& [name, ports] : code) {
    ASSERT_TRUE(blocks.count(name)) << name << " has no @component block";
    EXPECT_EQ(blocks.at(name), ports) << name << ": @component block\n"
                                      << describe(blocks.at(name)) << "code (--list-ports)\n"
                                      << describe(ports);
  }
  for (const auto& [name, ports] : blocks)
    EXPECT_TRUE(code.count(name)) << name << " has an @component block but is not in config/containers/ports.yaml";
}

TEST_F(PortsDocs, DocsPortsMdIsWhatTheCodeGenerates) {
  const std::string generated = list("markdown");
  const std::string doc = read_file(fs::path(testing::source_dir()) / "docs/ports.md");
  const std::string begin = "<!-- generated by scripts/gen_port_docs.sh: begin -->\n";
  const std::string end = "<!-- generated by scripts/gen_port_docs.sh: end -->";
  const auto b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos) << "docs/ports.md lacks the begin marker";
  ASSERT_NE(e, std::string::npos) << "docs/ports.md lacks the end marker";
  // The container's log lines go to stderr and are mixed in: keep the tables.
  std::string tables;
  std::istringstream in(generated);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("### ", 0) == 0 || line.rfind("| ", 0) == 0 || line.empty()) tables += line + "\n";
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), tables)
      << "docs/ports.md is stale: run scripts/gen_port_docs.sh";
}

}  // namespace
}  // namespace swarmsight
