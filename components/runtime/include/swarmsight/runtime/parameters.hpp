#pragma once
// ROS 2 parameters of a node, from the component's validated params structs (pure logic, no
// DDS): what `ros2 param list/get/set/describe` see through the parameter services
// (parameter_server.hpp).
//
// Every field a component loads with load_params<P>() becomes a parameter of its node, named
// by its YAML key, typed as ROS 2 types it (bool, integer, double, string, arrays), described
// by the field's doc, unit and rule. Fields are read-only unless the component names them as
// safe to change while running (Component::allow_runtime_change): a change then goes through
// the very validation that loading does (params::validate, the struct's own check()), and a
// refusal returns the rule that failed in SetParametersResult.reason. set_atomically is all or
// nothing; set applies each parameter on its own (rclcpp's semantics).
#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "swarmsight/common/params.hpp"
#include "swarmsight/msg_types.hpp"
#include "swarmsight/runtime/logging.hpp"

namespace swarmsight::runtime {

namespace rcl = rcl_interfaces::msg;

/// rcl_interfaces/msg/ParameterType constants.
enum ParamType : uint8_t {
  kParamNotSet = 0,
  kParamBool = 1,
  kParamInteger = 2,
  kParamDouble = 3,
  kParamString = 4,
  kParamByteArray = 5,
  kParamBoolArray = 6,
  kParamIntegerArray = 7,
  kParamDoubleArray = 8,
  kParamStringArray = 9,
};

/// "double", "integer", ... (ROS 2's names of the types, for messages).
const char* param_type_name(uint8_t type);

/// A group of parameters with one owner (a params struct, or a node's built-ins).
class ParameterSource {
 public:
  virtual ~ParameterSource() = default;
  virtual std::vector<std::string> names() const = 0;
  virtual bool has(const std::string& name) const = 0;
  virtual rcl::ParameterValue get(const std::string& name) const = 0;
  virtual rcl::ParameterDescriptor describe(const std::string& name) const = 0;
  /// Whether `changes` (names of this source only) can be applied together: "" or the reason.
  virtual std::string check(const std::vector<rcl::Parameter>& changes) const = 0;
  /// Applies changes that check() accepted.
  virtual void apply(const std::vector<rcl::Parameter>& changes) = 0;
};

namespace detail {

template <class T>
constexpr uint8_t ros_type_of() {
  using params::detail::is_std_array;
  using params::detail::is_std_vector;
  if constexpr (std::is_same_v<T, bool>) return kParamBool;
  else if constexpr (std::is_integral_v<T>) return kParamInteger;
  else if constexpr (std::is_floating_point_v<T>) return kParamDouble;
  else if constexpr (std::is_same_v<T, std::string>) return kParamString;
  else if constexpr (is_std_vector<T>::value || is_std_array<T>::value) {
    using E = typename T::value_type;
    if constexpr (std::is_same_v<E, bool>) return kParamBoolArray;
    else if constexpr (std::is_integral_v<E>) return kParamIntegerArray;
    else if constexpr (std::is_floating_point_v<E>) return kParamDoubleArray;
    else if constexpr (std::is_same_v<E, std::string>) return kParamStringArray;
    else return kParamNotSet;
  } else {
    return kParamNotSet;
  }
}

template <class T>
rcl::ParameterValue to_value(const T& v) {
  rcl::ParameterValue out;
  out.type(ros_type_of<T>());
  if constexpr (std::is_same_v<T, bool>) out.bool_value(v);
  else if constexpr (std::is_integral_v<T>) out.integer_value(static_cast<int64_t>(v));
  else if constexpr (std::is_floating_point_v<T>) out.double_value(static_cast<double>(v));
  else if constexpr (std::is_same_v<T, std::string>) out.string_value(v);
  else if constexpr (params::detail::is_std_vector<T>::value || params::detail::is_std_array<T>::value) {
    using E = typename T::value_type;
    for (const auto& e : v) {
      if constexpr (std::is_same_v<E, bool>) out.bool_array_value().push_back(e);
      else if constexpr (std::is_integral_v<E>) out.integer_array_value().push_back(static_cast<int64_t>(e));
      else if constexpr (std::is_floating_point_v<E>) out.double_array_value().push_back(static_cast<double>(e));
      else if constexpr (std::is_same_v<E, std::string>) out.string_array_value().push_back(e);
    }
  }
  return out;
}

/// Assigns `in` to `v` if the types agree; else the reason. A double field also takes an
/// integer (`ros2 param set ... 1` sends one); nothing else converts.
template <class T>
std::string from_value(const rcl::ParameterValue& in, T& v) {
  const uint8_t want = ros_type_of<T>();
  const bool int_for_double = want == kParamDouble && in.type() == kParamInteger;
  if (in.type() != want && !int_for_double)
    return std::string("wrong type: expected ") + param_type_name(want) + ", got " + param_type_name(in.type());
  if constexpr (std::is_same_v<T, bool>) v = in.bool_value();
  else if constexpr (std::is_integral_v<T>) {
    if (in.integer_value() < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
        static_cast<long double>(in.integer_value()) > static_cast<long double>(std::numeric_limits<T>::max()))
      return "integer out of the type's range";
    v = static_cast<T>(in.integer_value());
  } else if constexpr (std::is_floating_point_v<T>) {
    v = static_cast<T>(int_for_double ? static_cast<double>(in.integer_value()) : in.double_value());
  } else if constexpr (std::is_same_v<T, std::string>) {
    v = in.string_value();
  } else if constexpr (params::detail::is_std_vector<T>::value || params::detail::is_std_array<T>::value) {
    using E = typename T::value_type;
    std::vector<E> tmp;
    if constexpr (std::is_same_v<E, bool>) tmp.assign(in.bool_array_value().begin(), in.bool_array_value().end());
    else if constexpr (std::is_integral_v<E>)
      for (auto x : in.integer_array_value()) tmp.push_back(static_cast<E>(x));
    else if constexpr (std::is_floating_point_v<E>)
      for (auto x : in.double_array_value()) tmp.push_back(static_cast<E>(x));
    else if constexpr (std::is_same_v<E, std::string>) tmp = in.string_array_value();
    if constexpr (params::detail::is_std_array<T>::value) {
      if (tmp.size() != v.size()) return "expected a list of " + std::to_string(v.size()) + " elements";
      std::copy(tmp.begin(), tmp.end(), v.begin());
    } else {
      v = tmp;
    }
  }
  return "";
}

/// Visits a params struct and does one thing per field.
struct FieldNames {
  std::vector<std::string> names;
  template <class T>
  void operator()(const char* key, T&, const char*, const char*, const params::Rule& = params::any()) {
    names.emplace_back(key);
  }
};
struct FieldGetter {
  const std::string& name;
  std::optional<rcl::ParameterValue> value;
  template <class T>
  void operator()(const char* key, T& v, const char*, const char*, const params::Rule& = params::any()) {
    if (name == key) value = to_value(v);
  }
};
struct FieldDescriber {
  const std::string& name;
  std::optional<rcl::ParameterDescriptor> d;
  template <class T>
  void operator()(const char* key, T&, const char* unit, const char* doc, const params::Rule& rule = params::any()) {
    if (name != key) return;
    rcl::ParameterDescriptor out;
    out.name(key);
    out.type(ros_type_of<T>());
    out.description(std::string(doc) + (unit && *unit ? std::string(" [") + unit + "]" : ""));
    out.additional_constraints(rule.describe);
    d = out;
  }
};
struct FieldSetter {
  const std::string& name;
  const rcl::ParameterValue& value;
  bool found = false;
  std::string error;
  template <class T>
  void operator()(const char* key, T& v, const char*, const char*, const params::Rule& = params::any()) {
    if (name != key) return;
    found = true;
    error = from_value(value, v);
  }
};

}  // namespace detail

/// The fields of one params struct P as parameters. `owner` names it in refusals.
template <class P>
class StructParameters : public ParameterSource {
 public:
  StructParameters(const P& current, std::string owner) : current_(current), owner_(std::move(owner)) {}

  /// Fields that may change at run time, and what to do with a validated new P (called with
  /// the full struct after a change was accepted; runs on the caller's thread).
  void allow_runtime_change(std::set<std::string> names, std::function<void(const P&)> on_change) {
    std::lock_guard<std::mutex> l(mu_);
    settable_ = std::move(names);
    on_change_ = std::move(on_change);
  }
  void set_read_only_reason(std::string why) { read_only_reason_ = std::move(why); }
  P current() const {
    std::lock_guard<std::mutex> l(mu_);
    return current_;
  }

  std::vector<std::string> names() const override {
    std::lock_guard<std::mutex> l(mu_);
    detail::FieldNames v;
    P copy = current_;
    copy.visit(v);
    return v.names;
  }
  bool has(const std::string& name) const override {
    for (const auto& n : names())
      if (n == name) return true;
    return false;
  }
  rcl::ParameterValue get(const std::string& name) const override {
    std::lock_guard<std::mutex> l(mu_);
    P copy = current_;
    detail::FieldGetter v{name, std::nullopt};
    copy.visit(v);
    return v.value.value_or(rcl::ParameterValue{});
  }
  rcl::ParameterDescriptor describe(const std::string& name) const override {
    std::lock_guard<std::mutex> l(mu_);
    P copy = current_;
    detail::FieldDescriber v{name, std::nullopt};
    copy.visit(v);
    rcl::ParameterDescriptor d = v.d.value_or(rcl::ParameterDescriptor{});
    d.read_only(!settable_.count(name));
    if (d.read_only()) d.description(d.description() + " (read-only: " + read_only_reason_ + ")");
    return d;
  }
  std::string check(const std::vector<rcl::Parameter>& changes) const override {
    std::lock_guard<std::mutex> l(mu_);
    std::string why;
    changed(changes, why);
    return why;
  }
  void apply(const std::vector<rcl::Parameter>& changes) override {
    std::function<void(const P&)> cb;
    P next;
    {
      std::lock_guard<std::mutex> l(mu_);
      std::string why;
      auto p = changed(changes, why);
      if (!p) return;  // check() refused it: never applied
      current_ = *p;
      next = *p;
      cb = on_change_;
    }
    if (cb) cb(next);
  }

 private:
  /// current_ with `changes` applied and validated, or nullopt and the reason.
  std::optional<P> changed(const std::vector<rcl::Parameter>& changes, std::string& why) const {
    P next = current_;
    for (const auto& c : changes) {
      if (!settable_.count(c.name())) {
        why = "parameter '" + c.name() + "' is read-only: " + read_only_reason_;
        return std::nullopt;
      }
      detail::FieldSetter s{c.name(), c.value(), false, ""};
      next.visit(s);
      if (!s.found) {
        why = "parameter '" + c.name() + "' is not declared";
        return std::nullopt;
      }
      if (!s.error.empty()) {
        why = "parameter '" + c.name() + "': " + s.error;
        return std::nullopt;
      }
    }
    try {
      params::validate(next, owner_);
    } catch (const params::ParamError& e) {
      why = e.what();
      return std::nullopt;
    }
    return next;
  }

  mutable std::mutex mu_;
  P current_;
  std::string owner_;
  std::set<std::string> settable_;
  std::function<void(const P&)> on_change_;
  std::string read_only_reason_ = "read once at load; change it in the container config and restart the container";
};

/// All parameters of one node: its sources in order (a name belongs to the first that has it).
class NodeParameters {
 public:
  /// Adds a source (the node keeps it); replaces an earlier source of the same dynamic type
  /// (a component that loads the same params struct twice).
  void add(std::shared_ptr<ParameterSource> s);
  template <class S>
  std::shared_ptr<S> find() const {
    std::lock_guard<std::mutex> l(mu_);
    for (const auto& s : sources_)
      if (auto p = std::dynamic_pointer_cast<S>(s)) return p;
    return nullptr;
  }

  std::vector<std::string> names() const;
  /// rcl_interfaces ListParameters semantics: names under `prefixes` (all if empty) at most
  /// `depth` levels deep ('.' separates levels; 0 = any depth), and the prefixes seen.
  rcl::ListParametersResult list(const std::vector<std::string>& prefixes, uint64_t depth) const;
  /// PARAMETER_NOT_SET for an unknown name (rclcpp's get_parameters does the same).
  rcl::ParameterValue get(const std::string& name) const;
  rcl::ParameterDescriptor describe(const std::string& name) const;
  /// set_parameters: each parameter on its own; one result each.
  std::vector<rcl::SetParametersResult> set(const std::vector<rcl::Parameter>& params,
                                            std::vector<rcl::Parameter>* changed = nullptr);
  /// set_parameters_atomically: all or none.
  rcl::SetParametersResult set_atomically(const std::vector<rcl::Parameter>& params,
                                          std::vector<rcl::Parameter>* changed = nullptr);

 private:
  std::shared_ptr<ParameterSource> owner_of(const std::string& name) const;
  mutable std::mutex mu_;
  std::vector<std::shared_ptr<ParameterSource>> sources_;
};

/// A node's built-in parameters: `log_level` (settable: the component's spdlog level) and
/// `use_sim_time` (read-only: the container decides it).
class BuiltinParameters : public ParameterSource {
 public:
  BuiltinParameters(std::function<std::string()> get_level, std::function<void(const std::string&)> set_level,
                    bool use_sim_time);
  std::vector<std::string> names() const override;
  bool has(const std::string& name) const override;
  rcl::ParameterValue get(const std::string& name) const override;
  rcl::ParameterDescriptor describe(const std::string& name) const override;
  std::string check(const std::vector<rcl::Parameter>& changes) const override;
  void apply(const std::vector<rcl::Parameter>& changes) override;

 private:
  std::function<std::string()> get_level_;
  std::function<void(const std::string&)> set_level_;
  bool use_sim_time_;
};

/// log_level / use_sim_time of a node whose logger is `logger`.
std::shared_ptr<BuiltinParameters> make_builtin_parameters(std::shared_ptr<spdlog::logger> logger, bool use_sim_time);

}  // namespace swarmsight::runtime
