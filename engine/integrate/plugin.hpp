#pragma once
// Registration of an integrator class: its name, documentation line and
// order come from the class itself, so they are written once.
#include <memory>
#include <string>

#include "partix/integrate/options.hpp"
#include "partix/plugin/registry.hpp"

namespace partix::detail {

template <class Make>
IntegratorPlugin integrator_plugin(IntegratorFamily family, Make make) {
  const std::unique_ptr<Integrator> sample = make(IntegratorOptions{});
  return {.doc = {.name = std::string(sample->name()), .summary = std::string(sample->doc())},
          .family = family,
          .order = sample->order(),
          .make = [make](const IntegratorOptions& o) -> std::unique_ptr<Integrator> { return make(o); }};
}

}  // namespace partix::detail
