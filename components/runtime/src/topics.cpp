#include "swarmsight/runtime/topics.hpp"

#include <cctype>

namespace swarmsight::runtime {

std::string dds_topic_name(const std::string& n) {
  auto bad = [&](const char* why) {
    return std::invalid_argument("invalid ROS topic name '" + n + "': " + why);
  };
  if (n.empty() || n[0] != '/') throw bad("must start with '/'");
  if (n.size() > 1 && n.back() == '/') throw bad("must not end with '/'");
  if (n.find("//") != std::string::npos) throw bad("must not contain '//'");
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/'))
      throw bad("only letters, digits, '_' and '/' are allowed");
  for (size_t i = 0; i + 1 < n.size(); ++i)
    if (n[i] == '/' && std::isdigit(static_cast<unsigned char>(n[i + 1])))
      throw bad("a name token must not start with a digit");
  return "rt" + n;
}

void check_node_name(const std::string& n) {
  auto bad = [&](const char* why) { return std::invalid_argument("invalid ROS node name '" + n + "': " + why); };
  if (n.empty()) throw bad("must not be empty");
  if (n.size() > 255) throw bad("must be at most 255 characters");
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
      throw bad("only letters, digits and '_' are allowed");
  if (std::isdigit(static_cast<unsigned char>(n[0]))) throw bad("must not start with a digit");
}

void check_node_namespace(const std::string& n) {
  auto bad = [&](const char* why) { return std::invalid_argument("invalid ROS namespace '" + n + "': " + why); };
  if (n.empty() || n[0] != '/') throw bad("must start with '/'");
  if (n.size() > 255) throw bad("must be at most 255 characters");
  if (n.size() > 1 && n.back() == '/') throw bad("must not end with '/'");
  if (n.find("//") != std::string::npos) throw bad("must not contain '//'");
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/'))
      throw bad("only letters, digits, '_' and '/' are allowed");
  for (size_t i = 0; i + 1 < n.size(); ++i)
    if (n[i] == '/' && std::isdigit(static_cast<unsigned char>(n[i + 1])))
      throw bad("a name token must not start with a digit");
}

std::string expand_topic(const std::string& name, uint32_t drone_id) {
  if (!name.empty() && name[0] == '~') return "/" + drone_ns(drone_id) + name.substr(1);
  return name;
}

}  // namespace swarmsight::runtime

namespace swarmsight::runtime {

// Same rules as a topic name (rmw validates service names alike); "rt" + name -> "rq"/"rr".
std::string dds_request_topic(const std::string& ros_service) {
  return "rq" + dds_topic_name(ros_service).substr(2) + "Request";
}

std::string dds_reply_topic(const std::string& ros_service) {
  return "rr" + dds_topic_name(ros_service).substr(2) + "Reply";
}

}  // namespace swarmsight::runtime
