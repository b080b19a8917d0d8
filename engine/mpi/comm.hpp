#pragma once
// The few collectives the distributed engine uses, over plain-data
// vectors. Counts travel in elements of a contiguous MPI type of sizeof(T)
// bytes, so a rank's message may pass 2 GiB. Every reduction that feeds
// the state is exact or summed in rank order, so a run on P ranks gives
// the same bits each time.
#include <mpi.h>

#include <cstdint>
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
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<T> out(static_cast<std::size_t>(size_));
    check(MPI_Allgather(&v, sizeof(T), MPI_BYTE, out.data(), sizeof(T), MPI_BYTE, c_), "Allgather");
    return out;
  }

  /// Every rank's vector, in rank order.
  template <class T>
  std::vector<std::vector<T>> allgatherv(const std::vector<T>& v) const {
    const std::vector<std::uint64_t> counts = allgather<std::uint64_t>(v.size());
    std::vector<int> c(counts.size()), displ(counts.size());
    std::uint64_t total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
      c[r] = to_int(counts[r]);
      displ[r] = to_int(total);
      total += counts[r];
    }
    std::vector<T> all(total);
    Type t(sizeof(T));
    check(MPI_Allgatherv(v.data(), to_int(v.size()), t.get(), all.data(), c.data(), displ.data(), t.get(), c_),
          "Allgatherv");
    std::vector<std::vector<T>> out(counts.size());
    for (std::size_t r = 0; r < counts.size(); ++r)
      out[r].assign(all.begin() + displ[r], all.begin() + displ[r] + c[r]);
    return out;
  }

  /// Every rank's vector at root (in rank order; empty elsewhere).
  template <class T>
  std::vector<std::vector<T>> gatherv(const std::vector<T>& v, int root) const {
    std::uint64_t mine = v.size();
    std::vector<std::uint64_t> counts(static_cast<std::size_t>(size_));
    check(MPI_Gather(&mine, 1, MPI_UINT64_T, counts.data(), 1, MPI_UINT64_T, root, c_), "Gather");
    std::vector<int> c(counts.size()), displ(counts.size());
    std::uint64_t total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
      c[r] = to_int(counts[r]);
      displ[r] = to_int(total);
      total += counts[r];
    }
    std::vector<T> all(rank_ == root ? total : 0);
    Type t(sizeof(T));
    check(MPI_Gatherv(v.data(), to_int(v.size()), t.get(), all.data(), c.data(), displ.data(), t.get(), root, c_),
          "Gatherv");
    std::vector<std::vector<T>> out(rank_ == root ? counts.size() : 0);
    for (std::size_t r = 0; r < out.size(); ++r) out[r].assign(all.begin() + displ[r], all.begin() + displ[r] + c[r]);
    return out;
  }

  /// out[r] goes to rank r; returns what every rank sent this one, in rank order.
  template <class T>
  std::vector<std::vector<T>> alltoallv(const std::vector<std::vector<T>>& out) const {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto p = static_cast<std::size_t>(size_);
    std::vector<int> sc(p), sd(p), rc(p), rd(p);
    std::vector<T> send;
    for (std::size_t r = 0; r < p; ++r) {
      sc[r] = to_int(out[r].size());
      sd[r] = to_int(send.size());
      send.insert(send.end(), out[r].begin(), out[r].end());
    }
    check(MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, c_), "Alltoall");
    std::uint64_t total = 0;
    for (std::size_t r = 0; r < p; ++r) rd[r] = to_int(total), total += static_cast<std::uint64_t>(rc[r]);
    std::vector<T> recv(total);
    Type t(sizeof(T));
    check(MPI_Alltoallv(send.data(), sc.data(), sd.data(), t.get(), recv.data(), rc.data(), rd.data(), t.get(), c_),
          "Alltoallv");
    std::vector<std::vector<T>> in(p);
    for (std::size_t r = 0; r < p; ++r) in[r].assign(recv.begin() + rd[r], recv.begin() + rd[r] + rc[r]);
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
  static int to_int(std::uint64_t n) {
    if (n > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
      throw std::length_error("MPI: more than 2^31 elements in one message");
    return static_cast<int>(n);
  }
  MPI_Comm c_;
  int rank_ = 0, size_ = 1;
};

}  // namespace partix::mpi
