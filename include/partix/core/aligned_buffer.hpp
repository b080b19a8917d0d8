#pragma once
/// \file
/// Cache-line aligned, zero-initialised storage for one SoA column. Alignment
/// to 64 bytes lets AVX-512 loads start every component array on a line.
/// The allocation is shared: share() hands out an owner that keeps these
/// bytes alive after the store drops them (a Python view of a column must
/// never point into freed memory, whatever the store does next).
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <utility>

namespace partix {

inline constexpr std::size_t kAlignment = 64;

class AlignedBuffer {
 public:
  AlignedBuffer() = default;
  explicit AlignedBuffer(std::size_t bytes) { reset(bytes); }
  AlignedBuffer(const AlignedBuffer&) = delete;
  AlignedBuffer& operator=(const AlignedBuffer&) = delete;
  AlignedBuffer(AlignedBuffer&& o) noexcept : data_(std::move(o.data_)), bytes_(std::exchange(o.bytes_, 0)) {}
  AlignedBuffer& operator=(AlignedBuffer&& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(bytes_, o.bytes_);
    return *this;
  }
  ~AlignedBuffer() = default;

  /// Drops the old contents and gives `bytes` zeroed bytes.
  void reset(std::size_t bytes) {
    data_.reset();
    bytes_ = bytes;
    if (bytes == 0) return;
    const std::size_t rounded = (bytes + kAlignment - 1) / kAlignment * kAlignment;
    auto* p = static_cast<std::byte*>(std::aligned_alloc(kAlignment, rounded));
    if (!p) throw std::bad_alloc();
    std::memset(p, 0, rounded);
    data_ = std::shared_ptr<std::byte>(p, Free{});  // frees p itself if the control block fails
  }

  std::byte* data() { return data_.get(); }
  const std::byte* data() const { return data_.get(); }
  std::size_t bytes() const { return bytes_; }
  /// An owner of the current bytes: they stay allocated while it lives,
  /// even after reset(), a swap or the buffer's end (null when empty).
  std::shared_ptr<const void> share() const { return data_; }
  /// Someone else holds these bytes (a host's view of a block that the
  /// store no longer uses): the store writes fresh ones instead of reusing
  /// them, so a stale view keeps the values it had.
  bool shared() const { return data_.use_count() > 1; }
  friend void swap(AlignedBuffer& a, AlignedBuffer& b) noexcept {
    std::swap(a.data_, b.data_);
    std::swap(a.bytes_, b.bytes_);
  }

 private:
  struct Free {
    void operator()(std::byte* p) const { std::free(p); }
  };
  std::shared_ptr<std::byte> data_{};
  std::size_t bytes_ = 0;
};

}  // namespace partix
