// FAKE for tests: libswarmsight_fake_misnamed.so registers a different name.
#include "swarmsight/runtime/registry.hpp"

namespace {
class FakeMisnamed : public swarmsight::runtime::Component {
 public:
  explicit FakeMisnamed(swarmsight::runtime::ComponentContext ctx) : Component(std::move(ctx)) {}
};
}  // namespace

SWARMSIGHT_REGISTER_COMPONENT(FakeMisnamed, "not_what_the_file_says")
