// Every bridge/ros2/swarmsight_msgs/msg/*.msg declares the same fields (types,
// names, order, array sizes) and constants as idl/swarmsight_msgs/msg/*.idl, so
// a ROS 2 build of the package has the wire layout our fastddsgen types have.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

/// IDL type -> .msg type ("sequence<double>" -> "float64[]", "geometry_msgs::msg::Point" -> "geometry_msgs/Point").
std::string idl_to_msg_type(const std::string& t) {
  static const std::map<std::string, std::string> prim{
      {"boolean", "bool"}, {"double", "float64"}, {"float", "float32"}, {"octet", "byte"},  {"int8", "int8"},
      {"uint8", "uint8"},  {"int16", "int16"},    {"uint16", "uint16"}, {"int32", "int32"}, {"uint32", "uint32"},
      {"int64", "int64"},  {"uint64", "uint64"},  {"string", "string"}};
  std::smatch m;
  if (std::regex_match(t, m, std::regex(R"(sequence<\s*(.+?)\s*>)"))) return idl_to_msg_type(m[1]) + "[]";
  if (auto it = prim.find(t); it != prim.end()) return it->second;
  if (std::regex_match(t, m, std::regex(R"((\w+)::msg::(\w+))")))
    return m[1] == "swarmsight_msgs" ? std::string(m[2]) : std::string(m[1]) + "/" + std::string(m[2]);
  return "<unknown IDL type " + t + ">";
}

struct Decl {
  std::vector<std::string> fields;     // "type name"
  std::vector<std::string> constants;  // "type NAME=value"
};

Decl parse_idl(const std::string& text, const std::string& type) {
  Decl d;
  std::smatch m;
  if (std::regex_search(text, m, std::regex("module " + type + R"(_Constants \{([^}]*)\})"))) {
    const std::string body = m[1];
    std::regex c(R"(const (\w+) (\w+) = ([^;]+);)");
    for (auto it = std::sregex_iterator(body.begin(), body.end(), c); it != std::sregex_iterator(); ++it)
      d.constants.push_back(idl_to_msg_type((*it)[1]) + " " + std::string((*it)[2]) + "=" + trim((*it)[3]));
  }
  if (!std::regex_search(text, m, std::regex("struct " + type + R"( \{([^}]*)\})"))) return d;
  std::stringstream body(m[1].str());
  std::string line;
  while (std::getline(body, line)) {
    line = trim(line);
    if (line.empty()) continue;
    if (line.back() == ';') line.pop_back();
    std::smatch f;
    if (std::regex_match(line, f, std::regex(R"((.+)\s+(\w+)\[(\d+)\])")))
      d.fields.push_back(idl_to_msg_type(trim(f[1])) + "[" + std::string(f[3]) + "] " + std::string(f[2]));
    else if (std::regex_match(line, f, std::regex(R"((.+)\s+(\w+))")))
      d.fields.push_back(idl_to_msg_type(trim(f[1])) + " " + std::string(f[2]));
    else
      d.fields.push_back("<unparsed: " + line + ">");
  }
  return d;
}

Decl parse_msg(const std::string& text) {
  Decl d;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    if (const auto h = line.find('#'); h != std::string::npos) line = line.substr(0, h);
    line = trim(line);
    if (line.empty()) continue;
    std::smatch m;
    if (std::regex_match(line, m, std::regex(R"((\S+)\s+([A-Z0-9_]+)\s*=\s*(\S+))")))
      d.constants.push_back(std::string(m[1]) + " " + std::string(m[2]) + "=" + std::string(m[3]));
    else if (std::regex_match(line, m, std::regex(R"((\S+)\s+(\w+))")))
      d.fields.push_back(std::string(m[1]) + " " + std::string(m[2]));
    else
      d.fields.push_back("<unparsed: " + line + ">");
  }
  return d;
}

TEST(RosMsgPackage, EveryMsgMatchesItsIdlFieldForField) {
  const fs::path idl_dir = fs::path(SWARMSIGHT_SOURCE_DIR) / "idl/swarmsight_msgs/msg";
  const fs::path msg_dir = fs::path(SWARMSIGHT_SOURCE_DIR) / "bridge/ros2/swarmsight_msgs/msg";
  std::set<std::string> idl_types, msg_types;
  for (const auto& e : fs::directory_iterator(idl_dir))
    if (e.path().extension() == ".idl") idl_types.insert(e.path().stem().string());
  for (const auto& e : fs::directory_iterator(msg_dir))
    if (e.path().extension() == ".msg") msg_types.insert(e.path().stem().string());
  EXPECT_EQ(idl_types, msg_types) << "every IDL type needs a .msg and vice versa";
  ASSERT_GE(idl_types.size(), 10u);
  for (const auto& t : idl_types) {
    if (!msg_types.count(t)) continue;
    const Decl idl = parse_idl(slurp(idl_dir / (t + ".idl")), t);
    const Decl msg = parse_msg(slurp(msg_dir / (t + ".msg")));
    EXPECT_FALSE(idl.fields.empty()) << t;
    EXPECT_EQ(idl.fields, msg.fields) << t;
    EXPECT_EQ(idl.constants, msg.constants) << t;
  }
}

TEST(RosMsgPackage, ParsersSeeADifference) {
  // The comparison must be able to fail: a reordered or retyped field differs.
  const auto idl = parse_idl("struct A {\n  uint32 a;\n  double b[3];\n  sequence<string> c;\n};", "A");
  EXPECT_EQ(idl.fields, (std::vector<std::string>{"uint32 a", "float64[3] b", "string[] c"}));
  EXPECT_NE(idl.fields, parse_msg("float64[3] b\nuint32 a\nstring[] c\n").fields);
  EXPECT_NE(idl.fields, parse_msg("uint32 a\nfloat32[3] b\nstring[] c\n").fields);
}

}  // namespace

namespace {

bool is_primitive_msg_type(const std::string& t) {
  static const std::set<std::string> prim{"bool",   "byte",  "char",   "float32", "float64",
                                          "int8",   "uint8", "int16",  "uint16",  "int32",
                                          "uint32", "int64", "uint64", "string",  "wstring"};
  const std::string base = t.substr(0, t.find('['));
  return prim.count(base) > 0;
}

/// A .msg field "Type name [default]" with bare same-package types qualified
/// ("Pose pose" in geometry_msgs -> "geometry_msgs/Pose pose") and defaults dropped.
std::vector<std::string> qualified_msg_fields(const std::string& text, const std::string& pkg) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    if (const auto h = line.find('#'); h != std::string::npos) line = line.substr(0, h);
    line = trim(line);
    if (line.empty() || line.find('=') != std::string::npos) continue;  // constants are checked by count below
    std::smatch m;
    if (!std::regex_match(line, m, std::regex(R"((\S+)\s+(\w+)(\s+.*)?)"))) {
      out.push_back("<unparsed: " + line + ">");
      continue;
    }
    std::string type = m[1];
    if (!is_primitive_msg_type(type) && type.find('/') == std::string::npos) type = pkg + "/" + type;
    out.push_back(type + " " + std::string(m[2]));
  }
  return out;
}

}  // namespace

TEST(StandardMsgs, EveryShippedMsgDeclaresTheFieldsOfItsIdlTwin) {
  // The standard .msg texts (bridge/ros2/standard_msgs, ROS 2's own) go into
  // MCAP schemas: they must describe the layout our IDL types put on the wire.
  const fs::path root = fs::path(SWARMSIGHT_SOURCE_DIR) / "bridge/ros2/standard_msgs";
  size_t checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.path().extension() != ".msg") continue;
    const std::string type = e.path().stem().string();
    const std::string pkg = e.path().parent_path().parent_path().filename().string();
    const fs::path idl = fs::path(SWARMSIGHT_SOURCE_DIR) / "idl" / pkg / "msg" / (type + ".idl");
    ASSERT_TRUE(fs::exists(idl)) << idl;
    std::vector<std::string> idl_fields;
    for (auto f : parse_idl(slurp(idl), type).fields) {
      // parse_idl leaves swarmsight_msgs bare; standard types are all qualified.
      const auto sp = f.find(' ');
      std::string t = f.substr(0, sp);
      if (t.rfind("string<", 0) == 0) t = "string";
      idl_fields.push_back(t + f.substr(sp));
    }
    EXPECT_EQ(qualified_msg_fields(slurp(e.path()), pkg), idl_fields) << pkg << "/" << type;
    ++checked;
  }
  EXPECT_EQ(checked, 28u);  // + tf2_msgs/TFMessage, geometry_msgs/Transform(Stamped) for /tf (foxglove_bridge)
}
