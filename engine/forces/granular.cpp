#include "partix/forces/granular.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "granular_contact.hpp"
#include "granular_walls.hpp"
#include "partix/core/error.hpp"
#include "partix/core/parallel.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/spatial/neighbors.hpp"
#include "partix/system.hpp"

namespace partix {

using detail::ContactIn;
using detail::ContactLaw;
using detail::ContactOut;
using detail::Surface;

// Contact histories in blocks of kBlock particles, each block's owned
// contacts in particle order: blocks are written by one task each (so any
// thread count writes the same), and swapped, not copied, when a step is
// committed.
constexpr std::size_t kBlock = 256;

// What an owner's contact gives its partner: the force on the owner (the
// partner takes its negative) and the torque on the partner.
struct Give {
  double f[3];
  double torque[3];
};

struct HistoryBlock {
  std::vector<std::uint32_t> start;  // kBlock + 1 offsets into entries
  std::vector<Granular::Contact> entries;
};

// One block's owned contacts of the evaluation in progress, beside its
// history entries: what each gives and the partner's index (kNoPartner:
// a wall).
struct GiveBlock {
  std::vector<Give> give;
  std::vector<std::uint32_t> partner;
};
constexpr std::uint32_t kNoPartner = ~std::uint32_t{0};

struct History {
  std::vector<HistoryBlock> blocks;
  std::size_t n = 0;
  std::span<const Granular::Contact> of(std::size_t i) const {
    if (i >= n) return {};
    const HistoryBlock& b = blocks[i / kBlock];
    const std::size_t l = i % kBlock;
    return {b.entries.data() + b.start[l], b.start[l + 1] - b.start[l]};
  }
  void resize(std::size_t count) {
    n = count;
    blocks.resize((count + kBlock - 1) / kBlock);
  }
  std::size_t size() const {
    std::size_t c = 0;
    for (const HistoryBlock& b : blocks) c += b.entries.size();
    return c;
  }
  std::size_t bytes() const {
    std::size_t c = 0;
    for (const HistoryBlock& b : blocks)
      c += b.entries.capacity() * sizeof(Granular::Contact) + b.start.capacity() * sizeof(std::uint32_t);
    return c;
  }
};

struct Granular::Impl {
  ContactLaw law{};
  std::vector<Surface> surfaces;
  PeriodicBox box{};
  History committed;
  double t_commit = 0.0;
  // The histories of the last evaluation (accumulate), for the state it
  // evaluated: when that is the committed state (leapfrog's closing
  // evaluation), end_step takes them instead of a second pass.
  mutable History trial;
  mutable double trial_t = -1.0;
  mutable std::uint64_t trial_x = 0;  // fingerprint of the positions evaluated
  // Scratch of one evaluation: per block what its owners give, and each
  // particle's received gifts (offsets and pointers, in owner order).
  mutable std::vector<GiveBlock> gives;
  mutable std::vector<std::uint32_t> received_start;
  mutable std::vector<const Give*> received;
  std::size_t scratch_bytes() const {
    std::size_t c = received_start.capacity() * sizeof(std::uint32_t) + received.capacity() * sizeof(const Give*);
    for (const GiveBlock& g : gives)
      c += g.give.capacity() * sizeof(Give) + g.partner.capacity() * sizeof(std::uint32_t);
    return c;
  }

  const Contact* find(std::size_t owner, std::uint64_t partner) const {
    for (const Contact& c : committed.of(owner))
      if (c.partner == partner) return &c;
    return nullptr;
  }
};

namespace {

// Everything one particle's contact loop needs of a state.
struct View {
  const ForceState& s;
  std::size_t st;
  const double* r;
  const std::uint64_t* id;
  const double* w;  // omega blocks
  // sqrt(m* k_n) of every pair and of every wall contact, for Hooke with
  // one mass (0: computed per contact).
  double sqrt_mk = 0.0, sqrt_mk_wall = 0.0;
  double radius(std::size_t i) const { return r[i]; }
  void omega(std::size_t i, double* o) const {
    for (int c = 0; c < 3; ++c) o[c] = w[c * st + i];
  }
};

// The contact of i with neighbour j (displacement i -> j, squared distance
// d2), evaluated in its owner's orientation; false when they do not touch.
// owner: whether i owns it.
[[gnu::always_inline]] inline bool pair_contact(const Granular::Impl& impl, const View& w, std::size_t i, std::size_t j,
                                                double dx, double dy, double dz, double d2, double tau, bool& owner,
                                                ContactOut& o) {
  const ForceState& s = w.s;
  const std::size_t st = w.st;
  const double reach = w.radius(i) + w.radius(j);
  if (!(d2 < reach * reach) || d2 == 0.0) return false;
  owner = w.id[i] < w.id[j];
  const std::size_t a = owner ? i : j, b = owner ? j : i;
  const double dist = std::sqrt(d2);
  // n from b to a: the displacement i -> j is (dx, dy, dz).
  const double scale = (owner ? -1.0 : 1.0) / dist;
  ContactIn in{};
  in.n[0] = scale * dx;
  in.n[1] = scale * dy;
  in.n[2] = scale * dz;
  in.sqrt_mk = w.sqrt_mk;
  in.delta = reach - dist;
  if (w.sqrt_mk == 0.0) {
    const double ma = s.mass(a), mb = s.mass(b);
    in.mstar = ma * mb / (ma + mb);
  }
  const double ra = w.radius(a), rb = w.radius(b);
  in.rstar = ra * rb / (ra + rb);
  in.arm_a = ra - 0.5 * in.delta;
  in.arm_b = rb - 0.5 * in.delta;
  for (int c = 0; c < 3; ++c) in.dv[c] = s.v[c * st + a] - s.v[c * st + b];
  double wa[3], wb[3];
  w.omega(a, wa);
  w.omega(b, wb);
  in.wa = wa;
  in.wb = wb;
  if (const Granular::Contact* h = impl.find(a, w.id[b])) {
    for (int c = 0; c < 3; ++c) in.slip[c] = h->slip[c], in.roll[c] = h->roll[c];
  }
  in.tau = tau;
  detail::contact_into(impl.law, in, o);
  return true;
}

// Visits particle i's wall contacts: f(out, wall_id).
template <class F>
void for_each_wall_contact(const Granular::Impl& impl, const View& w, std::size_t i, double tau, F&& f) {
  const ForceState& s = w.s;
  const std::size_t st = w.st;
  const double ri = w.radius(i);
  for (std::size_t k = 0; k < impl.surfaces.size(); ++k) {
    double x[3];
    for (int c = 0; c < 3; ++c) x[c] = s.x[c * st + i];
    detail::SurfaceHit hit;
    if (!detail::touch(impl.surfaces[k], x, ri, s.t, hit)) continue;
    ContactIn in{};
    for (int c = 0; c < 3; ++c) in.n[c] = hit.n[c];
    in.delta = hit.delta;
    in.mstar = s.mass(i);
    in.rstar = hit.rstar > 0.0 ? hit.rstar : ri;
    in.arm_a = ri - in.delta;
    in.arm_b = 0.0;
    const Vec3& vw = impl.surfaces[k].velocity;
    for (int c = 0; c < 3; ++c) in.dv[c] = s.v[c * st + i] - vw[c];
    double wi[3];
    w.omega(i, wi);
    in.wa = wi;
    in.wb = nullptr;
    const std::uint64_t wall_id = Granular::kWallId - k;
    if (const Granular::Contact* h = impl.find(i, wall_id)) {
      for (int c = 0; c < 3; ++c) in.slip[c] = h->slip[c], in.roll[c] = h->roll[c];
    }
    in.tau = tau;
    in.sqrt_mk = w.sqrt_mk_wall;
    ContactOut o;
    detail::contact_into(impl.law, in, o);
    o.overlap = in.delta / ri;
    f(o, wall_id);
  }
}

// Visits every contact of particle i in state s: f(out, partner_id, is_owner)
// with the contact evaluated in its owner's orientation (both sides of
// each pair: for the diagnostics, not the force).
template <class F>
void for_each_contact(const Granular::Impl& impl, const View& w, std::size_t i, double rmax, double tau, F&& f) {
  const PointsView pts = w.s.points();
  w.s.neighbors->for_each(pts, i, w.radius(i) + rmax, [&](std::size_t j, double dx, double dy, double dz, double d2) {
    bool owner = false;
    ContactOut o;
    if (!pair_contact(impl, w, i, j, dx, dy, dz, d2, tau, owner, o)) return;
    const double ri = w.radius(i), rj = w.radius(j);
    o.overlap = (ri + rj - std::sqrt(d2)) / std::min(ri, rj);  // for the diagnostics only
    f(o, w.id[j], owner);
  });
  for_each_wall_contact(impl, w, i, tau, [&](const ContactOut& o, std::uint64_t wall) { f(o, wall, true); });
}

// Visits the contacts particle i owns (partners of higher id, then its
// walls): f(out, partner_id, partner_index), kNoPartner for a wall.
template <class F>
void for_each_owned_contact(const Granular::Impl& impl, const View& w, std::size_t i, double rmax, double tau, F&& f) {
  const std::uint64_t id = w.id[i];
  auto owned = [&](std::size_t j) { return w.id[j] > id; };
  w.s.neighbors->for_each_if(w.s.points(), i, w.radius(i) + rmax, owned,
                             [&](std::size_t j, double dx, double dy, double dz, double d2) {
                               bool owner = false;
                               ContactOut o;
                               if (pair_contact(impl, w, i, j, dx, dy, dz, d2, tau, owner, o))
                                 f(o, w.id[j], static_cast<std::uint32_t>(j));
                             });
  for_each_wall_contact(impl, w, i, tau, [&](const ContactOut& o, std::uint64_t wall) { f(o, wall, kNoPartner); });
}

// a += force / m, and the spin rows += torque / I (solid spheres).
void add_acceleration(const ForceState& s, const View& w, std::size_t i, const double* f, const double* tq, double* a) {
  const std::size_t st = w.st;
  const double m = s.mass(i), r = w.radius(i);
  const double inertia = 0.4 * m * r * r;
  const double inv_m = 1.0 / m, inv_i = inertia > 0.0 ? 1.0 / inertia : 0.0;
  for (int c = 0; c < 3; ++c) {
    a[c * st + i] += f[c] * inv_m;
    a[(3 + c) * st + i] += tq[c] * inv_i;
  }
}

View view_of(const ForceState& s, const ContactLaw& law) {
  if (!s.store.spin()) throw std::logic_error("granular: the store holds no spins (ParticleStore::enable_spin)");
  View w{s, s.stride(), s.store.scalar(Attr::Radius), s.store.ids(), s.v + 3 * s.stride()};
  if (!s.store.has(Attr::Mass) && law.model == GranularModel::Hooke) {
    const double m = s.store.uniform_mass();
    w.sqrt_mk = std::sqrt(0.5 * m * law.kn);
    w.sqrt_mk_wall = std::sqrt(m * law.kn);
  }
  return w;
}

}  // namespace

Granular::Granular(const GranularDesc& d, double max_radius)
    : d_(d), max_radius_(max_radius), impl_(std::make_unique<Impl>()) {
  c_ = d.normal_damping >= 0.0 ? d.normal_damping
                               : granular_damping_for_restitution(d.model, d.restitution, d.limit_damping);
  ContactLaw& law = impl_->law;
  law.model = d.model;
  law.c = c_;
  law.ct = d.tangential_damping;
  law.mu = d.friction;
  law.mu_roll = d.rolling_friction;
  law.clamp = d.limit_damping;
  if (d.model == GranularModel::Hooke) {
    law.kn = d.stiffness;
    law.kt = d.tangential_stiffness >= 0.0 ? d.tangential_stiffness : 2.0 / 7.0 * d.stiffness;
  } else if (d.youngs_modulus > 0.0) {
    // Identical spheres: E* = E / (2 (1 - nu^2)), K = 4/3 E* sqrt(R*);
    // Mindlin k_t = 8 G* sqrt(R* delta), G* = G / (2 (2 - nu)), G = E / (2 (1 + nu)).
    const double nu = d.poisson_ratio;
    const double estar = d.youngs_modulus / (2.0 * (1.0 - nu * nu));
    const double gstar = d.youngs_modulus / (2.0 * (1.0 + nu)) / (2.0 * (2.0 - nu));
    law.kn = 4.0 / 3.0 * estar;
    law.kt = d.tangential_stiffness >= 0.0 ? d.tangential_stiffness : 8.0 * gstar;
  } else {
    law.kn = d.stiffness;
    law.kt = d.tangential_stiffness >= 0.0 ? d.tangential_stiffness : 2.0 / 7.0 * d.stiffness;
  }
  impl_->surfaces = detail::surfaces_of(d.walls);
  impl_->box = d.periodic;
}

Granular::~Granular() = default;

KernelNeeds Granular::needs() const {
  KernelNeeds k;
  k.attributes = {Attr::Radius};
  k.spatial = Spatial::Grid;
  k.neighbors.radius = 2.0 * max_radius_;
  k.neighbors.box = impl_->box;
  k.spin = true;
  return k;
}

std::string Granular::describe() const {
  std::string out = d_.model == GranularModel::Hooke ? "granular: Hooke spring-dashpot" : "granular: Hertz-Mindlin";
  out += ", damping c " + format_number(c_);
  if (d_.normal_damping < 0.0) out += " (restitution " + format_number(d_.restitution) + ")";
  out += d_.limit_damping ? ", never attractive" : ", attractive damping allowed";
  out += ", friction " + format_number(d_.friction) + ", rolling " + format_number(d_.rolling_friction);
  out += ", " + std::to_string(impl_->surfaces.size()) + " wall surface(s); contact history " +
         std::to_string(sizeof(Contact)) + " B per contact, kept twice (committed and trial)";
  return out;
}

namespace {

std::uint64_t bits_of(double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

// A fingerprint of particle i's position (combined by xor: any order).
std::uint64_t position_print(const ForceState& s, std::size_t i) {
  const std::size_t st = s.stride();
  return (bits_of(s.x[i]) * 0x9E3779B97F4A7C15ull) ^ (bits_of(s.x[st + i]) * 0xC2B2AE3D27D4EB4Full) ^
         (bits_of(s.x[2 * st + i]) * 0x165667B19E3779F9ull) ^ (i * 0x27D4EB2F165667C5ull);
}

// Each contact is evaluated once, by its owner (the particle of lower id),
// in a pass over blocks that records the history and what the partner
// receives; the gifts are then sorted by partner (a counting sort, in
// block order), and a second pass has each particle add what it received.
// Each particle adds in a fixed order (the sum of its owned contacts in
// neighbour order and its walls, then the sum of its gifts in owner
// order), so any thread count gives the same bits, with no atomics, at
// half the contact evaluations of summing both sides. With a null a, only
// the histories (end_step's pass): no gifts are kept or given.
void evaluate(Granular::Impl& im, double rmax, const ForceState& s, double* a) {
  if (!s.neighbors) throw std::logic_error("granular: no neighbour search");
  const View w = view_of(s, im.law);
  const std::size_t n = s.n();
  const double tau = s.t - im.t_commit;
  History& trial = im.trial;
  trial.resize(n);
  im.gives.resize(trial.blocks.size());
  std::vector<std::uint64_t> prints(trial.blocks.size());
  parallel_for(trial.blocks.size(), 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      HistoryBlock& hb = trial.blocks[b];
      GiveBlock& gb = im.gives[b];
      hb.entries.clear();
      gb.give.clear();
      gb.partner.clear();
      hb.start.assign(kBlock + 1, 0);
      std::uint64_t print = 0;
      const std::size_t end = std::min(n, (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < end; ++i) {
        double f[3] = {0.0, 0.0, 0.0}, tq[3] = {0.0, 0.0, 0.0};
        auto own = [&](const ContactOut& o, std::uint64_t partner, std::uint32_t partner_index) {
          hb.entries.push_back({partner, {o.slip[0], o.slip[1], o.slip[2]}, {o.roll[0], o.roll[1], o.roll[2]}});
          if (!a) return;
          gb.give.push_back({{o.f[0], o.f[1], o.f[2]}, {o.torque_b[0], o.torque_b[1], o.torque_b[2]}});
          gb.partner.push_back(partner_index);
          for (int c = 0; c < 3; ++c) f[c] += o.f[c], tq[c] += o.torque_a[c];
        };
        // The pairs where i is the owner (lower id); the others are the partner's to evaluate.
        for_each_owned_contact(im, w, i, rmax, tau, own);
        hb.start[i - b * kBlock + 1] = static_cast<std::uint32_t>(hb.entries.size());
        print ^= position_print(s, i);
        if (a) add_acceleration(s, w, i, f, tq, a);
      }
      for (std::size_t l = end - b * kBlock + 1; l <= kBlock; ++l) hb.start[l] = hb.start[end - b * kBlock];
      prints[b] = print;
    }
  });
  std::uint64_t print = 0;
  for (std::uint64_t p : prints) print ^= p;
  im.trial_t = s.t;
  im.trial_x = print;
  if (!a) return;
  // Gifts by partner: counts, offsets, then the pointers in block order
  // (serial: a few bytes per contact, ~1% of the step).
  std::vector<std::uint32_t>& start = im.received_start;
  start.assign(n + 1, 0);
  for (const GiveBlock& gb : im.gives)
    for (std::uint32_t j : gb.partner)
      if (j != kNoPartner) ++start[j + 1];
  for (std::size_t j = 0; j < n; ++j) start[j + 1] += start[j];
  im.received.resize(start[n]);
  for (const GiveBlock& gb : im.gives)
    for (std::size_t k = 0; k < gb.partner.size(); ++k)
      if (const std::uint32_t j = gb.partner[k]; j != kNoPartner) im.received[start[j]++] = &gb.give[k];
  for (std::size_t j = n; j > 0; --j) start[j] = start[j - 1];  // each start moved to the next one's
  start[0] = 0;
  parallel_for(n, 1024, [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      if (start[i] == start[i + 1]) continue;
      double f[3] = {0.0, 0.0, 0.0}, tq[3] = {0.0, 0.0, 0.0};
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
        const Give& g = *im.received[k];
        for (int c = 0; c < 3; ++c) f[c] -= g.f[c], tq[c] += g.torque[c];
      }
      add_acceleration(s, w, i, f, tq, a);
    }
  });
}

}  // namespace

void Granular::accumulate(const ForceState& s, double* a) const { evaluate(*impl_, max_radius_, s, a); }

double Granular::potential(const ForceState& s) const {
  if (!s.neighbors) return 0.0;
  const View w = view_of(s, impl_->law);
  const double tau = s.t - impl_->t_commit;
  // Each contact's energy once, from its owner's side (as the force).
  return deterministic_sum(s.n(), [&](std::size_t i) {
    double e = 0.0;
    for_each_owned_contact(*impl_, w, i, max_radius_, tau,
                           [&](const ContactOut& o, std::uint64_t, std::uint32_t) { e += o.energy; });
    return e;
  });
}

void Granular::end_step(const ForceState& s, double) {
  // The committed state's histories: those of the last evaluation when it
  // evaluated exactly these positions at this time (leapfrog, with the
  // half-step velocities there, as LAMMPS's velocity Verlet), else one
  // more pass that records them (and whose accelerations are thrown away).
  const std::size_t n = s.n();
  std::uint64_t print = 0;
  for (std::size_t i = 0; i < n; ++i) print ^= position_print(s, i);
  if (!(impl_->trial_t == s.t && impl_->trial_x == print && impl_->trial.n == n))
    evaluate(*impl_, max_radius_, s, nullptr);
  std::swap(impl_->committed, impl_->trial);
  impl_->trial_t = -1.0;
  impl_->t_commit = s.t;
}

void Granular::on_reindex(std::span<const std::uint32_t> old_index, std::size_t) {
  // Entries are keyed by the partner's id, so only the owners move. Into
  // the trial history's storage (stale between steps), so that no block
  // reallocates: a fresh history, sized exactly, grew again in the next
  // evaluation (page faults, 3% of a dense packing's step).
  const History& old = impl_->committed;
  History& moved = impl_->trial;
  moved.resize(old_index.size());
  const std::size_t n = old_index.size();
  parallel_for(moved.blocks.size(), 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      HistoryBlock& hb = moved.blocks[b];
      hb.start.assign(kBlock + 1, 0);
      hb.entries.clear();
      const std::size_t end = std::min(n, (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < end; ++i) {
        const auto list = old.of(old_index[i]);
        hb.entries.insert(hb.entries.end(), list.begin(), list.end());
        hb.start[i - b * kBlock + 1] = static_cast<std::uint32_t>(hb.entries.size());
      }
      for (std::size_t l = end - b * kBlock + 1; l <= kBlock; ++l) hb.start[l] = hb.start[end - b * kBlock];
    }
  });
  std::swap(impl_->committed, impl_->trial);
  impl_->trial_t = -1.0;
}

// Layout: n, t_commit, then per particle its entry count and entries.
std::vector<std::uint8_t> Granular::save_state() const {
  const History& h = impl_->committed;
  // Sized first, then filled: one allocation, and no copy from an empty
  // list's (possibly null) data.
  const std::size_t bytes = 2 * sizeof(std::uint64_t) + h.n * sizeof(std::uint64_t) + h.size() * sizeof(Contact);
  std::vector<std::uint8_t> out(bytes);
  std::size_t at = 0;
  auto put = [&](const void* p, std::size_t len) {
    if (len == 0) return;
    std::memcpy(out.data() + at, p, len);
    at += len;
  };
  const std::uint64_t n = h.n;
  put(&n, sizeof n);
  put(&impl_->t_commit, sizeof(double));
  for (std::size_t i = 0; i < h.n; ++i) {
    const auto list = h.of(i);
    const std::uint64_t count = list.size();
    put(&count, sizeof count);
    put(list.data(), list.size_bytes());
  }
  return out;
}

void Granular::restore_state(std::span<const std::uint8_t> bytes) {
  std::size_t at = 0;
  auto get = [&](void* p, std::size_t len) {
    if (at + len > bytes.size()) throw std::invalid_argument("granular: contact history truncated");
    if (len == 0) return;
    std::memcpy(p, bytes.data() + at, len);
    at += len;
  };
  std::uint64_t n = 0;
  get(&n, sizeof n);
  double t = 0.0;
  get(&t, sizeof t);
  History h;
  h.resize(n);
  for (std::size_t b = 0; b < h.blocks.size(); ++b) h.blocks[b].start.assign(kBlock + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t count = 0;
    get(&count, sizeof count);
    if (count > bytes.size() / sizeof(Contact)) throw std::invalid_argument("granular: contact history corrupt");
    HistoryBlock& hb = h.blocks[i / kBlock];
    const std::size_t first = hb.entries.size();
    hb.entries.resize(first + count);
    get(hb.entries.data() + first, count * sizeof(Contact));
    hb.start[i % kBlock + 1] = static_cast<std::uint32_t>(hb.entries.size());
  }
  // Offsets of the unused tail of the last block stay at its end.
  if (!h.blocks.empty()) {
    HistoryBlock& last = h.blocks.back();
    const std::size_t used = n - (h.blocks.size() - 1) * kBlock;
    for (std::size_t l = used + 1; l <= kBlock; ++l) last.start[l] = last.start[used];
  }
  if (at != bytes.size()) throw std::invalid_argument("granular: contact history has trailing bytes");
  impl_->committed = std::move(h);
  impl_->t_commit = t;
  impl_->trial_t = -1.0;
}

std::span<const Granular::Contact> Granular::contacts_of(std::size_t i) const { return impl_->committed.of(i); }

std::size_t Granular::contact_count() const { return impl_->committed.size(); }

std::size_t Granular::bytes() const { return impl_->committed.bytes() + impl_->trial.bytes() + impl_->scratch_bytes(); }

void Granular::measures(const ForceState& s, std::vector<std::pair<std::string, double>>& out) const {
  if (!s.neighbors || s.n() == 0) return;
  const View w = view_of(s, impl_->law);
  const double tau = s.t - impl_->t_commit;
  const std::size_t nsurf = impl_->surfaces.size();
  constexpr std::size_t kWalls = 8;  // moving walls reported
  // [0] contacts, [1] largest relative overlap (max: exact in any order),
  // [2 + k] normal force on wall k.
  const std::size_t n = s.n(), blocks = (n + kReduceBlock - 1) / kReduceBlock;
  std::vector<std::array<double, 2 + kWalls>> part(blocks);
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      std::array<double, 2 + kWalls> acc{};
      for (std::size_t i = b * kReduceBlock; i < std::min(n, (b + 1) * kReduceBlock); ++i) {
        for_each_contact(*impl_, w, i, max_radius_, tau, [&](const ContactOut& o, std::uint64_t partner, bool) {
          acc[0] += 1.0;
          acc[1] = std::max(acc[1], o.overlap);
          if (nsurf > 0 && partner >= kWallId - (nsurf - 1)) {
            const std::size_t wall = impl_->surfaces[kWallId - partner].wall;
            if (wall < kWalls) acc[2 + wall] += o.fn;
          }
        });
      }
      part[b] = acc;
    }
  });
  std::array<double, 2 + kWalls> sum{};
  for (const auto& p : part) {
    sum[0] += p[0];
    sum[1] = std::max(sum[1], p[1]);
    for (std::size_t k = 0; k < kWalls; ++k) sum[2 + k] += p[2 + k];
  }
  out.emplace_back("contacts_per_particle", sum[0] / static_cast<double>(n));
  out.emplace_back("max_overlap", sum[1]);
  for (std::size_t k = 0; k < d_.walls.size() && k < kWalls; ++k) {
    if (!d_.walls[k].moving()) continue;
    const double area = detail::wall_area(d_.walls[k]);
    const std::string name = "wall" + std::to_string(k);
    out.emplace_back(name + "_force", sum[2 + k]);
    if (area > 0.0) out.emplace_back(name + "_pressure", sum[2 + k] / area);
  }
}

namespace {
std::string short_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
}  // namespace

std::optional<FrequencyHint> Granular::frequency_hint(const ForceState& s) const {
  const double tc = contact_time(s.store);
  if (!std::isfinite(tc)) return std::nullopt;
  return FrequencyHint{.omega = std::numbers::pi / tc,
                       .what = "the shortest granular contact, t_c = " + short_number(tc),
                       .bounds_stability = true};
}

double Granular::contact_time(const ParticleStore& store) const {
  // The shortest contact of two identical grains of the scene (Hooke: the
  // lightest; Hertz: t_c ~ (m*^2 / (K^2 v))^(1/5), K ~ sqrt(R*)).
  if (store.size() == 0) return std::numeric_limits<double>::infinity();
  const double* r = store.scalar(Attr::Radius);
  const GranularRebound reb = granular_rebound(d_.model, c_, d_.limit_damping);
  double shortest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < store.size(); ++i) {
    const double mstar = 0.5 * store.mass(i);
    double t;
    if (d_.model == GranularModel::Hooke) {
      t = reb.duration * std::sqrt(mstar / impl_->law.kn);
    } else {
      const double k = impl_->law.kn * std::sqrt(0.5 * r[i]);
      t = reb.duration * std::pow(mstar * mstar / (k * k * d_.characteristic_velocity), 0.2);
    }
    if (t < shortest) shortest = t;
    if (d_.model == GranularModel::Hooke && !store.has(Attr::Mass)) break;  // one mass: one answer
  }
  return shortest;
}

}  // namespace partix
