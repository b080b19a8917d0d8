#include "partix/spatial/kdtree.hpp"

#include <stdexcept>
#include <string>

namespace partix {

void KdTree::build(const PointsView& p, const PeriodicBox& box, double slack, std::size_t leaf_size) {
  for (int c = 0; c < 3; ++c) {
    if (!box.wrap[c]) continue;
    // The image shifts assume |x_j - x_i| < L on wrapped axes.
    for (std::size_t i = 0; i < p.n; ++i)
      if (!(p(i, c) >= box.lo[c] && p(i, c) <= box.hi[c]))
        throw std::invalid_argument("k-d tree: particle " + std::to_string(i) + " lies outside the periodic box");
  }
  cloud_.p = p;
  box_ = box;
  slack_ = slack;
  index_.reset();  // before the new one: nanoflann frees its pool on destruction
  index_ = std::make_unique<KdIndex>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size));
}

int KdTree::image_shifts(const double q[3], double reach, double out[27][3]) const {
  double opts[3][3];
  int nopt[3];
  for (int c = 0; c < 3; ++c) {
    opts[c][0] = 0.0;
    nopt[c] = 1;
    if (!box_.wrap[c]) continue;
    const double len = box_.length(c), margin = reach * (1.0 + 1e-12);
    // Near the low face, the points near the high face are one length
    // below: search from q + L (and symmetrically).
    if (q[c] - box_.lo[c] <= margin) opts[c][nopt[c]++] = len;
    if (box_.hi[c] - q[c] <= margin) opts[c][nopt[c]++] = -len;
  }
  int m = 0;
  for (int a = 0; a < nopt[0]; ++a)
    for (int b = 0; b < nopt[1]; ++b)
      for (int d = 0; d < nopt[2]; ++d) {
        out[m][0] = opts[0][a];
        out[m][1] = opts[1][b];
        out[m][2] = opts[2][d];
        ++m;
      }
  return m;
}

}  // namespace partix
