#include "partix/core/particle_store.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "partix/core/parallel.hpp"

namespace partix {
namespace {

constexpr std::size_t kStrideQuantum = kAlignment / sizeof(double);

std::size_t round_stride(std::size_t n) { return (n + kStrideQuantum - 1) / kStrideQuantum * kStrideQuantum; }

// Rewrites one column out of place into `scratch`, then swaps the two:
// op(in_block, out_block) per component block, with blocks of element type
// T (bit copies: doubles stay exact). The scratch buffer is reused from
// column to column and call to call, so a compaction every step touches no
// fresh pages. Slots from `size` to the stride are zeroed (the padding
// invariant).
template <class T, class Op>
void rewrite_column(AlignedBuffer& col, AlignedBuffer& scratch, int comps, std::size_t stride, std::size_t size,
                    Op&& op) {
  if (scratch.bytes() < col.bytes() || scratch.shared()) scratch.reset(col.bytes());
  for (int c = 0; c < comps; ++c) {
    const T* in = reinterpret_cast<const T*>(col.data()) + static_cast<std::size_t>(c) * stride;
    T* dst = reinterpret_cast<T*>(scratch.data()) + static_cast<std::size_t>(c) * stride;
    op(in, dst);
    std::memset(dst + size, 0, (stride - size) * sizeof(T));
  }
  std::swap(col, scratch);
}

template <class Op>
void rewrite_any(AlignedBuffer& col, AlignedBuffer& scratch, Attr a, int rows, std::size_t stride, std::size_t size,
                 Op&& op) {
  const AttrInfo& info = attr_info(a);
  if (info.bytes_per_component() == 8)
    rewrite_column<std::uint64_t>(col, scratch, rows, stride, size, op);
  else
    rewrite_column<std::uint8_t>(col, scratch, rows, stride, size, op);
}

// Columns of one shape share a scratch buffer, so swapping never leaves a
// small buffer where a large one is needed next.
std::size_t scratch_class(Attr a, int rows) {
  const AttrInfo& i = attr_info(a);
  return rows == 6 ? 3 : i.components == 3 ? 0 : i.bytes_per_component() == 8 ? 1 : 2;
}

bool is_phase_space(Attr a) { return a == Attr::Position || a == Attr::Velocity || a == Attr::Acceleration; }

}  // namespace

ParticleStore::ParticleStore() { allocate(kCoreAttrs); }

int ParticleStore::rows(Attr a) const { return spin_ && is_phase_space(a) ? 6 : attr_info(a).components; }

std::size_t ParticleStore::column_bytes(Attr a, std::size_t stride) const {
  return stride * static_cast<std::size_t>(rows(a) * attr_info(a).bytes_per_component());
}

void ParticleStore::enable_spin() {
  if (spin_) return;
  for (Attr a : {Attr::Position, Attr::Velocity, Attr::Acceleration}) {
    AlignedBuffer out(2 * column(a).bytes());  // zero-filled
    if (column(a).bytes() > 0) std::memcpy(out.data(), column(a).data(), column(a).bytes());
    column(a) = std::move(out);
  }
  spin_ = true;
  ++layout_version_;
  for (AlignedBuffer& b : back_) b.reset(0);
}

void ParticleStore::allocate(Attr a) {
  if (has(a)) return;
  if (static_cast<int>(a) >= attr_count()) throw std::invalid_argument("ParticleStore: attribute id not registered");
  allocated_.insert(a);
  column(a).reset(column_bytes(a, stride_));
}

void ParticleStore::allocate(AttrSet attrs) {
  for (Attr a : attrs) allocate(a);
}

void ParticleStore::grow_to(std::size_t capacity) {
  const std::size_t new_stride = round_stride(capacity);
  if (new_stride <= stride_) return;
  for (Attr a : allocated_) {
    const AttrInfo& info = attr_info(a);
    const std::size_t elem = static_cast<std::size_t>(info.bytes_per_component());
    AlignedBuffer out(column_bytes(a, new_stride));
    for (int c = 0; c < rows(a); ++c)
      if (size_ > 0)
        std::memcpy(out.data() + c * new_stride * elem, column(a).data() + c * stride_ * elem, size_ * elem);
    column(a) = std::move(out);
  }
  stride_ = new_stride;
  ++layout_version_;
  for (AlignedBuffer& b : scratch_) b.reset(0);  // sized for the old stride
  for (AlignedBuffer& b : back_) b.reset(0);     // contents are never state: reallocated on use
}

void ParticleStore::reserve(std::size_t count) { grow_to(count); }

std::size_t ParticleStore::add(std::size_t count) {
  const std::size_t first = size_;
  if (size_ + count > stride_) grow_to(std::max(size_ + count, 2 * stride_));
  auto* id = reinterpret_cast<std::uint64_t*>(column(Attr::Id).data());
  const std::uint64_t base = next_id_;
  parallel_for(count, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) id[first + k] = base + k;
  });
  next_id_ += count;
  // Until a generator says otherwise, a particle is GADGET's collisionless
  // kind (every other attribute starts at zero).
  if (has(Attr::Type)) std::fill_n(flags(Attr::Type) + first, count, static_cast<std::uint8_t>(ParticleType::Halo));
  size_ += count;
  ++layout_version_;
  return first;
}

std::size_t ParticleStore::compact(std::span<const std::uint8_t> keep) {
  const std::size_t n = size_;
  // Destination of each kept particle: per-block counts, scanned, so the
  // order (and the result) is the same for any thread count.
  const std::size_t blocks = (n + kReduceBlock - 1) / kReduceBlock;
  std::vector<std::size_t> offsets(blocks);
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      std::size_t c = 0;
      for (std::size_t i = b * kReduceBlock; i < std::min(n, (b + 1) * kReduceBlock); ++i) c += keep[i] != 0;
      offsets[b] = c;
    }
  });
  const std::size_t kept = exclusive_scan(offsets);
  if (kept == n) return 0;
  for (Attr a : allocated_) {
    rewrite_any(column(a), scratch_[scratch_class(a, rows(a))], a, rows(a), stride_, kept,
                [&](const auto* in, auto* out) {
                  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
                    for (std::size_t b = b0; b < b1; ++b) {
                      std::size_t d = offsets[b];
                      for (std::size_t i = b * kReduceBlock; i < std::min(n, (b + 1) * kReduceBlock); ++i)
                        if (keep[i]) out[d++] = in[i];
                    }
                  });
                });
  }
  size_ = kept;
  ++layout_version_;
  return n - kept;
}

void ParticleStore::permute(std::span<const std::uint32_t> perm) {
  const std::size_t n = size_;
  for (Attr a : allocated_) {
    rewrite_any(column(a), scratch_[scratch_class(a, rows(a))], a, rows(a), stride_, n, [&](const auto* in, auto* out) {
      parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) out[i] = in[perm[i]];
      });
    });
  }
  ++layout_version_;
}

std::size_t ParticleStore::find(std::uint64_t id) const {
  const std::uint64_t* p = ids();
  return static_cast<std::size_t>(std::find(p, p + size_, id) - p);
}

std::size_t ParticleStore::bytes_per_particle() const {
  std::size_t bytes = 0;
  for (Attr a : allocated_) bytes += static_cast<std::size_t>(rows(a) * attr_info(a).bytes_per_component());
  return bytes;
}

}  // namespace partix

namespace partix {

std::size_t ParticleStore::append(const ParticleArrays& a) {
  const std::size_t n = a.size();
  auto fail = [](const std::string& what) { throw std::invalid_argument("ParticleStore::append: " + what); };
  auto check = [&](std::span<const double> s, const char* name, bool optional) {
    if (s.empty() && optional) return;
    if (s.size() != n)
      fail(std::string(name) + " has " + std::to_string(s.size()) + " values, x has " + std::to_string(n));
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(s[i])) fail(std::string(name) + "[" + std::to_string(i) + "] is not finite");
  };
  check(a.y, "y", false), check(a.z, "z", false), check(a.x, "x", false);
  check(a.vx, "vx", true), check(a.vy, "vy", true), check(a.vz, "vz", true);
  check(a.mass, "mass", true), check(a.radius, "radius", true);
  if (!a.pinned.empty() && a.pinned.size() != n) fail("pinned has " + std::to_string(a.pinned.size()) + " values");
  auto need = [&](bool given, Attr at) {
    if (given && !has(at))
      fail("the store has no '" + std::string(attr_info(at).name) + "' attribute (allocate it first)");
  };
  need(!a.mass.empty(), Attr::Mass), need(!a.radius.empty(), Attr::Radius), need(!a.pinned.empty(), Attr::Pinned);
  for (const auto& [at, s] : a.scalars) {
    need(true, at);
    if (attr_info(at).components != 1 || attr_info(at).type != AttrType::F64)
      fail("'" + std::string(attr_info(at).name) + "' is not a 1-component f64 attribute");
    check(s, std::string(attr_info(at).name).c_str(), false);
  }
  for (std::size_t i = 0; i < a.mass.size(); ++i)
    if (!(a.mass[i] >= 0.0)) fail("mass[" + std::to_string(i) + "] is negative");
  const std::size_t first = add(n);
  auto copy = [&](std::span<const double> s, double* dst) {
    if (!s.empty()) std::copy(s.begin(), s.end(), dst + first);
  };
  copy(a.x, component(Attr::Position, 0)), copy(a.y, component(Attr::Position, 1));
  copy(a.z, component(Attr::Position, 2));
  copy(a.vx, component(Attr::Velocity, 0)), copy(a.vy, component(Attr::Velocity, 1));
  copy(a.vz, component(Attr::Velocity, 2));
  if (has(Attr::Mass)) {
    if (a.mass.empty())
      std::fill_n(scalar(Attr::Mass) + first, n, uniform_mass_);
    else
      copy(a.mass, scalar(Attr::Mass));
  }
  copy(a.radius, has(Attr::Radius) ? scalar(Attr::Radius) : nullptr);
  if (!a.pinned.empty()) std::copy(a.pinned.begin(), a.pinned.end(), flags(Attr::Pinned) + first);
  for (const auto& [at, s] : a.scalars) copy(s, scalar(at));
  return first;
}

void ParticleStore::rewind_ids(std::uint64_t next) {
  const std::uint64_t* p = ids();
  for (std::size_t i = 0; i < size_; ++i)
    if (p[i] >= next) throw std::invalid_argument("ParticleStore::rewind_ids: a particle still holds a taken-back id");
  next_id_ = std::min(next_id_, next);
}

void ParticleStore::restore_ids(std::uint64_t next) {
  const std::uint64_t* p = ids();
  for (std::size_t i = 0; i < size_; ++i)
    if (p[i] >= next) throw std::invalid_argument("ParticleStore::restore_ids: an id at or above the next id");
  next_id_ = next;
  ++layout_version_;
}

double* ParticleStore::back(Attr a) {
  const int k = back_slot(a);
  // A block a host still views (the one a committed step swapped out) is
  // not written again: its bytes stay as the view last saw them.
  if (back_[k].bytes() != column(a).bytes() || back_[k].shared()) back_[k].reset(column(a).bytes());
  return reinterpret_cast<double*>(back_[k].data());
}

void ParticleStore::swap_back(Attr a) {
  const int k = back_slot(a);
  if (back_[k].bytes() != column(a).bytes())
    throw std::logic_error("ParticleStore::swap_back: no back buffer of the current size");
  swap(column(a), back_[k]);
  ++layout_version_;
}

void ParticleStore::check_view(Attr a, std::size_t element_bytes, bool floating) const {
  if (!has(a))
    throw std::invalid_argument("ParticleStore::view: the store has no '" + std::string(attr_info(a).name) +
                                "' attribute");
  const AttrInfo& info = attr_info(a);
  const bool ok =
      static_cast<std::size_t>(info.bytes_per_component()) == element_bytes && (info.type == AttrType::F64) == floating;
  if (!ok) throw std::invalid_argument("ParticleStore::view: wrong element type for '" + std::string(info.name) + "'");
}

int ParticleStore::back_slot(Attr a) {
  if (a == Attr::Position) return 0;
  if (a == Attr::Velocity) return 1;
  throw std::invalid_argument("ParticleStore: only position and velocity have back buffers");
}

}  // namespace partix
