#pragma once
// The one integrator interface. An integrator sees the system only through
// "accelerations of this state": it never knows which kernels exist. State
// vectors are the store's full 3*stride blocks, so whole-state algebra is a
// loop over one contiguous array (Eigen maps in the implementations).
#include <cstddef>
#include <memory>
#include <span>
#include <string_view>

namespace partix {

// What the integrator may ask of the system.
class Derivatives {
 public:
  virtual ~Derivatives() = default;
  // Writes into a (3*stride) the accelerations of the state (x, v) at t.
  virtual void accelerations(const double* x, const double* v, double t, double* a) = 0;
};

// The phase-space state the integrator advances in place.
struct PhaseSpace {
  double* x;        // positions, 3*stride
  double* v;        // velocities, 3*stride
  double* a;        // accelerations, 3*stride (the store's attribute)
  std::size_t len;  // 3*stride
};

// What one step did. Fixed-step methods take the dt they are given;
// adaptive methods may take less and propose the next dt.
struct StepResult {
  bool a_valid = false;  // s.a holds the accelerations of the new state
  double dt_taken = 0.0; // the step actually made
  double dt_next = 0.0;  // the step to try next (fixed-step: the same dt)
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string_view name() const = 0;
  virtual std::string_view doc() const = 0;
  // Order of the global error (for tests and reports).
  virtual int order() const = 0;
  // Advances (x, v) from t by (about) dt. On entry s.a holds the
  // accelerations of (x, v) when a_valid is true.
  virtual StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) = 0;
};

// Creates an integrator by scene name; nullptr for an unknown name.
std::unique_ptr<Integrator> make_integrator(std::string_view name);
// Every name make_integrator accepts, for validation messages and docs.
std::span<const std::string_view> integrator_names();

}  // namespace partix
