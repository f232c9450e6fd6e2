#include "swarmsight/ros2/message_definitions.hpp"

#include <functional>
#include <regex>
#include <set>
#include <unordered_set>

namespace swarmsight::ros2 {

namespace {

// rosbag2's own patterns (rosbag2_cpp local_message_definition_source.cpp), so
// the same dependencies are found in the same order.
const std::regex& package_type_re() {
  static const std::regex re(R"(^([a-zA-Z0-9_]+)/(?:msg/|srv/)?([a-zA-Z0-9_]+)$)");
  return re;
}
const std::regex& field_type_re() {
  static const std::regex re(R"((?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+)");
  return re;
}

bool is_primitive(const std::string& t) {
  static const std::unordered_set<std::string> prim{"bool",   "byte",  "char",   "float32", "float64",
                                                    "int8",   "uint8", "int16",  "uint16",  "int32",
                                                    "uint32", "int64", "uint64", "string"};
  return prim.count(t) > 0;
}

}  // namespace

std::vector<std::string> msg_dependencies(const std::string& text, const std::string& package) {
  std::set<std::string> deps;  // rosbag2 keeps them in a std::set: sorted
  for (auto it = std::sregex_iterator(text.begin(), text.end(), field_type_re()); it != std::sregex_iterator(); ++it) {
    std::string type = (*it)[1];
    if (is_primitive(type)) continue;
    deps.insert(type.find('/') == std::string::npos ? package + "/" + type : type);
  }
  return {deps.begin(), deps.end()};
}

std::optional<std::string> full_message_definition(const std::string& ros_type) {
  const auto& texts = embedded_msg_texts();
  // "pkg/Type" or "pkg/msg/Type" -> (package, text)
  auto lookup = [&](const std::string& name) -> std::optional<std::pair<std::string, const std::string*>> {
    std::smatch m;
    if (!std::regex_match(name, m, package_type_re())) return std::nullopt;
    const auto it = texts.find(m[1].str() + "/msg/" + m[2].str());
    if (it == texts.end()) return std::nullopt;
    return std::make_pair(m[1].str(), &it->second);
  };
  std::set<std::string> seen;
  bool missing = false;
  constexpr int kMaxDepth = 50;  // rosbag2's ROSBAG2_CPP_LOCAL_MESSAGE_DEFINITION_SOURCE_MAX_RECURSION_DEPTH
  std::function<std::string(const std::string&, int)> append = [&](const std::string& name, int depth) {
    const auto spec = lookup(name);
    if (!spec || depth <= 0) {
      missing = true;
      return std::string();
    }
    std::string out = *spec->second;
    for (const auto& dep : msg_dependencies(*spec->second, spec->first)) {
      if (!seen.insert(dep).second) continue;
      out += "\n================================================================================\nMSG: " + dep + "\n";
      out += append(dep, depth - 1);
    }
    return out;
  };
  std::string text = append(ros_type, kMaxDepth);
  if (missing) return std::nullopt;
  return text;
}

}  // namespace swarmsight::ros2
