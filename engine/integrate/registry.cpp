// The list of integrators a scene can name. Adding a method: its file plus
// one line here.
#include <array>

#include "partix/integrate/adaptive.hpp"
#include "partix/integrate/explicit.hpp"
#include "partix/integrate/implicit.hpp"
#include "partix/integrate/options.hpp"
#include "partix/integrate/symplectic.hpp"

namespace partix {
namespace {
constexpr std::array<std::string_view, 10> kNames = {
    "euler",    "semi-implicit-euler", "midpoint", "rk4", "leapfrog", "yoshida4", "dopri5", "bs32",
    "doubling", "backward-euler"};
}

std::unique_ptr<Integrator> make_integrator(std::string_view name, const IntegratorOptions& o) {
  if (name == "euler") return std::make_unique<ForwardEuler>();
  if (name == "semi-implicit-euler") return std::make_unique<SemiImplicitEuler>();
  if (name == "midpoint") return std::make_unique<Midpoint>();
  if (name == "rk4") return std::make_unique<Rk4>();
  if (name == "leapfrog") return std::make_unique<Leapfrog>();
  if (name == "yoshida4") return std::make_unique<Yoshida4>();
  if (name == "dopri5") return EmbeddedRk::dormand_prince(o.adaptive);
  if (name == "bs32") return EmbeddedRk::bogacki_shampine(o.adaptive);
  if (name == "doubling") return std::make_unique<StepDoubling>(o);
  if (name == "backward-euler") return std::make_unique<BackwardEuler>(o.implicit);
  return nullptr;
}

std::unique_ptr<Integrator> make_integrator(std::string_view name) {
  return make_integrator(name, IntegratorOptions{});
}

std::span<const std::string_view> integrator_names() { return kNames; }

bool is_adaptive_integrator(std::string_view name) { return name == "dopri5" || name == "bs32" || name == "doubling"; }

}  // namespace partix
