#pragma once
// Parameters as validated structs.
//
// A parameter struct lists its fields once, in a `visit` member template:
//
//   struct FilterParams {
//     double gate_probability = 0.999;  ///< [1] probability mass inside the gate
//     std::array<double, 3> q_distance{0.004, 0.004, 0.001};  ///< [m²/m]
//     template <class V> void visit(V& v) {
//       v("gate_probability", gate_probability, "1", "probability inside the chi2(3) gate",
//         params::open_range(0.0, 1.0));
//       v("q_distance", q_distance, "m^2/m", "random-walk variance per metre",
//         params::non_negative());
//     }
//   };
//
// That one list drives the YAML loader (unknown keys and wrong types are
// errors), the validator (each field's rule) and the generated docs, so the
// three can never disagree. Errors name the owner (component), the key, the
// value and the rule.
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace swarmsight::params {

/// A configuration error: thrown at load time only, never from a data path.
class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A rule checks one numeric value (each element of an array/vector).
/// `describe` is what the error message prints, e.g. "in [0, 1]".
struct Rule {
  std::function<bool(double)> ok;
  std::string describe;
  /// For strings: allowed values (empty = any).
  std::vector<std::string> choices;
};

inline Rule any() { return {[](double) { return true; }, "any value", {}}; }
inline Rule positive() { return {[](double x) { return x > 0.0; }, "> 0", {}}; }
inline Rule non_negative() { return {[](double x) { return x >= 0.0; }, ">= 0", {}}; }
inline Rule range(double lo, double hi) {
  std::ostringstream s;
  s << "in [" << lo << ", " << hi << "]";
  return {[lo, hi](double x) { return x >= lo && x <= hi; }, s.str(), {}};
}
inline Rule open_range(double lo, double hi) {
  std::ostringstream s;
  s << "in (" << lo << ", " << hi << ")";
  return {[lo, hi](double x) { return x > lo && x < hi; }, s.str(), {}};
}
inline Rule one_of(std::vector<std::string> choices) {
  std::string d = "one of {";
  for (size_t i = 0; i < choices.size(); ++i) d += (i ? ", " : "") + choices[i];
  d += "}";
  return {[](double) { return true; }, d, std::move(choices)};
}

namespace detail {
template <class T> struct is_std_vector : std::false_type {};
template <class T> struct is_std_vector<std::vector<T>> : std::true_type {};
template <class T> struct is_std_array : std::false_type {};
template <class T, size_t N> struct is_std_array<std::array<T, N>> : std::true_type {};

template <class T>
std::string to_text(const T& v) {
  std::ostringstream s;
  if constexpr (std::is_same_v<T, bool>) {
    s << (v ? "true" : "false");
  } else if constexpr (is_std_vector<T>::value || is_std_array<T>::value) {
    s << "[";
    for (size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << to_text(v[i]);
    s << "]";
  } else {
    s << v;
  }
  return s.str();
}

template <class T>
constexpr const char* type_name() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_integral_v<T>) return "integer";
  else if constexpr (std::is_floating_point_v<T>) return "number";
  else if constexpr (std::is_same_v<T, std::string>) return "string";
  else if constexpr (is_std_vector<T>::value) return "list";
  else if constexpr (is_std_array<T>::value) return "list";
  else return "value";
}
}  // namespace detail

/// Checks each field of `p` against its rule; throws ParamError naming
/// `owner`, the key, the value and the rule.
class Validator {
 public:
  explicit Validator(std::string owner) : owner_(std::move(owner)) {}

  template <class T>
  void operator()(const char* key, T& value, const char* /*unit*/, const char* /*doc*/,
                  const Rule& rule = any()) {
    if constexpr (std::is_same_v<T, std::string>) {
      if (!rule.choices.empty()) {
        for (const auto& c : rule.choices)
          if (c == value) return;
        fail(key, value, rule);
      }
    } else if constexpr (std::is_same_v<T, bool>) {
      // Booleans need no rule.
    } else if constexpr (std::is_arithmetic_v<T>) {
      const double x = static_cast<double>(value);
      if (!(x == x) || !rule.ok(x)) fail(key, detail::to_text(value), rule);
    } else if constexpr (detail::is_std_vector<T>::value || detail::is_std_array<T>::value) {
      using E = typename T::value_type;
      if constexpr (std::is_arithmetic_v<E>) {
        for (const auto& e : value) {
          const double x = static_cast<double>(e);
          if (!(x == x) || !rule.ok(x)) fail(key, detail::to_text(value), rule, " (every element)");
        }
      } else if constexpr (std::is_same_v<E, std::string>) {
        if (!rule.choices.empty())
          for (const auto& e : value) {
            bool found = false;
            for (const auto& c : rule.choices) found = found || c == e;
            if (!found) fail(key, detail::to_text(value), rule, " (every element)");
          }
      }
    }
  }

  /// Cross-field rules call this with their own description.
  [[noreturn]] void fail_rule(const std::string& key, const std::string& value,
                              const std::string& rule) const {
    throw ParamError(owner_ + ": parameter '" + key + "' = " + value + " violates rule: " + rule);
  }

 private:
  [[noreturn]] void fail(const char* key, const std::string& value, const Rule& rule,
                         const char* suffix = "") const {
    fail_rule(key, value, rule.describe + suffix);
  }
  std::string owner_;
};

/// Reads fields from a YAML map; keys absent keep their defaults.
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string owner) : node_(node), owner_(std::move(owner)) {}

  template <class T>
  void operator()(const char* key, T& value, const char* /*unit*/, const char* /*doc*/,
                  const Rule& /*rule*/ = any()) {
    known_.insert(key);
    if (!node_ || !node_.IsMap()) return;
    const YAML::Node n = node_[key];
    if (!n) return;
    try {
      if constexpr (detail::is_std_array<T>::value) {
        if (!n.IsSequence() || n.size() != value.size())
          throw ParamError("expected a list of " + std::to_string(value.size()) + " numbers");
        for (size_t i = 0; i < value.size(); ++i) value[i] = n[i].as<typename T::value_type>();
      } else if constexpr (detail::is_std_vector<T>::value) {
        if (!n.IsSequence()) throw ParamError("expected a list");
        value = n.as<T>();
      } else if constexpr (std::is_same_v<T, bool>) {
        value = n.as<bool>();
      } else if constexpr (std::is_integral_v<T>) {
        // yaml-cpp accepts "1.5" as an int by truncation in some versions; be strict.
        const std::string s = n.as<std::string>();
        size_t pos = 0;
        long long v = std::stoll(s, &pos);
        if (pos != s.size()) throw ParamError("expected an integer");
        if (v < static_cast<long long>(std::numeric_limits<T>::min()) ||
            v > static_cast<long long>(std::numeric_limits<T>::max()))
          throw ParamError("integer out of the type's range");
        value = static_cast<T>(v);
      } else {
        if (!n.IsScalar()) throw ParamError("expected a scalar");
        value = n.as<T>();
      }
    } catch (const std::exception& e) {
      std::string shown = n.IsScalar() ? n.as<std::string>() : std::string(n.IsSequence() ? "a list" : "a map");
      throw ParamError(owner_ + ": parameter '" + key + "' = " + shown + " has the wrong type: expected " +
                       detail::type_name<T>() + (dynamic_cast<const ParamError*>(&e) ? std::string(" (") + e.what() + ")" : ""));
    }
  }

  /// Throws if the YAML map has a key that no field claimed.
  void check_unknown_keys() const {
    if (!node_ || node_.IsNull()) return;  // no parameters given: all defaults
    if (!node_.IsMap()) throw ParamError(owner_ + ": parameters must be a YAML map");
    for (const auto& kv : node_) {
      // A list or map as a key ("[a]: 1") made as<std::string> throw
      // YAML::BadConversion past every caller (found by tests/fuzz/container_yaml_fuzz.cpp).
      if (!kv.first.IsScalar()) throw ParamError(owner_ + ": a parameter name must be a string, not a list or map");
      const std::string k = kv.first.as<std::string>();
      if (!known_.count(k)) {
        std::string list;
        for (const auto& s : known_) list += (list.empty() ? "" : ", ") + s;
        throw ParamError(owner_ + ": unknown parameter '" + k + "' (known: " + list + ")");
      }
    }
  }

 private:
  YAML::Node node_;
  std::string owner_;
  std::set<std::string> known_;
};

/// Collects (key, type, unit, default, rule, doc) rows for generated docs.
struct FieldDoc {
  std::string key, type, unit, default_value, rule, doc;
};
class DocCollector {
 public:
  template <class T>
  void operator()(const char* key, T& value, const char* unit, const char* doc, const Rule& rule = any()) {
    rows.push_back({key, detail::type_name<T>(), unit, detail::to_text(value), rule.describe, doc});
  }
  std::vector<FieldDoc> rows;
};

template <class P, class = void>
struct has_check : std::false_type {};
template <class P>
struct has_check<P, std::void_t<decltype(std::declval<P&>().check(std::declval<Validator&>()))>>
    : std::true_type {};

/// Validates field rules and the optional cross-field `check(Validator&)`.
template <class P>
void validate(P& p, const std::string& owner) {
  Validator v(owner);
  p.visit(v);
  if constexpr (has_check<P>::value) p.check(v);
}

/// Loads `P` from `node` (which may be null: all defaults), rejecting unknown
/// keys and wrong types, then validates every field and the struct's own
/// cross-field `check(Validator&)` if it has one. `owner` prefixes every error,
/// e.g. "component 'drift_estimator' (config/line4.yaml)".
template <class P>
P load(const YAML::Node& node, const std::string& owner) {
  P p;
  YamlReader reader(node, owner);
  p.visit(reader);
  reader.check_unknown_keys();
  validate(p, owner);
  return p;
}

/// Markdown table of a parameter struct's fields (defaults from a
/// default-constructed P), used by `swarmsight params` and docs.
template <class P>
std::string markdown_table() {
  P p;
  DocCollector c;
  p.visit(c);
  std::string out = "| key | type | unit | default | rule | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& r : c.rows)
    out += "| `" + r.key + "` | " + r.type + " | " + r.unit + " | " + r.default_value + " | " + r.rule +
           " | " + r.doc + " |\n";
  return out;
}

}  // namespace swarmsight::params
