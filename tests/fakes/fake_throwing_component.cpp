// FAKE for tests: a component whose constructor throws, to check that the
// container reports it by name and reason instead of crashing.
#include <stdexcept>

#include "swarmsight/runtime/registry.hpp"

namespace {
class FakeThrowingComponent : public swarmsight::runtime::Component {
 public:
  explicit FakeThrowingComponent(swarmsight::runtime::ComponentContext ctx) : Component(std::move(ctx)) {
    throw std::runtime_error("fake failure: camera not connected");
  }
};
}  // namespace

SWARMSIGHT_REGISTER_COMPONENT(FakeThrowingComponent, "fake_throwing")
