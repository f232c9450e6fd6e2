#include "swarmsight/runtime/parameters.hpp"

#include <algorithm>

#include "swarmsight/runtime/logging.hpp"

namespace swarmsight::runtime {

const char* param_type_name(uint8_t type) {
  switch (type) {
    case kParamNotSet: return "not set";
    case kParamBool: return "bool";
    case kParamInteger: return "integer";
    case kParamDouble: return "double";
    case kParamString: return "string";
    case kParamByteArray: return "byte array";
    case kParamBoolArray: return "bool array";
    case kParamIntegerArray: return "integer array";
    case kParamDoubleArray: return "double array";
    case kParamStringArray: return "string array";
  }
  return "unknown type";
}

void NodeParameters::add(std::shared_ptr<ParameterSource> s) {
  std::lock_guard<std::mutex> l(mu_);
  for (auto& old : sources_) {
    if (typeid(*old) == typeid(*s)) {
      old = std::move(s);
      return;
    }
  }
  sources_.push_back(std::move(s));
}

std::shared_ptr<ParameterSource> NodeParameters::owner_of(const std::string& name) const {
  std::lock_guard<std::mutex> l(mu_);
  for (const auto& s : sources_)
    if (s->has(name)) return s;
  return nullptr;
}

std::vector<std::string> NodeParameters::names() const {
  std::vector<std::shared_ptr<ParameterSource>> sources;
  {
    std::lock_guard<std::mutex> l(mu_);
    sources = sources_;
  }
  std::vector<std::string> out;
  for (const auto& s : sources)
    for (auto& n : s->names())
      if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(std::move(n));
  std::sort(out.begin(), out.end());
  return out;
}

rcl::ListParametersResult NodeParameters::list(const std::vector<std::string>& prefixes, uint64_t depth) const {
  // rclcpp's NodeParameters::list_parameters: a name qualifies if no prefixes are given
  // and it is at most `depth` levels deep, or it equals a prefix, or it lies under one
  // (prefix + '.') at most `depth` levels below it.
  auto levels = [](const std::string& s) { return static_cast<uint64_t>(std::count(s.begin(), s.end(), '.')); };
  rcl::ListParametersResult out;
  for (const auto& n : names()) {
    bool ok = false;
    if (prefixes.empty()) {
      ok = depth == 0 || levels(n) < depth;
    } else {
      for (const auto& p : prefixes) {
        if (n == p) ok = true;
        else if (n.size() > p.size() + 1 && n.compare(0, p.size(), p) == 0 && n[p.size()] == '.')
          ok = ok || depth == 0 || levels(n.substr(p.size() + 1)) < depth;
      }
    }
    if (!ok) continue;
    out.names().push_back(n);
    const auto dot = n.rfind('.');
    if (dot != std::string::npos) {
      const std::string prefix = n.substr(0, dot);
      if (std::find(out.prefixes().begin(), out.prefixes().end(), prefix) == out.prefixes().end())
        out.prefixes().push_back(prefix);
    }
  }
  return out;
}

rcl::ParameterValue NodeParameters::get(const std::string& name) const {
  auto s = owner_of(name);
  return s ? s->get(name) : rcl::ParameterValue{};
}

rcl::ParameterDescriptor NodeParameters::describe(const std::string& name) const {
  auto s = owner_of(name);
  if (!s) {
    rcl::ParameterDescriptor d;
    d.name(name);
    return d;
  }
  auto d = s->describe(name);
  d.name(name);
  return d;
}

namespace {
rcl::SetParametersResult result(const std::string& why) {
  rcl::SetParametersResult r;
  r.successful(why.empty());
  r.reason(why);
  return r;
}
}  // namespace

std::vector<rcl::SetParametersResult> NodeParameters::set(const std::vector<rcl::Parameter>& params,
                                                          std::vector<rcl::Parameter>* changed) {
  std::vector<rcl::SetParametersResult> out;
  for (const auto& p : params) {
    out.push_back(set_atomically({p}, changed));
  }
  return out;
}

rcl::SetParametersResult NodeParameters::set_atomically(const std::vector<rcl::Parameter>& params,
                                                        std::vector<rcl::Parameter>* changed) {
  // Group by source, check every group, then apply all: nothing changes unless all pass.
  std::vector<std::pair<std::shared_ptr<ParameterSource>, std::vector<rcl::Parameter>>> groups;
  for (const auto& p : params) {
    auto s = owner_of(p.name());
    if (!s) return result("parameter '" + p.name() + "' is not declared");
    auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == s; });
    if (it == groups.end()) {
      groups.push_back({s, {}});
      it = groups.end() - 1;
    }
    it->second.push_back(p);
  }
  for (const auto& [s, ch] : groups) {
    const std::string why = s->check(ch);
    if (!why.empty()) return result(why);
  }
  for (auto& [s, ch] : groups) {
    s->apply(ch);
    if (changed)
      for (const auto& p : ch) {
        rcl::Parameter now;
        now.name(p.name());
        now.value(s->get(p.name()));  // as stored (an integer given for a double reads back as double)
        changed->push_back(now);
      }
  }
  return result("");
}

BuiltinParameters::BuiltinParameters(std::function<std::string()> get_level,
                                     std::function<void(const std::string&)> set_level, bool use_sim_time)
    : get_level_(std::move(get_level)), set_level_(std::move(set_level)), use_sim_time_(use_sim_time) {}

std::vector<std::string> BuiltinParameters::names() const { return {"log_level", "use_sim_time"}; }

bool BuiltinParameters::has(const std::string& name) const { return name == "log_level" || name == "use_sim_time"; }

rcl::ParameterValue BuiltinParameters::get(const std::string& name) const {
  rcl::ParameterValue v;
  if (name == "log_level") {
    v.type(kParamString);
    v.string_value(get_level_());
  } else if (name == "use_sim_time") {
    v.type(kParamBool);
    v.bool_value(use_sim_time_);
  }
  return v;
}

rcl::ParameterDescriptor BuiltinParameters::describe(const std::string& name) const {
  rcl::ParameterDescriptor d;
  d.name(name);
  if (name == "log_level") {
    d.type(kParamString);
    d.description("log level of this component (its console output and /rosout)");
    d.additional_constraints("one of {trace, debug, info, warn, error, off}");
  } else if (name == "use_sim_time") {
    d.type(kParamBool);
    d.description("follow /clock (read-only: the container's use_sim_time setting)");
    d.read_only(true);
  }
  return d;
}

std::string BuiltinParameters::check(const std::vector<rcl::Parameter>& changes) const {
  for (const auto& c : changes) {
    if (c.name() == "use_sim_time")
      return "parameter 'use_sim_time' is read-only: the container's clock source is fixed at start "
             "(container.use_sim_time)";
    if (c.name() != "log_level") return "parameter '" + c.name() + "' is not declared";
    if (c.value().type() != kParamString)
      return std::string("parameter 'log_level': wrong type: expected string, got ") +
             param_type_name(c.value().type());
    try {
      parse_level(c.value().string_value());
    } catch (const std::invalid_argument& e) {
      return "parameter 'log_level' = " + c.value().string_value() + " violates rule: " + e.what();
    }
  }
  return "";
}

void BuiltinParameters::apply(const std::vector<rcl::Parameter>& changes) {
  for (const auto& c : changes)
    if (c.name() == "log_level") set_level_(c.value().string_value());
}

std::shared_ptr<BuiltinParameters> make_builtin_parameters(std::shared_ptr<spdlog::logger> logger, bool use_sim_time) {
  std::weak_ptr<spdlog::logger> weak = logger;
  auto get = [weak]() -> std::string {
    auto l = weak.lock();
    if (!l) return "";
    switch (l->level()) {
      case spdlog::level::trace: return "trace";
      case spdlog::level::debug: return "debug";
      case spdlog::level::info: return "info";
      case spdlog::level::warn: return "warn";
      case spdlog::level::err: return "error";
      case spdlog::level::critical: return "error";
      default: return "off";
    }
  };
  auto set = [weak](const std::string& level) {
    if (auto l = weak.lock()) l->set_level(parse_level(level));
  };
  return std::make_shared<BuiltinParameters>(get, set, use_sim_time);
}

}  // namespace swarmsight::runtime
