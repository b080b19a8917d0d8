#include "domains.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "../spatial/morton.hpp"
#include "partix/core/parallel.hpp"

namespace partix::mpi {

Balance balance(const Comm& comm, const ParticleStore& s, std::span<const double> weights) {
  const std::size_t n = s.size(), st = s.stride();
  const double* x = s.vec(Attr::Position);
  double lo[3], hi[3];
  for (int d = 0; d < 3; ++d) lo[d] = std::numeric_limits<double>::infinity(), hi[d] = -lo[d];
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], x[d * st + i]), hi[d] = std::max(hi[d], x[d * st + i]);
  comm.min_max(lo, hi, 3);
  double side = 0.0;
  for (int d = 0; d < 3; ++d) side = std::max(side, hi[d] - lo[d]);
  const double scale = side > 0.0 ? static_cast<double>(detail::kMortonCells) * (1.0 - 1e-12) / side : 0.0;
  // (key, weight) of each particle, sorted by key.
  struct Keyed {
    std::uint64_t key;
    std::uint64_t w;
    std::uint32_t i;
  };
  std::vector<Keyed> k(n);
  const double top = static_cast<double>(detail::kMortonCells - 1);
  parallel_for(n, 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      std::uint64_t c[3];
      for (int d = 0; d < 3; ++d) c[d] = static_cast<std::uint64_t>(std::min((x[d * st + i] - lo[d]) * scale, top));
      const double w = i < weights.size() ? weights[i] : 1.0;
      k[i] = {detail::morton_key(c[0], c[1], c[2]), static_cast<std::uint64_t>(std::max(1.0, std::round(w))),
              static_cast<std::uint32_t>(i)};
    }
  });
  std::sort(k.begin(), k.end(), [](const Keyed& a, const Keyed& b) { return a.key < b.key; });
  std::vector<std::uint64_t> prefix(n + 1, 0);  // weight of the first j keys
  for (std::size_t j = 0; j < n; ++j) prefix[j + 1] = prefix[j] + k[j].w;
  const std::uint64_t total = comm.sum(prefix[n]);
  const auto p = static_cast<std::size_t>(comm.size());
  // Splitter r (1..P-1): the smallest key K with weight(keys < K) >= total r / P,
  // by bisection on the key, one exact all-reduce a round.
  auto below = [&](std::uint64_t key) {
    const auto it =
        std::lower_bound(k.begin(), k.end(), key, [](const Keyed& a, std::uint64_t v) { return a.key < v; });
    return prefix[static_cast<std::size_t>(it - k.begin())];
  };
  std::vector<std::uint64_t> lo_k(p - 1, 0), hi_k(p - 1, std::uint64_t{1} << 63);
  std::vector<std::uint64_t> goal(p - 1);
  for (std::size_t r = 1; r < p; ++r)
    goal[r - 1] = total / p * r + total % p * r / p;  // floor(total r / P) without overflow
  for (int round = 0; round < 64 && p > 1; ++round) {
    std::vector<std::uint64_t> mid(p - 1), w(p - 1);
    bool open = false;
    for (std::size_t r = 0; r + 1 < p; ++r) {
      mid[r] = lo_k[r] + (hi_k[r] - lo_k[r]) / 2;
      w[r] = below(mid[r]);
      open = open || lo_k[r] < hi_k[r];
    }
    if (!open) break;
    const std::vector<std::uint64_t> sum = comm.sum(w);
    for (std::size_t r = 0; r + 1 < p; ++r) {
      if (lo_k[r] >= hi_k[r]) continue;
      if (sum[r] >= goal[r])
        hi_k[r] = mid[r];
      else
        lo_k[r] = mid[r] + 1;
    }
  }
  // Rank of key K: the number of splitters <= K.
  Balance out;
  out.dest.resize(n);
  for (const Keyed& e : k)
    out.dest[e.i] = static_cast<int>(std::upper_bound(hi_k.begin(), hi_k.end(), e.key) - hi_k.begin());
  for (int d = 0; d < 3; ++d) out.cube.lo[d] = lo[d];
  out.cube.side = side;
  return out;
}

namespace {

// One particle's row of every allocated attribute, packed in attribute order.
struct Layout {
  struct Column {
    Attr a;
    int rows;
    int bytes;  // per element
  };
  std::vector<Column> columns;
  std::size_t row_bytes = 0;
  explicit Layout(const ParticleStore& s) {
    for (Attr a : s.attributes()) {
      const Column c{a, s.rows(a), attr_info(a).bytes_per_component()};
      columns.push_back(c);
      row_bytes += static_cast<std::size_t>(c.rows * c.bytes);
    }
  }
};

std::byte* column_bytes(ParticleStore& s, Attr a) { return reinterpret_cast<std::byte*>(s.vec(a)); }

}  // namespace

Migration migrate(const Comm& comm, ParticleStore& s, std::span<const int> dest, std::uint64_t next_id) {
  const Layout layout(s);
  const auto p = static_cast<std::size_t>(comm.size()), me = static_cast<std::size_t>(comm.rank());
  const std::size_t n = s.size(), st = s.stride();
  std::vector<std::vector<std::byte>> out(p);
  std::vector<std::uint8_t> keep(n, 1);
  Migration m;
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<std::size_t>(dest[i]);
    if (r == me) continue;
    keep[i] = 0;
    ++m.moved;
    std::vector<std::byte>& buf = out[r];
    for (const Layout::Column& c : layout.columns) {
      const std::byte* col = column_bytes(s, c.a);
      for (int row = 0; row < c.rows; ++row) {
        const std::byte* src = col + (static_cast<std::size_t>(row) * st + i) * static_cast<std::size_t>(c.bytes);
        buf.insert(buf.end(), src, src + c.bytes);
      }
    }
  }
  for (const auto& b : out) m.bytes += static_cast<double>(b.size());
  const std::vector<std::vector<std::byte>> in = comm.alltoallv_rows(out, layout.row_bytes);
  if (m.moved > 0) s.compact(keep);
  std::size_t arriving = 0;
  for (const auto& b : in) arriving += b.size() / layout.row_bytes;
  if (arriving > 0) {
    const std::size_t first = s.add(arriving);
    const std::size_t stride = s.stride();  // add() may have grown it
    std::size_t j = first;
    for (const auto& b : in) {
      for (std::size_t off = 0; off < b.size(); ++j) {
        for (const Layout::Column& c : layout.columns) {
          std::byte* col = column_bytes(s, c.a);
          for (int row = 0; row < c.rows; ++row) {
            std::memcpy(col + (static_cast<std::size_t>(row) * stride + j) * static_cast<std::size_t>(c.bytes),
                        b.data() + off, static_cast<std::size_t>(c.bytes));
            off += static_cast<std::size_t>(c.bytes);
          }
        }
      }
    }
  }
  s.restore_ids(next_id);
  return m;
}

}  // namespace partix::mpi
