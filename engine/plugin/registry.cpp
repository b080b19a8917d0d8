#include "partix/plugin/registry.hpp"

namespace partix {

Registry& registry() {
  static Registry r = [] {
    Registry built;
    detail::register_engine_plugins(built);
    return built;
  }();
  return r;
}

}  // namespace partix
