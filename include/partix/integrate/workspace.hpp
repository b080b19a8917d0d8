#pragma once
/// \file
/// Scratch state vectors for multi-stage integrators, kept between steps and
/// resized when the particle count changes (the store-change hook).
#include <cstddef>
#include <vector>

#include "partix/core/aligned_buffer.hpp"

namespace partix {

class Workspace {
 public:
  /// Returns `count` zeroed-at-allocation buffers of len doubles each.
  double* get(int which, std::size_t len, int count) {
    if (len != len_ || static_cast<int>(bufs_.size()) < count) {
      bufs_.clear();
      for (int k = 0; k < count; ++k) bufs_.emplace_back(len * sizeof(double));
      len_ = len;
    }
    return reinterpret_cast<double*>(bufs_[static_cast<std::size_t>(which)].data());
  }

 private:
  std::vector<AlignedBuffer> bufs_;
  std::size_t len_ = 0;
};

}  // namespace partix
