#include "partix/system/close_encounters.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

#include "partix/core/parallel.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/system.hpp"

namespace partix {
namespace {

using Cell = std::array<std::int64_t, 3>;

// Cell coordinates of a position, clamped so that far-flung particles
// share edge cells (which only costs distance checks) instead of
// overflowing the conversion.
Cell cell_of(double x, double y, double z, double inv) {
  auto c = [&](double u) {
    const double f = std::floor(u * inv);
    return static_cast<std::int64_t>(std::clamp(f, -0x1p50, 0x1p50));
  };
  return {c(x), c(y), c(z)};
}

struct Close {
  std::uint64_t a, b;
  double distance, speed;
};

}  // namespace

std::string Encounter::describe() const {
  return "ids " + std::to_string(a) + " and " + std::to_string(b) + " at distance " + format_number(distance) +
         " (step " + std::to_string(closest_step) + ", t = " + format_number(closest_time) +
         ", |v| dt / d = " + format_number(step_over_distance) + (resolved() ? ")" : ": unresolved by the step)");
}

CloseEncounters::CloseEncounters(double distance) : distance_(distance) {}

std::vector<Encounter> CloseEncounters::observe(const System& sys) {
  const ParticleStore& st = sys.store();
  const std::size_t n = st.size(), stride = st.stride();
  const double* x = st.vec(Attr::Position);
  const double* v = st.vec(Attr::Velocity);
  const std::uint64_t* ids = st.ids();
  const double inv = 1.0 / distance_, d2 = distance_ * distance_;
  // Particles sorted by cell (lexicographic, so the same order for any
  // thread count); a pair closer than the cell size is in adjacent cells.
  std::vector<std::pair<Cell, std::uint32_t>> sorted;
  sorted.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double px = x[i], py = x[stride + i], pz = x[2 * stride + i];
    if (!(std::isfinite(px) && std::isfinite(py) && std::isfinite(pz))) continue;
    sorted.emplace_back(cell_of(px, py, pz, inv), static_cast<std::uint32_t>(i));
  }
  std::sort(sorted.begin(), sorted.end());
  const std::size_t m = sorted.size();
  constexpr std::size_t kChunk = 4096;
  std::vector<std::vector<Close>> found((m + kChunk - 1) / kChunk);
  parallel_for(found.size(), 1, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c)
      for (std::size_t s = c * kChunk; s < std::min(m, (c + 1) * kChunk); ++s) {
        const auto& [cell, i] = sorted[s];
        for (std::int64_t dx = -1; dx <= 1; ++dx)
          for (std::int64_t dy = -1; dy <= 1; ++dy)
            for (std::int64_t dz = -1; dz <= 1; ++dz) {
              const Cell nb{cell[0] + dx, cell[1] + dy, cell[2] + dz};
              auto lo = std::lower_bound(sorted.begin(), sorted.end(), nb,
                                         [](const auto& p, const Cell& k) { return p.first < k; });
              for (; lo != sorted.end() && lo->first == nb; ++lo) {
                const std::uint32_t j = lo->second;
                if (!(ids[i] < ids[j])) continue;  // each pair once, from its lower id
                const double rx = x[j] - x[i], ry = x[stride + j] - x[stride + i],
                             rz = x[2 * stride + j] - x[2 * stride + i];
                const double r2 = rx * rx + ry * ry + rz * rz;
                if (!(r2 < d2)) continue;
                const double ux = v[j] - v[i], uy = v[stride + j] - v[stride + i],
                             uz = v[2 * stride + j] - v[2 * stride + i];
                found[c].push_back({ids[i], ids[j], std::sqrt(r2), std::sqrt(ux * ux + uy * uy + uz * uz)});
              }
            }
      }
  });
  std::vector<Close> pairs;
  for (auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
  std::sort(pairs.begin(), pairs.end(),
            [](const Close& p, const Close& q) { return std::tie(p.a, p.b) < std::tie(q.a, q.b); });

  const std::int64_t step = sys.step_index();
  const double dt = sys.last_dt() > 0.0 ? sys.last_dt() : sys.dt();
  std::vector<Encounter> ended;
  auto still = pairs.begin();
  for (auto it = open_.begin(); it != open_.end();) {
    while (still != pairs.end() && std::pair{still->a, still->b} < it->first) ++still;
    if (still != pairs.end() && std::pair{still->a, still->b} == it->first) {
      ++it;
      continue;
    }
    ended.push_back(it->second);
    it = open_.erase(it);
  }
  for (const Close& p : pairs) {
    auto [it, fresh] = open_.try_emplace({p.a, p.b});
    Encounter& e = it->second;
    if (fresh) {
      e.a = p.a;
      e.b = p.b;
      e.first_step = step;
      ++count_;
    }
    e.last_step = step;
    if (fresh || p.distance < e.distance) {
      e.distance = p.distance;
      e.speed = p.speed;
      e.closest_step = step;
      e.closest_time = sys.time();
      e.step_over_distance = p.distance > 0.0 ? p.speed * dt / p.distance : INFINITY;
      if (!closest_ || e.distance < closest_->distance) closest_ = e;
    }
  }
  return ended;
}

std::vector<Encounter> CloseEncounters::finish() {
  std::vector<Encounter> out;
  for (auto& [key, e] : open_) out.push_back(e);
  open_.clear();
  return out;
}

}  // namespace partix
