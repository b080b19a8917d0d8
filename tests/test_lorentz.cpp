// The Lorentz force and the Boris pusher against the textbook answers:
// gyration, E x B drift, the magnetic mirror, and a Penning trap's
// frequencies.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "partix/forces/em_field.hpp"
#include "partix/integrate/boris.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

constexpr double kPi = std::numbers::pi;

using test::position;
using test::velocity;

BodyDesc charge(Vec3 x, Vec3 v, double q, double m = 1.0) {
  return {.position = x, .velocity = v, .mass = m, .set = {AttributeFill::constant(Attr::Charge, q)}};
}

SceneDesc field_scene(const std::string& integrator, double dt, EmFieldDesc f) {
  SceneDesc s;
  s.system.dt = dt;
  s.system.integrator = integrator;
  s.forces.push_back(f);
  return s;
}

// Uniform B along z, one charge: q B / m = omega = 2, v = 1, omega h = 0.1.
SceneDesc gyration(const std::string& integrator, double dt) {
  SceneDesc s = field_scene(integrator, dt, {.magnetic = MagneticShape::Uniform, .B = {0.0, 0.0, 4.0}});
  s.bodies.push_back(charge({0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 0.5));
  return s;
}

TEST(Boris, GyrationAnglePerStepIs2ArctanOfHalfOmegaH) {
  const double omega = 2.0, h = 0.05;
  auto sys = build_system(gyration("boris", h));
  const double expected = 2.0 * std::atan(0.5 * omega * h);
  Vec3 v0 = velocity(*sys, 0);
  double total = 0.0;
  for (int k = 0; k < 1000; ++k) {
    sys->step();
    const Vec3 v1 = velocity(*sys, 0);
    // A positive charge turns clockwise about B: the angle from v0 to v1 about -z.
    const double angle = std::atan2(-cross(v0, v1).z, dot(v0, v1));
    ASSERT_NEAR(angle, expected, 1e-12 * expected) << "step " << k;
    total += angle;
    v0 = v1;
  }
  EXPECT_NEAR(total, 1000 * expected, 1e-12 * 1000 * expected);
  // The numerical period 2 pi h / angle against the exact 2 pi / omega:
  // relative difference (omega h)^2 / 12 to leading order.
  const double period = 2.0 * kPi * h / expected, exact = 2.0 * kPi / omega;
  EXPECT_NEAR(period / exact - 1.0, (omega * h) * (omega * h) / 12.0, 1e-5);
}

TEST(Boris, GyrationRadiusIsExactlySpeedOverOmega) {
  const double omega = 2.0;
  for (double h : {0.05, 0.5, 2.0}) {  // the radius holds even for omega h = 4
    auto sys = build_system(gyration("boris", h));
    // Guiding centre: x - Omega x v / Omega^2 (positive charge, Omega along z).
    const Vec3 x0 = position(*sys, 0), v0 = velocity(*sys, 0), w{0.0, 0.0, omega};
    const Vec3 centre = x0 - cross(w, v0) * (1.0 / (omega * omega));
    const double radius = 1.0 / omega;
    for (int k = 0; k < 2000; ++k) {
      sys->step();
      ASSERT_NEAR(norm(position(*sys, 0) - centre), radius, 1e-12) << "h " << h << " step " << k;
    }
  }
}

// 1e6 steps in a pure magnetic field: Boris rotates v, so |v| changes only
// by rounding (at most a few ulps a step, a random walk in practice); RK4
// loses energy at its truncation error and is the control that this test
// can fail.
TEST(Boris, EnergyConservedToRoundOffOverAMillionSteps) {
#ifdef PARTIX_SANITIZED
  const int steps = 100000;
#else
  const int steps = 1000000;
#endif
  auto run = [&](const std::string& method) {
    SceneDesc s = gyration(method, 0.3);
    s.system.rollback = false;
    auto sys = build_system(s);
    const double e0 = sys->diagnostics().kinetic;
    for (int k = 0; k < steps; ++k) sys->step();
    return std::abs(sys->diagnostics().kinetic / e0 - 1.0);
  };
  const double boris = run("boris");
  const double eps = std::numeric_limits<double>::epsilon();
  std::printf("relative energy change after %d Boris steps: %.3g (%.1f eps)\n", steps, boris, boris / eps);
  // Rounding only: each step's rotation may bias |v| by a fraction of an
  // ulp (the same operations on similar numbers round alike, so the change
  // grows linearly, not as a random walk); the bound is one ulp a step.
  EXPECT_LT(boris, eps * steps);
  EXPECT_GT(run("rk4"), 1e-3);
}

TEST(Boris, ExBDriftOfTheGuidingCentre) {
  // E = 0.5 x, B = 2 z, q = m = 1: drift E x B / B^2 = (0, -0.25, 0).
  const Vec3 E{0.5, 0.0, 0.0}, B{0.0, 0.0, 2.0};
  const Vec3 drift = cross(E, B) * (1.0 / dot(B, B));
  for (double h : {0.01, 0.3}) {
    SceneDesc s = field_scene("boris", h,
                              {.electric = ElectricShape::Uniform, .E = E, .magnetic = MagneticShape::Uniform, .B = B});
    s.bodies.push_back(charge({0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 1.0));
    auto sys = build_system(s);
    auto centre = [&] {
      const Vec3 w = velocity(*sys, 0) - drift;
      return position(*sys, 0) - cross(B, w) * (1.0 / dot(B, B));
    };
    const Vec3 c0 = centre();
    const int steps = 5000;
    for (int k = 0; k < steps; ++k) sys->step();
    const Vec3 moved = (centre() - c0) * (1.0 / (steps * h));
    EXPECT_LT(norm(moved - drift) / norm(drift), 1e-6) << "h " << h;
    // The particle itself gyrates: its mean velocity is off by up to
    // 2 r_L / T, so the centre is what carries the drift.
  }
}

// Penning trap: B along z and the quadrupole potential. With
// omega_c = q B / m and omega_z^2 = q V0 / (m d^2), the axial motion is at
// omega_z and the radial at omega_+- = (omega_c +- sqrt(omega_c^2 - 2 omega_z^2)) / 2.
TEST(Boris, PenningTrapAxialAndMagnetronFrequencies) {
  const double wc = 10.0, wz = 2.0, h = 1e-3;
  SceneDesc s = field_scene("boris", h,
                            {.electric = ElectricShape::Quadrupole,
                             .V0 = wz * wz,
                             .d = 1.0,
                             .magnetic = MagneticShape::Uniform,
                             .B = {0.0, 0.0, wc}});
  s.bodies.push_back(charge({0.1, 0.0, 0.05}, {0.0, 0.0, 0.0}, 1.0));
  auto sys = build_system(s);
  // Axial: z(t) = 0.05 cos(omega_z t), exact in the uncoupled z equation.
  const int steps = 4000;
  for (int k = 0; k < steps; ++k) sys->step();
  const double t = steps * h;
  EXPECT_NEAR(position(*sys, 0).z, 0.05 * std::cos(wz * t), 1e-5);
  // The radial motion: x + i y = A e^{-i w+ t} + B e^{-i w- t}; the slow
  // magnetron rotation dominates the guiding centre. Over one magnetron
  // period the radius returns.
  const double wm = 0.5 * (wc - std::sqrt(wc * wc - 2.0 * wz * wz));
  auto sys2 = build_system(s);
  const int period = static_cast<int>(std::round(2.0 * kPi / wm / h));
  double phase_prev = 0.0, turned = 0.0;
  for (int k = 0; k < period; ++k) {
    sys2->step();
    const Vec3 x = position(*sys2, 0);
    const double phase = std::atan2(x.y, x.x);
    double d = phase - phase_prev;
    d -= 2.0 * kPi * std::round(d / (2.0 * kPi));
    turned += d;
    phase_prev = phase;
  }
  // The modified-cyclotron circle of radius << 0.1 rides on the magnetron
  // circle: the net angle turned is one magnetron revolution (clockwise
  // about -z for a positive charge... counter-clockwise seen from +z).
  EXPECT_NEAR(std::abs(turned), 2.0 * kPi, 0.02 * 2.0 * kPi);
}

// Magnetic bottle B_z = B0 (1 + z^2/L^2): mirror ratio R = 1 + (z_m/L)^2 at
// the ends |z| = z_m. Particles from the midplane with sin^2(alpha) < 1/R
// (the loss cone) escape past the ends; the others reflect at
// B(z_t) = B0 / sin^2(alpha), and the magnetic moment m v_perp^2 / (2 B) is
// an adiabatic invariant (r_L / L = 0.02 here).
TEST(Boris, MagneticBottleMomentLossConeAndTurningPoints) {
  const double B0 = 50.0, L = 1.0, zm = 2.0, h = 0.002;
  const double loss_cone = std::asin(std::sqrt(1.0 / (1.0 + zm * zm / (L * L))));
  SceneDesc s = field_scene("boris", h, {.magnetic = MagneticShape::Bottle, .B0 = B0, .L = L});
  const std::vector<double> pitch = {0.15, 0.35, 0.40, 0.55, 0.8, 1.2};  // radians; the loss cone is 0.4636
  for (double a : pitch) s.bodies.push_back(charge({0.0, 0.0, 0.0}, {std::sin(a), 0.0, std::cos(a)}, 1.0));
  auto sys = build_system(s);
  const auto& kernel = dynamic_cast<const EmField&>(*sys->kernels()[0]);
  auto moment = [&](std::size_t i) {
    const Vec3 v = velocity(*sys, i), b = kernel.magnetic_field(position(*sys, i));
    const double bn = norm(b), vpar = dot(v, b) / bn;
    return (dot(v, v) - vpar * vpar) / (2.0 * bn);
  };
  std::vector<double> mu0(pitch.size()), zmax(pitch.size(), 0.0), drift(pitch.size(), 0.0);
  for (std::size_t i = 0; i < pitch.size(); ++i) mu0[i] = moment(i);
  const int steps = 10000;  // t = 20: several bounces of the trapped ones
  for (int k = 0; k < steps; ++k) {
    sys->step();
    for (std::size_t i = 0; i < pitch.size(); ++i) {
      const double z = std::abs(position(*sys, i).z);
      zmax[i] = std::max(zmax[i], z);
      if (z < zm) drift[i] = std::max(drift[i], std::abs(moment(i) / mu0[i] - 1.0));
    }
  }
  for (std::size_t i = 0; i < pitch.size(); ++i) {
    const double a = pitch[i];
    if (a < loss_cone) {
      EXPECT_GT(zmax[i], zm) << "pitch " << a << " is inside the loss cone and should escape";
    } else {
      EXPECT_LT(zmax[i], zm) << "pitch " << a << " is outside the loss cone and should be reflected";
      const double zt = L * std::sqrt(1.0 / (std::sin(a) * std::sin(a)) - 1.0);
      EXPECT_NEAR(zmax[i], zt, 0.02 * zt) << "turning point, pitch " << a;
    }
    std::printf("pitch %.2f: max |z| %.4f, largest moment change inside the bottle %.2e\n", a, zmax[i], drift[i]);
    EXPECT_LT(drift[i], 0.01) << "pitch " << a;
  }
}

// The magnetic field of the dipole shape and the bottle's divergence.
TEST(EmField, ShapesMatchTheirFormulas) {
  const EmField dip({.magnetic = MagneticShape::Dipole, .moment = {0.0, 0.0, 2.0}});
  // On the axis B = 2 m / z^3, in the equatorial plane -m / r^3.
  EXPECT_NEAR(dip.magnetic_field({0.0, 0.0, 2.0}).z, 2.0 * 2.0 / 8.0, 1e-15);
  EXPECT_NEAR(dip.magnetic_field({2.0, 0.0, 0.0}).z, -2.0 / 8.0, 1e-15);
  const EmField bottle({.magnetic = MagneticShape::Bottle, .B0 = 3.0, .L = 2.0});
  // Central differences of the divergence vanish (the field is quadratic: exact).
  const Vec3 p{0.3, -0.2, 0.7};
  const double e = 1e-3;
  double div = 0.0;
  for (int c = 0; c < 3; ++c) {
    Vec3 dp{};
    (c == 0 ? dp.x : c == 1 ? dp.y : dp.z) = e;
    div += (bottle.magnetic_field(p + dp)[c] - bottle.magnetic_field(p - dp)[c]) / (2.0 * e);
  }
  EXPECT_NEAR(div, 0.0, 1e-12);
  // E = -grad phi for every electric shape.
  for (const EmFieldDesc& d :
       {EmFieldDesc{.electric = ElectricShape::Uniform, .E = {1.0, -2.0, 0.5}},
        EmFieldDesc{.electric = ElectricShape::Quadrupole, .V0 = 3.0, .d = 1.5},
        EmFieldDesc{.center = {0.1, 0.2, 0.3}, .electric = ElectricShape::Harmonic, .stiffness = {1.0, 2.0, 3.0}}}) {
    const EmField f(d);
    for (int c = 0; c < 3; ++c) {
      Vec3 dp{};
      (c == 0 ? dp.x : c == 1 ? dp.y : dp.z) = e;
      const double grad = (f.electric_potential(p + dp) - f.electric_potential(p - dp)) / (2.0 * e);
      EXPECT_NEAR(f.electric_field(p)[c], -grad, 1e-9);
    }
  }
}

// Energy is q phi + kinetic: conserved by any convergent method in a
// static E with a magnetic field (B does no work).
TEST(EmField, TotalEnergyWithElectricAndMagneticFields) {
  SceneDesc s = field_scene(
      "boris", 1e-3,
      {.electric = ElectricShape::Quadrupole, .V0 = 4.0, .magnetic = MagneticShape::Uniform, .B = {0.0, 0.0, 10.0}});
  s.bodies.push_back(charge({0.1, 0.05, 0.2}, {0.3, 0.0, 0.1}, 1.0));
  auto sys = build_system(s);
  const double e0 = sys->diagnostics().energy();
  double worst = 0.0;
  for (int k = 0; k < 5000; ++k) {
    sys->step();
    worst = std::max(worst, std::abs(sys->diagnostics().energy() / e0 - 1.0));
  }
  EXPECT_LT(worst, 1e-4);
}

}  // namespace
}  // namespace partix
