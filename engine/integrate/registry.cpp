// Integrators by name: the registry's integrator table behind the classic
// factory functions. Each method registers itself in its own file.
#include "partix/plugin/registry.hpp"
#include "partix/integrate/integrator.hpp"
#include "partix/integrate/options.hpp"

namespace partix {

std::unique_ptr<Integrator> make_integrator(std::string_view name, const IntegratorOptions& o) {
  const IntegratorPlugin* p = registry().integrators.find(name);
  return p ? p->make(o) : nullptr;
}

std::unique_ptr<Integrator> make_integrator(std::string_view name) {
  return make_integrator(name, IntegratorOptions{});
}

std::vector<std::string_view> integrator_names() { return registry().integrators.names(); }

bool is_adaptive_integrator(std::string_view name) {
  const IntegratorPlugin* p = registry().integrators.find(name);
  return p && p->family == IntegratorFamily::Adaptive;
}

}  // namespace partix
