#pragma once
// The few collectives the distributed engine uses, over plain-data
// vectors. Counts travel in elements of a contiguous MPI type of the
// element's size, so a rank's message may pass 2 GiB; a count past 2^31
// elements is refused on every rank at once (no rank leaves a collective
// the others entered). Every reduction that feeds the state is exact or
// summed in rank order, so a run on P ranks gives the same bits each time.
#include <mpi.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace partix::mpi {

inline void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw std::runtime_error(std::string("MPI ") + what + ": " + std::string(text, static_cast<std::size_t>(len)));
}

// Sent as raw bytes. The structs sent assert their size is the sum of
// their members' (no padding, whose bytes would be uninitialised).
template <class T>
inline constexpr bool kSendable = std::is_trivially_copyable_v<T>;

class Comm {
 public:
  explicit Comm(MPI_Comm c) : c_(c) {
    check(MPI_Comm_rank(c_, &rank_), "Comm_rank");
    check(MPI_Comm_size(c_, &size_), "Comm_size");
  }
  MPI_Comm get() const { return c_; }
  int rank() const { return rank_; }
  int size() const { return size_; }

  /// One value from every rank, in rank order.
  template <class T>
  std::vector<T> allgather(const T& v) const {
    static_assert(kSendable<T>);
    std::vector<T> out(static_cast<std::size_t>(size_));
    check(MPI_Allgather(&v, sizeof(T), MPI_BYTE, out.data(), sizeof(T), MPI_BYTE, c_), "Allgather");
    return out;
  }

  /// Root's value on every rank.
  template <class T>
  T broadcast(T v, int root) const {
    static_assert(kSendable<T>);
    check(MPI_Bcast(&v, sizeof(T), MPI_BYTE, root, c_), "Bcast");
    return v;
  }

  /// Every rank's vector, in rank order.
  template <class T>
  std::vector<std::vector<T>> allgatherv(const std::vector<T>& v) const {
    static_assert(kSendable<T>);
    const std::vector<std::uint64_t> counts = allgather<std::uint64_t>(v.size());
    std::uint64_t total = 0;
    for (const std::uint64_t c : counts) total += c;
    refuse_past_int(total);
    std::vector<int> c(counts.size()), displ(counts.size());
    for (std::size_t r = 0, at = 0; r < counts.size(); at += counts[r], ++r)
      c[r] = static_cast<int>(counts[r]), displ[r] = static_cast<int>(at);
    std::vector<T> all(total);
    Type t(sizeof(T));
    check(MPI_Allgatherv(v.data(), c[static_cast<std::size_t>(rank_)], t.get(), all.data(), c.data(), displ.data(),
                         t.get(), c_),
          "Allgatherv");
    return split(all, c, displ);
  }

  /// Every rank's vector at root (in rank order; empty elsewhere).
  template <class T>
  std::vector<std::vector<T>> gatherv(const std::vector<T>& v, int root) const {
    static_assert(kSendable<T>);
    const std::vector<std::uint64_t> counts = allgather<std::uint64_t>(v.size());
    std::uint64_t total = 0;
    for (const std::uint64_t c : counts) total += c;
    refuse_past_int(total);
    std::vector<int> c(counts.size()), displ(counts.size());
    for (std::size_t r = 0, at = 0; r < counts.size(); at += counts[r], ++r)
      c[r] = static_cast<int>(counts[r]), displ[r] = static_cast<int>(at);
    std::vector<T> all(rank_ == root ? total : 0);
    Type t(sizeof(T));
    check(MPI_Gatherv(v.data(), c[static_cast<std::size_t>(rank_)], t.get(), all.data(), c.data(), displ.data(),
                      t.get(), root, c_),
          "Gatherv");
    if (rank_ != root) return {};
    return split(all, c, displ);
  }

  /// out[r] goes to rank r; returns what every rank sent this one, in rank order.
  template <class T>
  std::vector<std::vector<T>> alltoallv(const std::vector<std::vector<T>>& out) const {
    static_assert(kSendable<T>);
    std::vector<std::vector<std::byte>> bytes(out.size());
    for (std::size_t r = 0; r < out.size(); ++r) {
      bytes[r].resize(out[r].size() * sizeof(T));
      if (!out[r].empty()) std::memcpy(bytes[r].data(), out[r].data(), bytes[r].size());
    }
    const std::vector<std::vector<std::byte>> got = alltoallv_rows(bytes, sizeof(T));
    std::vector<std::vector<T>> in(got.size());
    for (std::size_t r = 0; r < got.size(); ++r) {
      in[r].resize(got[r].size() / sizeof(T));
      if (!in[r].empty()) std::memcpy(in[r].data(), got[r].data(), got[r].size());
    }
    return in;
  }

  /// The same for rows of row_bytes bytes each (out[r].size() a multiple).
  std::vector<std::vector<std::byte>> alltoallv_rows(const std::vector<std::vector<std::byte>>& out,
                                                     std::size_t row_bytes) const {
    const auto p = static_cast<std::size_t>(size_);
    std::vector<std::uint64_t> sc64(p), rc64(p);
    std::uint64_t send_total = 0;
    for (std::size_t r = 0; r < p; ++r) sc64[r] = out[r].size() / row_bytes, send_total += sc64[r];
    check(MPI_Alltoall(sc64.data(), 1, MPI_UINT64_T, rc64.data(), 1, MPI_UINT64_T, c_), "Alltoall");
    std::uint64_t recv_total = 0;
    for (const std::uint64_t c : rc64) recv_total += c;
    // Each rank knows only its own totals: the refusal is agreed first.
    if (any(std::max(send_total, recv_total) > static_cast<std::uint64_t>(std::numeric_limits<int>::max())))
      throw std::length_error("MPI: more than 2^31 rows in one exchange");
    std::vector<int> sc(p), sd(p), rc(p), rd(p);
    std::vector<std::byte> send(send_total * row_bytes);
    for (std::size_t r = 0, at = 0; r < p; at += sc64[r], ++r) {
      sc[r] = static_cast<int>(sc64[r]), sd[r] = static_cast<int>(at);
      if (!out[r].empty()) std::memcpy(send.data() + at * row_bytes, out[r].data(), sc64[r] * row_bytes);
    }
    for (std::size_t r = 0, at = 0; r < p; at += rc64[r], ++r)
      rc[r] = static_cast<int>(rc64[r]), rd[r] = static_cast<int>(at);
    std::vector<std::byte> recv(recv_total * row_bytes);
    Type t(row_bytes);
    check(MPI_Alltoallv(send.data(), sc.data(), sd.data(), t.get(), recv.data(), rc.data(), rd.data(), t.get(), c_),
          "Alltoallv");
    std::vector<std::vector<std::byte>> in(p);
    for (std::size_t r = 0; r < p; ++r)
      in[r].assign(recv.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(rd[r]) * row_bytes),
                   recv.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(rd[r] + rc[r]) * row_bytes));
    return in;
  }

  /// Exact sums (integers: any order gives the same result).
  std::vector<std::uint64_t> sum(const std::vector<std::uint64_t>& v) const {
    std::vector<std::uint64_t> out(v.size());
    check(MPI_Allreduce(v.data(), out.data(), static_cast<int>(v.size()), MPI_UINT64_T, MPI_SUM, c_), "Allreduce");
    return out;
  }
  std::uint64_t sum(std::uint64_t v) const { return sum(std::vector<std::uint64_t>{v})[0]; }
  bool any(bool v) const { return sum(v ? 1u : 0u) > 0; }
  /// Exact (min and max round nothing).
  void min_max(double* lo, double* hi, int n) const {
    check(MPI_Allreduce(MPI_IN_PLACE, lo, n, MPI_DOUBLE, MPI_MIN, c_), "Allreduce");
    check(MPI_Allreduce(MPI_IN_PLACE, hi, n, MPI_DOUBLE, MPI_MAX, c_), "Allreduce");
  }

 private:
  // A contiguous run of bytes as one element, freed with the scope.
  class Type {
   public:
    explicit Type(std::size_t bytes) {
      check(MPI_Type_contiguous(static_cast<int>(bytes), MPI_BYTE, &t_), "Type_contiguous");
      check(MPI_Type_commit(&t_), "Type_commit");
    }
    ~Type() { MPI_Type_free(&t_); }
    Type(const Type&) = delete;
    Type& operator=(const Type&) = delete;
    MPI_Datatype get() const { return t_; }

   private:
    MPI_Datatype t_;
  };
  // Counts every rank computed alike (totals of all ranks' counts), so
  // the refusal is the same everywhere.
  static void refuse_past_int(std::uint64_t n) {
    if (n > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
      throw std::length_error("MPI: more than 2^31 elements in one exchange");
  }
  template <class T>
  static std::vector<std::vector<T>> split(const std::vector<T>& all, const std::vector<int>& c,
                                           const std::vector<int>& displ) {
    std::vector<std::vector<T>> out(c.size());
    for (std::size_t r = 0; r < c.size(); ++r) out[r].assign(all.begin() + displ[r], all.begin() + displ[r] + c[r]);
    return out;
  }
  MPI_Comm c_;
  int rank_ = 0, size_ = 1;
};

}  // namespace partix::mpi
