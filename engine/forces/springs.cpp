#include "partix/forces/springs.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "partix/core/error.hpp"
#include "partix/core/parallel.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"
#include "partix/system.hpp"

namespace partix {
namespace {

// Springs are cheap (~30 flops): 1024 particles per task amortise TBB.
constexpr std::size_t kSpringGrain = 1024;

struct SpringForce {
  double f[3];    // force on endpoint a
  double energy;  // 1/2 ks (|l| - r)^2
};

SpringForce spring_force(const Spring& sp, const ForceState& s) {
  const std::size_t st = s.stride();
  double l[3], dv[3];
  for (int c = 0; c < 3; ++c) {
    l[c] = s.x[c * st + sp.a] - s.x[c * st + sp.b];
    dv[c] = s.v[c * st + sp.a] - s.v[c * st + sp.b];
  }
  const double len = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
  SpringForce out{{0.0, 0.0, 0.0}, 0.5 * sp.stiffness * (len - sp.rest_length) * (len - sp.rest_length)};
  // Coincident endpoints have no axis; a zero-rest spring then exerts
  // nothing, which is also its limit as len -> 0.
  if (len == 0.0) return out;
  const double rate = (dv[0] * l[0] + dv[1] * l[1] + dv[2] * l[2]) / len;
  const double mag = -(sp.stiffness * (len - sp.rest_length) + sp.damping * rate) / len;
  for (int c = 0; c < 3; ++c) out.f[c] = mag * l[c];
  return out;
}

}  // namespace

Springs::Springs(std::vector<Spring> springs) : springs_(std::move(springs)) { build_adjacency(); }

void Springs::build_adjacency() {
  max_index_ = 0;
  for (const Spring& sp : springs_) max_index_ = std::max({max_index_, sp.a + 1, sp.b + 1});
  offsets_.assign(max_index_ + 1, 0);
  for (const Spring& sp : springs_) {
    ++offsets_[sp.a + 1];
    ++offsets_[sp.b + 1];
  }
  for (std::size_t i = 1; i < offsets_.size(); ++i) offsets_[i] += offsets_[i - 1];
  incident_.assign(offsets_.back(), 0);
  std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (std::uint32_t k = 0; k < springs_.size(); ++k) {
    incident_[fill[springs_[k].a]++] = k;
    incident_[fill[springs_[k].b]++] = k;
  }
}

void Springs::accumulate(const ForceState& s, double* a) const {
  const std::size_t st = s.stride();
  const std::size_t n = std::min<std::size_t>(s.n(), max_index_);
  parallel_for(n, kSpringGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      double f[3] = {0.0, 0.0, 0.0};
      for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
        const Spring& sp = springs_[incident_[k]];
        const SpringForce sf = spring_force(sp, s);
        const double sign = sp.a == i ? 1.0 : -1.0;
        for (int c = 0; c < 3; ++c) f[c] += sign * sf.f[c];
      }
      const double inv_m = 1.0 / s.mass(i);
      for (int c = 0; c < 3; ++c) a[c * st + i] += f[c] * inv_m;
    }
  });
}

double Springs::potential(const ForceState& s) const {
  return deterministic_sum(springs_.size(), [&](std::size_t k) { return spring_force(springs_[k], s).energy; });
}

bool Springs::particle_energies(const ForceState& s, double* e) const {
  for (const Spring& sp : springs_) {
    const double u = spring_force(sp, s).energy;
    e[sp.a] += 0.5 * u;
    e[sp.b] += 0.5 * u;
  }
  return true;
}

bool Springs::conservative() const {
  return std::all_of(springs_.begin(), springs_.end(), [](const Spring& sp) { return sp.damping == 0.0; });
}

std::vector<std::uint8_t> Springs::save_state() const {
  std::vector<std::uint8_t> out(sizeof(std::uint64_t) + springs_.size() * sizeof(Spring));
  const std::uint64_t n = springs_.size();
  std::memcpy(out.data(), &n, sizeof n);
  if (n) std::memcpy(out.data() + sizeof n, springs_.data(), springs_.size() * sizeof(Spring));
  return out;
}

void Springs::restore_state(std::span<const std::uint8_t> bytes) {
  std::uint64_t n = 0;
  if (bytes.size() < sizeof n) throw std::invalid_argument("springs: state truncated");
  std::memcpy(&n, bytes.data(), sizeof n);
  if (bytes.size() != sizeof n + n * sizeof(Spring)) throw std::invalid_argument("springs: state of another size");
  springs_.resize(n);
  if (n) std::memcpy(springs_.data(), bytes.data() + sizeof n, n * sizeof(Spring));
  build_adjacency();
}

void Springs::on_reindex(std::span<const std::uint32_t> old_index, std::size_t old_size) {
  constexpr std::uint32_t kGone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> new_index(std::max<std::size_t>(old_size, max_index_), kGone);
  for (std::uint32_t i = 0; i < old_index.size(); ++i) new_index[old_index[i]] = i;
  std::vector<Spring> kept;
  kept.reserve(springs_.size());
  for (Spring sp : springs_) {
    if (new_index[sp.a] == kGone || new_index[sp.b] == kGone) continue;
    sp.a = new_index[sp.a];
    sp.b = new_index[sp.b];
    kept.push_back(sp);
  }
  springs_ = std::move(kept);
  build_adjacency();
}

}  // namespace partix

namespace partix {
namespace {

// Applies one spring's force derivative, for the endpoint whose relative
// state is (ux_i - ux_j, uv_i - uv_j), and adds it to f.
//   K_x = -ks [l^ l^T + max(0, 1 - r/|l|) (I - l^ l^T)],  K_v = -kd l^ l^T.
// Two documented approximations keep the Newton matrix M - h K_v - h^2 K_x
// symmetric positive definite, so conjugate gradient applies: the
// transverse term of a compressed spring (1 - r/|l| < 0) is dropped, and so
// is the damping's derivative with respect to position (not symmetric).
// Full Newton still converges to the exact backward-Euler state, because
// its residual uses the exact forces; only the rate suffers.
void spring_jacobian(const Spring& sp, const ForceState& s, std::size_t i, std::size_t j, const double* ux,
                     const double* uv, double f[3]) {
  const std::size_t st = s.stride();
  double l[3], dx[3], dv[3];
  for (int c = 0; c < 3; ++c) {
    l[c] = s.x[c * st + i] - s.x[c * st + j];
    dx[c] = ux[c * st + i] - ux[c * st + j];
    dv[c] = uv[c * st + i] - uv[c * st + j];
  }
  const double len = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
  if (len == 0.0) {
    // A zero-rest spring's elastic force is exactly linear (-ks l) at any
    // length; without an axis there is no damping direction, and a spring
    // of non-zero rest length exerts nothing here (as in accumulate).
    if (sp.rest_length == 0.0)
      for (int c = 0; c < 3; ++c) f[c] -= sp.stiffness * dx[c];
    return;
  }
  for (double& c : l) c /= len;
  const double lx = l[0] * dx[0] + l[1] * dx[1] + l[2] * dx[2];
  const double lv = l[0] * dv[0] + l[1] * dv[1] + l[2] * dv[2];
  const double transverse = std::max(0.0, 1.0 - sp.rest_length / len);
  for (int c = 0; c < 3; ++c)
    f[c] -= sp.stiffness * (lx * l[c] + transverse * (dx[c] - lx * l[c])) + sp.damping * lv * l[c];
}

}  // namespace

void Springs::jacobian_product(const ForceState& s, const double* ux, const double* uv, double* out) const {
  const std::size_t st = s.stride();
  const std::size_t n = std::min<std::size_t>(s.n(), max_index_);
  parallel_for(n, kSpringGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      double f[3] = {0.0, 0.0, 0.0};
      for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
        const Spring& sp = springs_[incident_[k]];
        spring_jacobian(sp, s, i, sp.a == i ? sp.b : sp.a, ux, uv, f);
      }
      const double inv_m = 1.0 / s.mass(i);
      for (int c = 0; c < 3; ++c) out[c * st + i] += f[c] * inv_m;
    }
  });
}

}  // namespace partix

namespace partix {
namespace {

std::string bad_pair(const std::array<std::uint32_t, 2>& p) {
  return "pair [" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + "]";
}

}  // namespace

void SpringsDesc::check(const SceneDesc& s, Keys& k) const {
  const std::size_t n = placed_particles(s);
  for (const auto& p : pairs)
    if (p[0] >= n || p[1] >= n || p[0] == p[1])
      k.fail("pairs", bad_pair(p) + " must name two different particles of the " + std::to_string(n) +
                          " the scene places (indices 0.." + std::to_string(n ? n - 1 : 0) + ")");
}

std::unique_ptr<ForceKernel> SpringsDesc::build(BuildContext& c) const {
  const ParticleStore& st = c.system.store();
  std::vector<Spring> springs;
  for (const auto& p : pairs) {
    if (p[0] >= st.size() || p[1] >= st.size() || p[0] == p[1])
      throw SceneError("springs: " + bad_pair(p) + " does not name two particles of the scene");
    double len = 0.0;
    for (int d = 0; d < 3; ++d) {
      const double dx = st.component(Attr::Position, d)[p[0]] - st.component(Attr::Position, d)[p[1]];
      len += dx * dx;
    }
    springs.push_back({p[0], p[1], rest_length.value_or(std::sqrt(len)), stiffness, damping});
  }
  return std::make_unique<Springs>(std::move(springs));
}

}  // namespace partix

PARTIX_PLUGIN(kernel_springs) {
  using namespace partix;
  registry.kernels.add(
      {.doc = {.name = "springs",
               .summary = "damped Hooke springs between listed particle pairs",
               .keys = {{"stiffness", "required", "force/length", "ks, > 0"},
                        {"damping", "0", "force*time/length", "kd along the spring, >= 0"},
                        {"rest_length", "each spring's initial length", "length", ">= 0"},
                        {"pairs", "required", "", "[[i, j], ...] particle indices (bodies first, then generators)"}}},
       .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
         SpringsDesc d;
         d.stiffness = r.require_number("stiffness", kPositive);
         d.damping = r.number("damping", d.damping, kNonNegative);
         d.rest_length = r.maybe_number("rest_length", kNonNegative);
         d.pairs = r.index_pairs("pairs");
         if (d.pairs.empty())
           r.fail("pairs", "missing required key (expected a non-empty array of [i, j] index pairs)");
         return d;
       }});
}
