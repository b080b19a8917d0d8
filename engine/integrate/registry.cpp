// The list of integrators a scene can name. Adding a method: its file plus
// one line here.
#include <array>

#include "partix/integrate/explicit.hpp"
#include "partix/integrate/symplectic.hpp"

namespace partix {
namespace {
constexpr std::array<std::string_view, 5> kNames = {"euler", "semi-implicit-euler", "midpoint", "rk4", "leapfrog"};
}

std::unique_ptr<Integrator> make_integrator(std::string_view name) {
  if (name == "euler") return std::make_unique<ForwardEuler>();
  if (name == "semi-implicit-euler") return std::make_unique<SemiImplicitEuler>();
  if (name == "midpoint") return std::make_unique<Midpoint>();
  if (name == "rk4") return std::make_unique<Rk4>();
  if (name == "leapfrog") return std::make_unique<Leapfrog>();
  return nullptr;
}

std::span<const std::string_view> integrator_names() { return kNames; }

}  // namespace partix
