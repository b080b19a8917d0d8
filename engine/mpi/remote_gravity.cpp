// Barnes-Hut over locally essential trees and direct summation over an
// all-gather: the forces of every rank's particles on this rank's.
#include "remote_gravity.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>

#include "../forces/gravity_sums.hpp"
#include "partix/core/parallel.hpp"
#include "partix/spatial/octree.hpp"

namespace partix::mpi {
namespace {

using Clock = std::chrono::steady_clock;

// Boxes per rank that other ranks cut their trees for: more boxes, tighter
// trees sent, more extraction work (each box is tested at every node the
// extraction visits).
constexpr std::size_t kBoxesPerRank = 128;

// A kernel whose potential is read in a collective: the ranks agree on
// whether every cache is current, else all evaluate afresh (one rank
// walking alone would wait for the others forever).
class RemoteKernel : public ForceKernel {
 public:
  RemoteKernel(const GravityDesc& d, const Comm& c, ExchangeLog& log) : d_(d), comm_(c), log_(log) {}
  bool has_potential() const override { return true; }
  KeplerPart kepler_part() const override { return {}; }  // no rank holds the whole Kepler problem
  double potential(const ForceState& s) const override {
    std::vector<double> own;
    const double* phi = potentials(s, own);
    return 0.5 * deterministic_sum(s.n(), [&](std::size_t i) { return s.mass(i) * phi[i]; });
  }
  bool particle_energies(const ForceState& s, double* e) const override {
    std::vector<double> own;
    const double* phi = potentials(s, own);
    for (std::size_t i = 0; i < s.n(); ++i) e[i] += 0.5 * s.mass(i) * phi[i];
    return true;
  }
  // The interactions of the last evaluation: the next decomposition's
  // weights, so a resumed run balances (and migrates) as the straight one.
  std::vector<std::uint8_t> save_state() const override { return log_.save_work(); }
  void restore_state(std::span<const std::uint8_t> b) override { log_.restore_work(b); }

  void accumulate(const ForceState& s, double* a) const override {
    const auto t0 = Clock::now();
    evaluate(s, a, s.potential);
    log_.compute_s += std::chrono::duration<double>(Clock::now() - t0).count();
  }

 protected:
  virtual void evaluate(const ForceState& s, double* a, double* phi) const = 0;
  GravityDesc d_;
  const Comm& comm_;
  ExchangeLog& log_;

 private:
  const double* potentials(const ForceState& s, std::vector<double>& own) const {
    const bool current = s.potential && s.potential_current;
    if (!comm_.any(!current)) return s.potential;
    double* phi = s.potential;
    if (!phi) {
      own.resize(s.n());
      phi = own.data();
    }
    evaluate(s, nullptr, phi);
    return phi;
  }
};

class RemoteBarnesHut final : public RemoteKernel {
 public:
  RemoteBarnesHut(const GravityDesc& d, const Comm& c, ExchangeLog& log) : RemoteKernel(d, c, log), tree_(d) {}
  std::string_view name() const override { return "gravity_barnes_hut"; }
  std::string describe() const override {
    return tree_.describe() + "; on " + std::to_string(comm_.size()) + " MPI ranks (locally essential trees)";
  }
  KernelNeeds needs() const override { return tree_.needs(); }
  std::optional<FrequencyHint> frequency_hint(const ForceState& s) const override { return tree_.frequency_hint(s); }

 private:
  void evaluate(const ForceState& s, double* a, double* phi) const override {
    const Octree& t = *s.octree;
    // Every rank's target boxes to every rank; then each cuts its tree for
    // each other rank and sends the cut.
    const std::vector<TargetBox> mine = let_target_boxes(t, static_cast<std::size_t>(d_.group_size), kBoxesPerRank);
    auto t0 = Clock::now();
    const std::vector<std::vector<TargetBox>> boxes = comm_.allgatherv(mine);
    log_.comm_s += std::chrono::duration<double>(Clock::now() - t0).count();
    const auto p = static_cast<std::size_t>(comm_.size()), me = static_cast<std::size_t>(comm_.rank());
    std::vector<std::vector<LetNode>> nodes_out(p);
    std::vector<std::vector<LetPoint>> points_out(p);
    double sent = static_cast<double>(mine.size() * sizeof(TargetBox) * (p - 1));
    for (std::size_t r = 0; r < p; ++r) {
      if (r == me) continue;
      LetTree let = extract_let(t, boxes[r]);
      sent += static_cast<double>(let.bytes());
      nodes_out[r] = std::move(let.nodes);
      points_out[r] = std::move(let.points);
    }
    t0 = Clock::now();
    std::vector<std::vector<LetNode>> nodes_in = comm_.alltoallv(nodes_out);
    std::vector<std::vector<LetPoint>> points_in = comm_.alltoallv(points_out);
    log_.comm_s += std::chrono::duration<double>(Clock::now() - t0).count();
    std::vector<LetTree> remote;
    for (std::size_t r = 0; r < p; ++r)
      if (r != me && !nodes_in[r].empty()) remote.push_back({std::move(nodes_in[r]), std::move(points_in[r])});
    log_.bytes += sent;
    log_.particle_work.assign(s.n(), 0.0);
    tree_.accumulate_with(s, a, phi, remote, log_.particle_work.data());
    log_.work = std::accumulate(log_.particle_work.begin(), log_.particle_work.end(), 0.0);
  }
  BarnesHutGravity tree_;
};

struct Source {
  std::uint64_t id;
  double x, y, z, m;
};
static_assert(sizeof(Source) == 5 * 8);

// Every particle from every rank, sorted by id: each target's sum runs
// over the same sources in the same order whatever the decomposition, so
// the accelerations have the same bits on any number of ranks.
class RemoteDirect final : public RemoteKernel {
 public:
  using RemoteKernel::RemoteKernel;
  std::string_view name() const override { return "gravity_direct"; }
  std::string describe() const override {
    return "gravity_direct: softened direct summation over all ranks (an all-gather in id order), eps = " +
           std::to_string(d_.softening) + "; on " + std::to_string(comm_.size()) + " MPI ranks";
  }

 private:
  void evaluate(const ForceState& s, double* a, double* phi) const override {
    const std::size_t n = s.n(), st = s.stride();
    std::vector<Source> mine(n);
    for (std::size_t i = 0; i < n; ++i) mine[i] = {s.store.ids()[i], s.x[i], s.x[st + i], s.x[2 * st + i], s.mass(i)};
    std::vector<Source> all;
    const auto t0 = Clock::now();
    for (auto& part : comm_.allgatherv(mine)) all.insert(all.end(), part.begin(), part.end());
    log_.comm_s += std::chrono::duration<double>(Clock::now() - t0).count();
    std::sort(all.begin(), all.end(), [](const Source& l, const Source& r) { return l.id < r.id; });
    log_.bytes += static_cast<double>(n * sizeof(Source) * static_cast<std::size_t>(comm_.size() - 1));
    const std::size_t m = all.size();
    std::vector<double> X(m), Y(m), Z(m), M(m);
    for (std::size_t j = 0; j < m; ++j) X[j] = all[j].x, Y[j] = all[j].y, Z[j] = all[j].z, M[j] = all[j].m;
    const double eps2 = d_.softening * d_.softening, G = d_.G;
    parallel_for(n, 16, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        const detail::GravitySum g =
            detail::sum_points(X.data(), Y.data(), Z.data(), M.data(), m, s.x[i], s.x[st + i], s.x[2 * st + i], eps2);
        if (a)
          for (int c = 0; c < 3; ++c) a[c * st + i] += G * g.a[c];
        // The self pair (r = eps) is removed as in DirectGravity.
        if (phi) phi[i] = -G * (g.phi - (eps2 > 0.0 ? s.mass(i) / std::sqrt(eps2) : 0.0));
      }
    });
    log_.particle_work.assign(n, static_cast<double>(m));
    log_.work = static_cast<double>(n) * static_cast<double>(m);
  }
};

}  // namespace

std::unique_ptr<ForceKernel> make_remote_gravity(const GravityDesc& d, const Comm& comm, ExchangeLog& log) {
  if (d.solver == GravitySolver::Direct) return std::make_unique<RemoteDirect>(d, comm, log);
  return std::make_unique<RemoteBarnesHut>(d, comm, log);
}

}  // namespace partix::mpi
