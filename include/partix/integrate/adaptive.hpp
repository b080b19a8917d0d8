#pragma once
/// \file
/// Adaptive family: embedded Runge-Kutta pairs (Dormand-Prince 5(4),
/// Bogacki-Shampine 3(2)) and step doubling on any fixed-step method. Each
/// call to step() makes one accepted step, retrying internally with smaller
/// steps while the scaled error exceeds 1; it returns the step taken and the
/// controller's proposal for the next one.
#include <memory>
#include <string>

#include "partix/integrate/integrator.hpp"
#include "partix/integrate/options.hpp"
#include "partix/integrate/workspace.hpp"

namespace partix {

namespace detail {
struct Tableau;
class Controller;
}  // namespace detail

class EmbeddedRk final : public Integrator {
 public:
  static std::unique_ptr<EmbeddedRk> dormand_prince(const AdaptiveDesc& d);
  static std::unique_ptr<EmbeddedRk> bogacki_shampine(const AdaptiveDesc& d);
  ~EmbeddedRk() override;
  std::string_view name() const override;
  std::string_view doc() const override;
  int order() const override;
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;
  StepCounters counters() const override { return counters_; }
  std::vector<double> state() const override;
  void state_into(std::vector<double>& out) const override;
  void set_state(std::span<const double> s) override;

 private:
  EmbeddedRk(const detail::Tableau& tab, const AdaptiveDesc& d);
  /// One attempt of size h from (s.x, s.v, s.a); returns the scaled error.
  double attempt(const PhaseSpace& s, Derivatives& d, double t, double h);
  const detail::Tableau& tab_;
  AdaptiveDesc desc_;
  std::unique_ptr<detail::Controller> ctl_;
  Workspace ws_;
  StepCounters counters_{};
};

class StepDoubling final : public Integrator {
 public:
  /// options.adaptive.base: a fixed-step method (made with these options);
  /// throws std::invalid_argument otherwise.
  explicit StepDoubling(const IntegratorOptions& options);
  ~StepDoubling() override;
  std::string_view name() const override { return "doubling"; }
  std::string_view doc() const override {
    return "step doubling: one step of h against two of h/2 of the base method, error (y2 - y1)/(2^p - 1)";
  }
  int order() const override;
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;
  bool needs_jacobian() const override { return base_->needs_jacobian(); }
  StepCounters counters() const override;
  std::vector<double> state() const override;
  void set_state(std::span<const double> s) override;

 private:
  AdaptiveDesc desc_;
  std::unique_ptr<Integrator> base_;
  std::unique_ptr<detail::Controller> ctl_;
  Workspace ws_;
  StepCounters counters_{};
};

}  // namespace partix
