#pragma once
// Component registry and loader (the rclcpp_components idea): each component
// library registers a factory under a name when it is loaded; the container
// loads libswarmsight_<name>.so by name from its config with dlopen.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "swarmsight/runtime/component.hpp"

namespace swarmsight::runtime {

using ComponentFactory = std::function<std::unique_ptr<Component>(ComponentContext)>;

class ComponentRegistry {
 public:
  static ComponentRegistry& instance();
  void add(const std::string& name, ComponentFactory factory);
  const ComponentFactory* find(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  std::map<std::string, ComponentFactory> factories_;
};

struct ComponentRegistrar {
  ComponentRegistrar(const char* name, ComponentFactory f) { ComponentRegistry::instance().add(name, std::move(f)); }
};

/// A load failure, naming the component and the reason.
class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where component libraries are searched: $SWARMSIGHT_COMPONENT_PATH
/// (colon-separated), then <dir of the running executable>/../lib/swarmsight.
std::vector<std::string> component_search_path();

/// Ensures component `name` is registered, loading libswarmsight_<name>.so if
/// needed. Throws LoadError ("component 'x': library libswarmsight_x.so not found
/// in [...]" / the dlerror text / "library loaded but registered no component 'x'").
void load_component_library(const std::string& name, const std::vector<std::string>& search_path);

}  // namespace swarmsight::runtime

#define SWARMSIGHT_REGISTER_COMPONENT(Class, name)                                   \
  static ::swarmsight::runtime::ComponentRegistrar swarmsight_component_registrar_( \
      name, [](::swarmsight::runtime::ComponentContext ctx) -> std::unique_ptr<::swarmsight::runtime::Component> { \
        return std::make_unique<Class>(std::move(ctx));                              \
      });
