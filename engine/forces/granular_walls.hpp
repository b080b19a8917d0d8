#pragma once
// The walls of the granular kernel as surfaces a sphere touches: each gives
// the overlap and the unit normal pointing from the wall to the sphere's
// centre, at time t (walls move at constant velocity from their given
// place). A box container is its faces; the other walls are one surface.
#include <cmath>
#include <cstddef>
#include <vector>

#include "partix/forces/granular.hpp"

namespace partix::detail {

struct Surface {
  enum class Kind : unsigned char { HalfSpace, Face, BoxOutside, SphereIn, SphereOut, CylinderIn, CylinderOut };
  Kind kind = Kind::HalfSpace;
  std::size_t wall = 0;  // index into GranularDesc::walls
  Vec3 point{};          // plane point, face point, centre, cylinder base
  Vec3 normal{};         // plane / face normal (towards the grains), cylinder axis
  Vec3 lo{}, hi{};       // face extent (the face's own axis unused) / obstacle box
  int axis = 0;          // face: the axis of its normal
  double radius = 0.0, height = 0.0;
  Vec3 velocity{};
};

struct SurfaceHit {
  double n[3];
  double delta;
  double rstar = 0.0;  // effective radius of the contact (0: the sphere's own, a flat wall)
};

inline bool touch(const Surface& f, const double* x, double r, double t, SurfaceHit& hit) {
  const double p[3] = {f.point.x + f.velocity.x * t, f.point.y + f.velocity.y * t, f.point.z + f.velocity.z * t};
  const double w[3] = {x[0] - p[0], x[1] - p[1], x[2] - p[2]};
  switch (f.kind) {
    case Surface::Kind::HalfSpace: {
      const double s = w[0] * f.normal.x + w[1] * f.normal.y + w[2] * f.normal.z;
      if (!(s < r)) return false;
      hit = {{f.normal.x, f.normal.y, f.normal.z}, r - s, 0.0};
      return true;
    }
    case Surface::Kind::Face: {
      // A container face is a thin wall over its extent, touched from
      // either side: a grain that left the box is held outside, not pulled
      // back through.
      const double s = w[f.axis] * f.normal[f.axis];
      if (!(std::abs(s) < r)) return false;
      for (int c = 0; c < 3; ++c) {
        if (c == f.axis) continue;
        const double lo = f.lo[c] + f.velocity[c] * t, hi = f.hi[c] + f.velocity[c] * t;
        if (x[c] < lo || x[c] > hi) return false;
      }
      hit = {{0.0, 0.0, 0.0}, r - std::abs(s)};
      hit.n[f.axis] = s >= 0.0 ? f.normal[f.axis] : -f.normal[f.axis];
      return true;
    }
    case Surface::Kind::BoxOutside: {
      double q[3], d[3];
      for (int c = 0; c < 3; ++c) {
        const double lo = f.lo[c] + f.velocity[c] * t, hi = f.hi[c] + f.velocity[c] * t;
        q[c] = std::min(std::max(x[c], lo), hi);
        d[c] = x[c] - q[c];
      }
      const double dist = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (!(dist < r) || dist == 0.0) return false;  // a centre inside the obstacle: tunnelled, dt far too large
      hit = {{d[0] / dist, d[1] / dist, d[2] / dist}, r - dist, 0.0};
      return true;
    }
    case Surface::Kind::SphereIn:
    case Surface::Kind::SphereOut: {
      const double dist = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
      if (dist == 0.0) return false;
      // A thin shell, touched from either side; the effective radius is the
      // concave r R / (R - r) inside, the convex r R / (R + r) outside.
      const double s = dist - f.radius;
      if (!(std::abs(s) < r)) return false;
      const double sign = s >= 0.0 ? 1.0 : -1.0;
      hit = {{sign * w[0] / dist, sign * w[1] / dist, sign * w[2] / dist},
             r - std::abs(s),
             s >= 0.0 ? r * f.radius / (f.radius + r) : (f.radius > r ? r * f.radius / (f.radius - r) : r)};
      return true;
    }
    case Surface::Kind::CylinderIn:
    case Surface::Kind::CylinderOut: {
      const double along = w[0] * f.normal.x + w[1] * f.normal.y + w[2] * f.normal.z;
      if (along < 0.0 || along > f.height) return false;  // open ends
      const double rho[3] = {w[0] - along * f.normal.x, w[1] - along * f.normal.y, w[2] - along * f.normal.z};
      const double dist = std::sqrt(rho[0] * rho[0] + rho[1] * rho[1] + rho[2] * rho[2]);
      if (dist == 0.0) return false;
      // As the spherical shell; the effective radius takes the curvature
      // across the axis (the geometric mean of the two principal curvatures
      // would be the exact Hertz ellipse: this is the common approximation).
      const double s = dist - f.radius;
      if (!(std::abs(s) < r)) return false;
      const double sign = s >= 0.0 ? 1.0 : -1.0;
      hit = {{sign * rho[0] / dist, sign * rho[1] / dist, sign * rho[2] / dist},
             r - std::abs(s),
             s >= 0.0 ? r * f.radius / (f.radius + r) : (f.radius > r ? r * f.radius / (f.radius - r) : r)};
      return true;
    }
  }
  return false;
}

inline std::vector<Surface> surfaces_of(const std::vector<GranularWall>& walls) {
  std::vector<Surface> out;
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const GranularWall& g = walls[k];
    Surface f;
    f.wall = k;
    f.velocity = g.velocity;
    switch (g.kind) {
      case GranularWall::Kind::Plane: {
        const double len = std::sqrt(g.normal.x * g.normal.x + g.normal.y * g.normal.y + g.normal.z * g.normal.z);
        f.kind = Surface::Kind::HalfSpace;
        f.point = g.point;
        f.normal = {g.normal.x / len, g.normal.y / len, g.normal.z / len};
        out.push_back(f);
        break;
      }
      case GranularWall::Kind::Box:
        if (!g.inside) {
          f.kind = Surface::Kind::BoxOutside;
          f.lo = g.min;
          f.hi = g.max;
          out.push_back(f);
          break;
        }
        for (int axis = 0; axis < 3; ++axis)
          for (int side = 0; side < 2; ++side) {
            if (axis == 2 && side == 1 && g.open_top) continue;
            Surface face = f;
            face.kind = Surface::Kind::Face;
            face.axis = axis;
            face.lo = g.min;
            face.hi = g.max;
            face.point = side == 0 ? g.min : g.max;
            const double sign = side == 0 ? 1.0 : -1.0;
            face.normal = {axis == 0 ? sign : 0.0, axis == 1 ? sign : 0.0, axis == 2 ? sign : 0.0};
            out.push_back(face);
          }
        break;
      case GranularWall::Kind::Sphere:
        f.kind = g.inside ? Surface::Kind::SphereIn : Surface::Kind::SphereOut;
        f.point = g.point;
        f.radius = g.radius;
        out.push_back(f);
        break;
      case GranularWall::Kind::Cylinder: {
        const double len = std::sqrt(g.normal.x * g.normal.x + g.normal.y * g.normal.y + g.normal.z * g.normal.z);
        f.kind = g.inside ? Surface::Kind::CylinderIn : Surface::Kind::CylinderOut;
        f.point = g.point;
        f.normal = {g.normal.x / len, g.normal.y / len, g.normal.z / len};
        f.radius = g.radius;
        f.height = g.height;
        out.push_back(f);
        break;
      }
    }
  }
  return out;
}

// Area a wall's pressure is measured over (0: unbounded, a plane).
inline double wall_area(const GranularWall& g) {
  constexpr double kPi = 3.14159265358979323846;
  switch (g.kind) {
    case GranularWall::Kind::Plane:
      return 0.0;
    case GranularWall::Kind::Box: {
      const Vec3 e{g.max.x - g.min.x, g.max.y - g.min.y, g.max.z - g.min.z};
      return 2.0 * (e.x * e.y + e.y * e.z + e.x * e.z) - (g.open_top ? e.x * e.y : 0.0);
    }
    case GranularWall::Kind::Sphere:
      return 4.0 * kPi * g.radius * g.radius;
    case GranularWall::Kind::Cylinder:
      return 2.0 * kPi * g.radius * g.height;
  }
  return 0.0;
}

}  // namespace partix::detail
