#pragma once
// Objects shared between components of ONE container (one process), by name.
// The leader's drift_estimator shares its filter with the yaw_planner, the
// local_mapper its known map with the observation_executor: far too large and
// too frequent to go through DDS, and they always run side by side. Whoever
// shares an object documents its locking (components on different executors
// run concurrently).
#include <any>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <typeinfo>

namespace swarmsight::runtime {

class Blackboard {
 public:
  /// Shares `obj` under `name`; throws std::logic_error if the name is taken.
  template <class T>
  void put(const std::string& name, std::shared_ptr<T> obj) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!items_.emplace(name, std::any(std::move(obj))).second)
      throw std::logic_error("blackboard: '" + name + "' is already shared in this container");
  }
  /// The object shared under `name`, or nullptr if none. Throws std::logic_error
  /// if it has another type.
  template <class T>
  std::shared_ptr<T> get(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = items_.find(name);
    if (it == items_.end()) return nullptr;
    if (auto* p = std::any_cast<std::shared_ptr<T>>(&it->second)) return *p;
    throw std::logic_error("blackboard: '" + name + "' has another type than " + typeid(T).name());
  }

 private:
  mutable std::mutex mu_;
  std::map<std::string, std::any> items_;
};

}  // namespace swarmsight::runtime
