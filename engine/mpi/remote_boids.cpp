// Boids over a halo: every rank lists the coarse cells its agents occupy,
// sends each other rank the agents whose 27 surrounding cells that rank
// occupies, and sums the rules for its own agents over the 27 cells around
// each, candidates by cell and then by id. Cells are at least the
// interaction radius wide, so every neighbour within the radius arrives;
// and as every candidate of an agent's cells arrives, in an order no
// decomposition changes, an agent's sums have the same bits on any number
// of ranks. (The one-process kernel sums in store order: the same rules,
// other roundings.)
#include "remote_boids.hpp"

#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <span>
#include <string>

#include "../forces/boids_rules.hpp"
#include "partix/core/error.hpp"
#include "partix/core/parallel.hpp"

namespace partix::mpi {
namespace {

using Clock = std::chrono::steady_clock;

struct Cell {
  std::int64_t x, y, z;
  friend bool operator==(const Cell&, const Cell&) = default;
  // x fastest, as the uniform grid orders a store (reorder_store): a
  // rank's runs of cells then sit together in its store.
  friend bool operator<(const Cell& a, const Cell& b) {
    return a.z != b.z ? a.z < b.z : a.y != b.y ? a.y < b.y : a.x < b.x;
  }
};
static_assert(sizeof(Cell) == 3 * 8);

struct Ghost {
  std::uint64_t id;
  double x[3], v[3];
};
static_assert(sizeof(Ghost) == 7 * 8);

// Coarse cells of the world: a whole number of cells of at least the
// radius along each periodic axis (so that the wrap maps cells to cells),
// cells of exactly the radius elsewhere.
class CellFrame {
 public:
  CellFrame(const PeriodicBox& box, double radius) {
    // A hair wider than the radius, so that rounding in the cell index
    // never puts a neighbour at the radius two cells away.
    radius *= 1.0 + 1e-9;
    for (std::size_t c = 0; c < 3; ++c) {
      wrap_[c] = box.wrap[c];
      if (wrap_[c]) {
        lo_[c] = box.lo[static_cast<int>(c)], len_[c] = box.length(static_cast<int>(c));
        n_[c] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(len_[c] / radius)));
        w_[c] = len_[c] / static_cast<double>(n_[c]);
      } else {
        lo_[c] = 0.0, len_[c] = 0.0, n_[c] = 0, w_[c] = radius;
      }
    }
  }
  Cell cell(double x, double y, double z) const { return {index(0, x), index(1, y), index(2, z)}; }
  // The neighbouring cell d (in -1..1) along axis c of index k, and the
  // image (in box lengths) a wrap across the box implies.
  std::int64_t step(std::size_t c, std::int64_t k, int d, int* shift = nullptr) const {
    std::int64_t v = k + d;
    int sh = 0;
    if (wrap_[c]) {
      if (v < 0) v += n_[c], sh = -1;
      if (v >= n_[c]) v -= n_[c], sh = 1;
    }
    if (shift) *shift = sh;
    return v;
  }
  // x inside the box on a periodic axis (as every rank computes it from
  // the same bits), x itself elsewhere.
  double wrapped(std::size_t c, double x) const {
    if (!wrap_[c] || (x >= lo_[c] && x < lo_[c] + len_[c])) return x;
    double w = x - len_[c] * std::floor((x - lo_[c]) / len_[c]);
    if (!(w < lo_[c] + len_[c])) w = lo_[c];
    return std::max(w, lo_[c]);
  }
  double length(std::size_t c) const { return len_[c]; }

 private:
  std::int64_t index(std::size_t c, double x) const {
    // Far-flung or non-finite agents share the outermost cells: the step's
    // own checks stop a non-finite state.
    constexpr double kFar = 1e15;
    if (!std::isfinite(x)) return 0;
    const double t = wrapped(c, x) - lo_[c];  // a stage may stand a little outside the box
    const double k = std::clamp(std::floor(t / w_[c]), -kFar, kFar);
    const auto i = static_cast<std::int64_t>(k);
    return wrap_[c] ? std::clamp<std::int64_t>(i, 0, n_[c] - 1) : i;
  }
  std::array<bool, 3> wrap_{};
  std::array<double, 3> lo_{}, len_{}, w_{};
  std::array<std::int64_t, 3> n_{};
};

// The run of each occupied cell, by open addressing (a cell's 27
// neighbours are looked up for every occupied cell of every evaluation).
class CellTable {
 public:
  static constexpr std::size_t kNone = ~std::size_t{0};
  explicit CellTable(const std::vector<Cell>& cells) : cells_(cells) {
    std::size_t size = 64;
    while (size < 2 * cells.size()) size *= 2;
    mask_ = size - 1;
    slot_.assign(size, kNone);
    for (std::size_t k = 0; k < cells.size(); ++k) {
      std::size_t h = hash(cells[k]) & mask_;
      while (slot_[h] != kNone) h = (h + 1) & mask_;
      slot_[h] = k;
    }
  }
  std::size_t find(const Cell& c) const {
    for (std::size_t h = hash(c) & mask_;; h = (h + 1) & mask_) {
      const std::size_t k = slot_[h];
      if (k == kNone || cells_[k] == c) return k;
    }
  }

 private:
  static std::size_t hash(const Cell& c) {
    std::uint64_t z = static_cast<std::uint64_t>(c.x) * 0x9e3779b97f4a7c15ull ^
                      static_cast<std::uint64_t>(c.y) * 0xc2b2ae3d27d4eb4full ^
                      static_cast<std::uint64_t>(c.z) * 0x165667b19e3779f9ull;
    z ^= z >> 29;
    return static_cast<std::size_t>(z);
  }
  const std::vector<Cell>& cells_;
  std::vector<std::size_t> slot_;
  std::size_t mask_ = 0;
};

class RemoteBoids final : public ForceKernel {
 public:
  RemoteBoids(const Boids& b, const Comm& c, ExchangeLog& log)
      : inner_(b.desc()), comm_(c), log_(log), frame_(b.box(), b.desc().radius) {}
  std::string_view name() const override { return inner_.name(); }
  std::string describe() const override {
    return inner_.describe() + "; on " + std::to_string(comm_.size()) + " MPI ranks (halo of the radius)";
  }
  // The rank's own grid: the system wraps and reorders its agents by it.
  KernelNeeds needs() const override { return inner_.needs(); }
  bool constrain(ParticleStore& store, std::int64_t step, double dt) const override {
    return inner_.constrain(store, step, dt);
  }
  // One rank's agents are not the flock: DistributedSystem measures it.
  void measures(const ForceState&, std::vector<std::pair<std::string, double>>&) const override {}
  // The candidates of the last evaluation: the next decomposition's
  // weights, so a resumed run balances (and sums its diagnostics) as the
  // straight one.
  std::vector<std::uint8_t> save_state() const override { return log_.save_work(); }
  void restore_state(std::span<const std::uint8_t> b) override { log_.restore_work(b); }

  void accumulate(const ForceState& s, double* a) const override {
    const auto t0 = Clock::now();
    evaluate(s, a);
    log_.compute_s += std::chrono::duration<double>(Clock::now() - t0).count();
  }

 private:
  void evaluate(const ForceState& s, double* a) const {
    const std::size_t n = s.n(), st = s.stride();
    const auto p = static_cast<std::size_t>(comm_.size()), me = static_cast<std::size_t>(comm_.rank());
    std::vector<Cell> cell_of(n);
    parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) cell_of[i] = frame_.cell(s.x[i], s.x[st + i], s.x[2 * st + i]);
    });
    std::vector<Cell> mine = cell_of;
    oneapi::tbb::parallel_sort(mine.begin(), mine.end());
    mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
    auto t0 = Clock::now();
    const std::vector<std::vector<Cell>> cells = comm_.allgatherv(mine);
    log_.comm_s += std::chrono::duration<double>(Clock::now() - t0).count();
    double sent = static_cast<double>(mine.size() * sizeof(Cell) * (p - 1));

    // near[k * p + r]: rank r occupies one of the 27 cells around my cell k.
    std::vector<std::uint8_t> near(mine.size() * p, 0);
    std::vector<std::unique_ptr<CellTable>> theirs(p);
    for (std::size_t r = 0; r < p; ++r)
      if (r != me && !cells[r].empty()) theirs[r] = std::make_unique<CellTable>(cells[r]);
    parallel_for(mine.size(), 64, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k)
        for (std::size_t r = 0; r < p; ++r) {
          if (!theirs[r]) continue;
          bool hit = false;
          for (int dz = -1; dz <= 1 && !hit; ++dz)
            for (int dy = -1; dy <= 1 && !hit; ++dy)
              for (int dx = -1; dx <= 1 && !hit; ++dx) {
                const Cell c{frame_.step(0, mine[k].x, dx), frame_.step(1, mine[k].y, dy),
                             frame_.step(2, mine[k].z, dz)};
                hit = theirs[r]->find(c) != CellTable::kNone;
              }
          near[k * p + r] = hit ? 1 : 0;
        }
    });
    // Agents in store order to each rank.
    std::vector<std::vector<Ghost>> out(p);
    const std::uint64_t* ids = s.store.ids();
    const CellTable mine_table(mine);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = mine_table.find(cell_of[i]);
      for (std::size_t r = 0; r < p; ++r)
        if (near[k * p + r])
          out[r].push_back({ids[i], {s.x[i], s.x[st + i], s.x[2 * st + i]}, {s.v[i], s.v[st + i], s.v[2 * st + i]}});
    }
    for (const auto& o : out) sent += static_cast<double>(o.size() * sizeof(Ghost));
    t0 = Clock::now();
    const std::vector<std::vector<Ghost>> in = comm_.alltoallv(out);
    log_.comm_s += std::chrono::duration<double>(Clock::now() - t0).count();
    log_.bytes += sent;

    sum_rules(s, a, cell_of, in);
  }

  // The rules over this rank's agents (rows of s) and the halo: each
  // agent's candidates are every agent of the 27 cells around its own, cell
  // by cell in a fixed order and by id within a cell, at positions wrapped
  // into the box plus the image of the cell. The same candidates in the
  // same order on any number of ranks: the same bits.
  void sum_rules(const ForceState& s, double* a, const std::vector<Cell>& cell_of,
                 const std::vector<std::vector<Ghost>>& in) const {
    const std::size_t n = s.n(), st = s.stride();
    std::size_t m = n;
    for (const auto& g : in) m += g.size();
    struct Agent {
      Cell cell;
      std::uint64_t id;
      std::uint64_t row;  // < n: this rank's row; else n + its place in the halo
    };
    std::vector<Agent> agents(m);
    std::vector<double> x(3 * m), v(3 * m);
    const std::uint64_t* ids = s.store.ids();
    parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        for (std::size_t c = 0; c < 3; ++c)
          x[c * m + i] = frame_.wrapped(c, s.x[c * st + i]), v[c * m + i] = s.v[c * st + i];
        agents[i] = {cell_of[i], ids[i], i};  // cell() wraps as x[] was wrapped
      }
    });
    std::size_t j = n;
    for (const auto& part : in)
      for (const Ghost& g : part) {
        for (std::size_t c = 0; c < 3; ++c) x[c * m + j] = frame_.wrapped(c, g.x[c]), v[c * m + j] = g.v[c];
        agents[j] = {frame_.cell(x[j], x[m + j], x[2 * m + j]), g.id, j};
        ++j;
      }
    // (cell, id) is unique: one sorted order, whatever the threads.
    oneapi::tbb::parallel_sort(agents.begin(), agents.end(), [](const Agent& l, const Agent& r) {
      return l.cell != r.cell ? l.cell < r.cell : l.id < r.id;
    });
    // Cell runs of the sorted agents.
    std::vector<Cell> cells;
    std::vector<std::size_t> start;
    std::vector<std::uint8_t> has_local;
    for (std::size_t k = 0; k < m; ++k) {
      if (k == 0 || agents[k].cell != agents[k - 1].cell) {
        cells.push_back(agents[k].cell), start.push_back(k), has_local.push_back(0);
      }
      if (agents[k].row < n) has_local.back() = 1;
    }
    start.push_back(m);
    const CellTable table(cells);
    const double L[3] = {frame_.length(0), frame_.length(1), frame_.length(2)};
    const BoidsDesc& d = inner_.desc();
    const detail::RuleParams rp = detail::rule_params(d);
    const bool zones = d.rules == FlockRules::Zones;
    // Candidates per agent: the next decomposition's weights.
    log_.particle_work.assign(n, 0.0);
    double* work = log_.particle_work.data();
    // The agents' state in sorted order: a cell's candidates are slices.
    std::vector<double> sorted(6 * m);
    parallel_for(m, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        const std::size_t r = agents[k].row;
        for (std::size_t c = 0; c < 3; ++c) sorted[c * m + k] = x[c * m + r], sorted[(3 + c) * m + k] = v[c * m + r];
      }
    });
    parallel_for(cells.size(), 16, [&](std::size_t c0, std::size_t c1) {
      std::vector<double> cand_buf;
      std::vector<double> ndx, ndy, ndz, nd2, nvx, nvy, nvz;
      struct Run {
        std::size_t b, e;
        double o[3];
      };
      for (std::size_t ci = c0; ci < c1; ++ci) {
        if (!has_local[ci]) continue;
        Run runs[27];
        int nruns = 0;
        std::size_t total = 0;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              int sx = 0, sy = 0, sz = 0;
              const Cell other{frame_.step(0, cells[ci].x, dx, &sx), frame_.step(1, cells[ci].y, dy, &sy),
                               frame_.step(2, cells[ci].z, dz, &sz)};
              const std::size_t oc = table.find(other);
              if (oc == CellTable::kNone) continue;
              runs[nruns++] = {start[oc], start[oc + 1], {sx * L[0], sy * L[1], sz * L[2]}};
              total += start[oc + 1] - start[oc];
            }
        if (cand_buf.size() < 6 * total) cand_buf.resize(6 * std::max(total, cand_buf.size()));
        double* cx = cand_buf.data();
        double *cy = cx + total, *cz = cy + total, *cvx = cz + total, *cvy = cvx + total, *cvz = cvy + total;
        std::size_t at = 0;
        for (int rr = 0; rr < nruns; ++rr) {
          const Run& run = runs[rr];
          for (std::size_t k = run.b; k < run.e; ++k, ++at) {
            cx[at] = sorted[k] + run.o[0], cy[at] = sorted[m + k] + run.o[1], cz[at] = sorted[2 * m + k] + run.o[2];
            cvx[at] = sorted[3 * m + k], cvy[at] = sorted[4 * m + k], cvz[at] = sorted[5 * m + k];
          }
        }
        const detail::CandidateView cand{cx, cy, cz, cvx, cvy, cvz, total};
        for (std::size_t k = start[ci]; k < start[ci + 1]; ++k) {
          const std::size_t i = agents[k].row;
          if (i >= n) continue;
          work[i] = static_cast<double>(total);
          const double xi[3] = {x[i], x[m + i], x[2 * m + i]};
          const double vi[3] = {v[i], v[m + i], v[2 * m + i]};
          double steer[3];
          if (zones) {
            ndx.clear(), ndy.clear(), ndz.clear(), nd2.clear(), nvx.clear(), nvy.clear(), nvz.clear();
            for (std::size_t q = 0; q < cand.n; ++q) {
              const double ex = cx[q] - xi[0], ey = cy[q] - xi[1], ez = cz[q] - xi[2];
              const double e2 = ex * ex + ey * ey + ez * ez;
              if (e2 > rp.r2) continue;
              ndx.push_back(ex), ndy.push_back(ey), ndz.push_back(ez), nd2.push_back(e2);
              nvx.push_back(cvx[q]), nvy.push_back(cvy[q]), nvz.push_back(cvz[q]);
            }
            const detail::NeighbourList list{ndx.data(), ndy.data(), ndz.data(), nd2.data(),
                                             nvx.data(), nvy.data(), nvz.data(), ndx.size()};
            if (!detail::zone_steer(d, s.t, ids[i], xi, vi, list, steer)) continue;
          } else {
            detail::RuleSums sums;
            detail::sum_candidates<simd::Native<double>>(rp, xi, vi, cand, sums);
            detail::finish_steering(d, xi, vi, sums, steer);
          }
          for (std::size_t c = 0; c < 3; ++c) a[c * st + i] += steer[c];
        }
      }
    });
    log_.work = std::accumulate(log_.particle_work.begin(), log_.particle_work.end(), 0.0);
  }

  Boids inner_;
  const Comm& comm_;
  ExchangeLog& log_;
  CellFrame frame_;
};

}  // namespace

std::unique_ptr<ForceKernel> make_remote_boids(const Boids& b, const Comm& comm, ExchangeLog& log) {
  if (b.desc().topological > 0)
    throw SceneError("[[forces]] type = \"boids\", topological = " + std::to_string(b.desc().topological) +
                     ": the k nearest agents may sit on any rank, so topological neighbours are not distributed over "
                     "MPI ranks (metric neighbours within `radius` are); run it on one rank");
  // A box of exactly twice the radius holds one cell an axis: a neighbour
  // at the radius would be met through both images (one process meets it
  // once, by the minimum image).
  const PeriodicBox box = b.box();
  for (int c = 0; c < 3; ++c)
    if (box.wrap[static_cast<std::size_t>(c)] && box.length(c) < 2.0 * b.desc().radius * (1.0 + 1e-9))
      throw SceneError(
          "[[forces]] type = \"boids\": on several MPI ranks a periodic box must be longer than twice "
          "the radius along every axis (box_max - box_min = " +
          std::to_string(box.length(c)) + ", radius = " + std::to_string(b.desc().radius) +
          "); widen the box a little or run it on one rank");
  return std::make_unique<RemoteBoids>(b, comm, log);
}

}  // namespace partix::mpi
