// External electric and magnetic fields: the Lorentz force, its magnetic
// part split out for the Boris pusher, and the plug-in's keys.
#include "partix/forces/em_field.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "partix/core/parallel.hpp"
#include "partix/plugin/registry.hpp"

namespace partix {

Vec3 EmField::electric_field(const Vec3& x) const {
  const Vec3 r = x - d_.center;
  switch (d_.electric) {
    case ElectricShape::None:
      return {};
    case ElectricShape::Uniform:
      return d_.E;
    case ElectricShape::Quadrupole: {
      const double f = d_.V0 / (2.0 * d_.d * d_.d);
      return {f * r.x, f * r.y, -2.0 * f * r.z};
    }
    case ElectricShape::Harmonic:
      return {-d_.stiffness.x * r.x, -d_.stiffness.y * r.y, -d_.stiffness.z * r.z};
  }
  return {};
}

double EmField::electric_potential(const Vec3& x) const {
  const Vec3 r = x - d_.center;
  switch (d_.electric) {
    case ElectricShape::None:
      return 0.0;
    case ElectricShape::Uniform:
      return -dot(d_.E, r);
    case ElectricShape::Quadrupole:
      return d_.V0 * (2.0 * r.z * r.z - r.x * r.x - r.y * r.y) / (4.0 * d_.d * d_.d);
    case ElectricShape::Harmonic:
      return 0.5 * (d_.stiffness.x * r.x * r.x + d_.stiffness.y * r.y * r.y + d_.stiffness.z * r.z * r.z);
  }
  return 0.0;
}

Vec3 EmField::magnetic_field(const Vec3& x) const {
  const Vec3 r = x - d_.center;
  switch (d_.magnetic) {
    case MagneticShape::None:
      return {};
    case MagneticShape::Uniform:
      return d_.B;
    case MagneticShape::Bottle: {
      const double g = d_.B0 / (d_.L * d_.L);
      return {-g * r.x * r.z, -g * r.y * r.z, d_.B0 + g * r.z * r.z};
    }
    case MagneticShape::Dipole: {
      const double r2 = dot(r, r);
      // The field is singular at the centre: a particle there feels none.
      if (r2 == 0.0) return {};
      const double inv = 1.0 / std::sqrt(r2), inv3 = inv * inv * inv;
      return r * (3.0 * dot(d_.moment, r) * inv3 * inv * inv) - d_.moment * inv3;
    }
  }
  return {};
}

KernelNeeds EmField::needs() const {
  KernelNeeds k;
  k.attributes = {Attr::Charge};
  return k;
}

namespace {

Vec3 at(const double* p, std::size_t st, std::size_t i) { return {p[i], p[st + i], p[2 * st + i]}; }

std::string electric_text(const EmFieldDesc& d) {
  switch (d.electric) {
    case ElectricShape::None:
      return "no E";
    case ElectricShape::Uniform:
      return "uniform E = " + format_vec3(d.E);
    case ElectricShape::Quadrupole:
      return "quadrupole E (V0 = " + format_number(d.V0) + ", d = " + format_number(d.d) + ")";
    case ElectricShape::Harmonic:
      return "harmonic E (stiffness " + format_vec3(d.stiffness) + ")";
  }
  return "";
}

std::string magnetic_text(const EmFieldDesc& d) {
  switch (d.magnetic) {
    case MagneticShape::None:
      return "no B";
    case MagneticShape::Uniform:
      return "uniform B = " + format_vec3(d.B);
    case MagneticShape::Bottle:
      return "bottle B (B0 = " + format_number(d.B0) + ", L = " + format_number(d.L) + ")";
    case MagneticShape::Dipole:
      return "dipole B (moment " + format_vec3(d.moment) + ")";
  }
  return "";
}

}  // namespace

std::string EmField::describe() const {
  return "em_field: Lorentz force q (E + v x B), " + electric_text(d_) + ", " + magnetic_text(d_);
}

void EmField::accumulate(const ForceState& s, double* a) const {
  const std::size_t st = s.stride();
  const double* q = s.store.scalar(Attr::Charge);
  const bool with_b = has_magnetic() && !s.split_magnetic;
  parallel_for(s.n(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (q[i] == 0.0) continue;
      const Vec3 x = at(s.x, st, i);
      Vec3 f = electric_field(x);
      if (with_b) f = f + cross(at(s.v, st, i), magnetic_field(x));
      const double k = q[i] / s.mass(i);
      for (int c = 0; c < 3; ++c) a[c * st + i] += k * f[c];
    }
  });
}

void EmField::magnetic(const ForceState& s, double* omega) const {
  const std::size_t st = s.stride();
  const double* q = s.store.scalar(Attr::Charge);
  parallel_for(s.n(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (q[i] == 0.0) continue;
      const Vec3 w = magnetic_field(at(s.x, st, i)) * (q[i] / s.mass(i));
      for (int c = 0; c < 3; ++c) omega[c * st + i] += w[c];
    }
  });
}

bool EmField::particle_energies(const ForceState& s, double* e) const {
  if (d_.electric == ElectricShape::None) return true;
  const std::size_t st = s.stride();
  const double* q = s.store.scalar(Attr::Charge);
  for (std::size_t i = 0; i < s.n(); ++i) e[i] += q[i] * electric_potential(at(s.x, st, i));
  return true;
}

double EmField::potential(const ForceState& s) const {
  const std::size_t st = s.stride();
  const double* q = s.store.scalar(Attr::Charge);
  return deterministic_sum(s.n(), [&](std::size_t i) { return q[i] * electric_potential(at(s.x, st, i)); });
}

std::unique_ptr<ForceKernel> EmFieldDesc::build(BuildContext&) const { return std::make_unique<EmField>(*this); }

}  // namespace partix

namespace {

using namespace partix;

// Keys that belong to one shape only: naming them with another is a
// mistake the reader reports rather than ignores.
void reject_foreign(Keys& r, std::string_view family, std::string_view shape,
                    const std::vector<std::pair<std::string_view, std::string_view>>& owners) {
  for (const auto& [key, owner] : owners)
    if (owner != shape && r.has(key))
      r.reject(key, "applies to " + std::string(family) + " = \"" + std::string(owner) + "\" only (here " +
                        std::string(family) + " = \"" + std::string(shape) + "\")");
}

ForceDesc read_em_field(Keys& r, const SceneDesc&) {
  EmFieldDesc d;
  d.center = r.vec3("center", d.center);
  const std::string e =
      r.choice("electric", r.has("E") ? "uniform" : "none", {"none", "uniform", "quadrupole", "harmonic"});
  reject_foreign(r, "electric", e,
                 {{"E", "uniform"}, {"V0", "quadrupole"}, {"d", "quadrupole"}, {"stiffness", "harmonic"}});
  if (e == "uniform") {
    d.electric = ElectricShape::Uniform;
    d.E = r.require_vec3("E");
  } else if (e == "quadrupole") {
    d.electric = ElectricShape::Quadrupole;
    d.V0 = r.require_number("V0");
    d.d = r.number("d", d.d, kPositive);
  } else if (e == "harmonic") {
    d.electric = ElectricShape::Harmonic;
    d.stiffness = r.require_vec3("stiffness");
  }
  const std::string m = r.choice("magnetic", r.has("B") ? "uniform" : "none", {"none", "uniform", "bottle", "dipole"});
  reject_foreign(r, "magnetic", m, {{"B", "uniform"}, {"B0", "bottle"}, {"L", "bottle"}, {"moment", "dipole"}});
  if (m == "uniform") {
    d.magnetic = MagneticShape::Uniform;
    d.B = r.require_vec3("B");
  } else if (m == "bottle") {
    d.magnetic = MagneticShape::Bottle;
    d.B0 = r.require_number("B0");
    d.L = r.number("L", d.L, kPositive);
  } else if (m == "dipole") {
    d.magnetic = MagneticShape::Dipole;
    d.moment = r.require_vec3("moment");
  }
  if (d.electric == ElectricShape::None && d.magnetic == MagneticShape::None)
    r.reject("electric",
             "missing required key (expected a field: electric = \"uniform\", \"quadrupole\" or \"harmonic\", or "
             "magnetic = \"uniform\", \"bottle\" or \"dipole\"; E or B alone mean uniform)");
  return d;
}

}  // namespace

PARTIX_PLUGIN(kernel_em_field) {
  using namespace partix;
  registry.kernels.add(
      {.doc = {.name = "em_field",
               .summary = "external electric and magnetic fields, the Lorentz force q (E + v x B) on charges",
               .keys = {{"center", "[0, 0, 0]", "length", "centre c of the shaped fields"},
                        {"electric", "\"uniform\" with E, else \"none\"", "",
                         "\"none\", \"uniform\", \"quadrupole\" (Penning) or \"harmonic\" (Paul pseudopotential)"},
                        {"E", "required (uniform)", "force/charge", "the uniform electric field"},
                        {"V0", "required (quadrupole)", "energy/charge",
                         "phi = V0 (2 z^2 - x^2 - y^2) / (4 d^2) about c"},
                        {"d", "1", "length", "quadrupole trap size, > 0"},
                        {"stiffness", "required (harmonic)", "force/(charge length)",
                         "[s_x, s_y, s_z]: phi = (s_x x^2 + s_y y^2 + s_z z^2) / 2 about c"},
                        {"magnetic", "\"uniform\" with B, else \"none\"", "",
                         "\"none\", \"uniform\", \"bottle\" (mirror along z) or \"dipole\""},
                        {"B", "required (uniform)", "force time/(charge length)", "the uniform magnetic field"},
                        {"B0", "required (bottle)", "as B", "B_z = B0 (1 + z^2/L^2), B_r = -B0 r z / L^2 about c"},
                        {"L", "1", "length", "bottle length scale, > 0"},
                        {"moment", "required (dipole)", "B length^3",
                         "dipole moment m: B = 3 (m.r) r / r^5 - m / r^3 about c"}}},
       .read = read_em_field});
}
