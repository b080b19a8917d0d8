#include "partix/core/parallel.hpp"

namespace partix {

std::size_t exclusive_scan(std::vector<std::size_t>& counts) {
  // Block counts are few (n / kReduceBlock); a serial scan is cheaper than
  // any parallel one at these sizes.
  std::size_t total = 0;
  for (auto& c : counts) {
    const std::size_t v = c;
    c = total;
    total += v;
  }
  return total;
}

}  // namespace partix
