#include "partix/forces/social_force.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>

#include "partix/core/parallel.hpp"
#include "partix/spatial/neighbors.hpp"

namespace partix {

Attr desired_speed_attribute() {
  static const Attr a = [] {
    if (auto found = find_attribute("desired_speed")) return *found;
    return register_attribute({.name = "desired_speed",
                               .components = 1,
                               .columns = {"desired_speed"},
                               .unit = "length/time",
                               .scene_values = true,
                               .positive = false});
  }();
  return a;
}

Attr exit_target_attribute() {
  static const Attr a = [] {
    if (auto found = find_attribute("exit_target")) return *found;
    return register_attribute(
        {.name = "exit_target", .components = 1, .type = AttrType::U8, .columns = {"exit_target"}});
  }();
  return a;
}

Attr desired_direction_attribute() {
  static const Attr a = [] {
    if (auto found = find_attribute("desired_direction")) return *found;
    return register_attribute({.name = "desired_direction", .components = 3, .columns = {"ex", "ey", "ez"}});
  }();
  return a;
}

SocialForce::SocialForce(const SocialForceDesc& d, double max_radius, const std::vector<double>& bounds,
                         const std::vector<int>& targets)
    : d_(d), max_radius_(max_radius) {
  if (!(max_radius_ > 0.0)) throw std::invalid_argument("social_force: agents need a radius > 0");
  if (!(d.relaxation_time > 0.0)) throw std::invalid_argument("social_force: relaxation_time must be > 0");
  if (!(d.range > 0.0) || !(d.wall_range > 0.0)) throw std::invalid_argument("social_force: range must be > 0");
  // Bins of the walls' index: one query reaches an agent's radius plus the cutoff.
  walls_ = WallIndex(d_.plan.walls, std::max(max_radius_ + d_.cutoff, 0.5));
  std::vector<Segment> doors;
  for (const Exit& e : d_.plan.doors) doors.push_back(e.line);
  doors_ = WallIndex(doors, 1.0);
  std::vector<double> b = d_.plan.bounds();
  const bool planned = !d_.plan.walls.empty() || !d_.plan.exits.empty();
  if (bounds.size() == 4) {
    b = planned ? std::vector<double>{std::min(b[0], bounds[0]), std::min(b[1], bounds[1]), std::max(b[2], bounds[2]),
                                      std::max(b[3], bounds[3])}
                : bounds;
  }
  if (!d_.plan.exits.empty()) field_ = FloorField(walls_, d_.plan.exits, b, d_.field);
  exit_fields_.resize(d_.plan.exits.size());
  for (int k : targets) {
    if (k < 0 || static_cast<std::size_t>(k) >= d_.plan.exits.size())
      throw std::invalid_argument("social_force: a target names exit " + std::to_string(k) + " of " +
                                  std::to_string(d_.plan.exits.size()));
    if (exit_fields_[static_cast<std::size_t>(k)].empty())
      exit_fields_[static_cast<std::size_t>(k)] =
          FloorField(walls_, {d_.plan.exits[static_cast<std::size_t>(k)]}, b, d_.field);
  }
  if (d_.density_cell > 0.0 && (planned || bounds.size() == 4)) {
    const double c = d_.density_cell;
    map_x0_ = b[0] - c;
    map_y0_ = b[1] - c;
    const double nx = std::ceil((b[2] - b[0]) / c) + 2.0, ny = std::ceil((b[3] - b[1]) / c) + 2.0;
    if (!(nx * ny <= static_cast<double>(1 << 24)))
      throw std::invalid_argument("social_force: the density map would have " + std::to_string(nx * ny) +
                                  " cells; expected at most 2^24 (a larger density_cell)");
    map_nx_ = static_cast<std::int64_t>(nx);
    map_ny_ = static_cast<std::int64_t>(ny);
    const std::size_t cells = static_cast<std::size_t>(map_nx_ * map_ny_);
    map_sum_.assign(cells, 0.0);
    map_max_.assign(cells, 0.0);
    map_above_.assign(cells, 0.0);
  }
  if (d_.direction) {
    const double len = std::hypot(d_.direction->x, d_.direction->y);
    if (len > 0.0) {
      dir_x_ = d_.direction->x / len;
      dir_y_ = d_.direction->y / len;
    }
  }
}

KernelNeeds SocialForce::needs() const {
  KernelNeeds n;
  n.attributes = d_.attributes();
  n.spatial = Spatial::Grid;
  n.neighbors.radius = interaction_radius();
  n.neighbors.box = d_.periodic;
  return n;
}

std::string SocialForce::describe() const {
  char buf[512];
  const auto b = d_.plan.bounds();
  int len =
      std::snprintf(buf, sizeof buf,
                    "social_force: Helbing-Farkas-Vicsek (A %g N, B %g m, k %g kg/s^2, kappa %g kg/(m s), tau %g s, "
                    "anisotropy %g, cutoff %g m); plan %.4g x %.4g m, %zu wall segments, %zu exits, %zu doors",
                    d_.strength, d_.range, d_.body, d_.friction, d_.relaxation_time, d_.anisotropy, d_.cutoff,
                    b[2] - b[0], b[3] - b[1], d_.plan.walls.size(), d_.plan.exits.size(), d_.plan.doors.size());
  if (!field_.empty())
    std::snprintf(buf + len, sizeof buf - static_cast<std::size_t>(len),
                  "; floor field %lld x %lld cells of %g m (%.3g MB)", static_cast<long long>(field_.nx()),
                  static_cast<long long>(field_.ny()), field_.resolution(), static_cast<double>(field_.bytes()) / 1e6);
  return buf;
}

void SocialForce::walking_direction(double x, double y, double& ex, double& ey) const {
  if (!field_.empty()) {
    field_.direction(x, y, ex, ey);
    return;
  }
  ex = dir_x_;
  ey = dir_y_;
}

void SocialForce::agent_direction(const ParticleStore& store, std::size_t i, double x, double y, double& ex,
                                  double& ey) const {
  if (store.has(desired_direction_attribute())) {
    const double* e = store.vec(desired_direction_attribute());
    const std::size_t st = store.stride();
    if (e[i] != 0.0 || e[st + i] != 0.0) {
      ex = e[i];
      ey = e[st + i];
      return;
    }
  }
  if (store.has(exit_target_attribute())) {
    const std::uint8_t t = store.flags(exit_target_attribute())[i];
    if (t > 0 && t <= exit_fields_.size() && !exit_fields_[t - 1u].empty()) {
      exit_fields_[t - 1u].direction(x, y, ex, ey);
      return;
    }
  }
  walking_direction(x, y, ex, ey);
}

void SocialForce::accumulate(const ForceState& s, double* a) const { accumulate_part(s, a, true, true); }

void SocialForce::accumulate_part(const ForceState& s, double* a, bool agents, bool walls) const {
  const std::size_t n = s.n(), st = s.stride();
  if (n == 0) return;
  const ParticleStore& store = s.store;
  const double* x = s.x;
  const double* v = s.v;
  const double* radius = store.scalar(Attr::Radius);
  const double* mass = store.has(Attr::Mass) ? store.scalar(Attr::Mass) : nullptr;
  const double* speed = store.scalar(desired_speed_attribute());
  const std::uint8_t* pinned = store.has(Attr::Pinned) ? store.flags(Attr::Pinned) : nullptr;
  const double A = d_.strength, inv_B = 1.0 / d_.range, k = d_.body, kappa = d_.friction;
  const double Aw = d_.wall_strength, inv_Bw = 1.0 / d_.wall_range, lambda = d_.anisotropy;
  const double inv_tau = 1.0 / d_.relaxation_time, reach = interaction_radius(), cutoff = d_.cutoff;
  const double inv_step = d_.limit_friction && d_.step > 0.0 ? 1.0 / d_.step : INFINITY;
  const PointsView p = s.points();
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (pinned && pinned[i]) continue;
      const double xi = x[i], yi = x[st + i], vxi = v[i], vyi = v[st + i], ri = radius[i];
      const double mi = mass ? mass[i] : store.uniform_mass();
      double ex = 0.0, ey = 0.0;
      agent_direction(store, i, xi, yi, ex, ey);
      const double v0 = speed[i] > 0.0 ? speed[i] : d_.desired_speed;
      // Forces per unit mass from here on, divided once at the end.
      double fx = 0.0, fy = 0.0;
      if (agents) {
        fx = mi * (v0 * ex - vxi) * inv_tau;
        fy = mi * (v0 * ey - vyi) * inv_tau;
      }
      if (agents && s.neighbors)
        s.neighbors->for_each(p, i, reach, [&](std::size_t j, double dx, double dy, double, double) {
          const double d2 = dx * dx + dy * dy;
          if (!(d2 > 0.0)) return;  // coincident: no direction (the body force parts them once apart)
          const double d = std::sqrt(d2), gap = ri + radius[j] - d;
          if (-gap > cutoff) return;
          const double nx = -dx / d, ny = -dy / d;  // from j toward i
          double w = 1.0;
          if (lambda < 1.0) w = lambda + (1.0 - lambda) * 0.5 * (1.0 - (ex * nx + ey * ny));
          double fn = A * std::exp(gap * inv_B) * w;
          if (gap > 0.0) {
            fn += k * gap;
            const double tx = -ny, ty = nx;
            const double dvt = (v[j] - vxi) * tx + (v[st + j] - vyi) * ty;
            const double mj = mass ? mass[j] : store.uniform_mass();
            const double c = std::min(kappa * gap, mi * mj / (mi + mj) * inv_step);
            fx += c * dvt * tx;
            fy += c * dvt * ty;
          }
          fx += fn * nx;
          fy += fn * ny;
        });
      // Walls: a joint of two segments (a polyline's corner, a door jamb
      // where two walls meet) is the nearest point of both; it pushes once.
      double seen_x[8], seen_y[8];
      int seen = 0;
      if (walls)
        walls_.for_each_near(xi, yi, ri + cutoff, [&](std::size_t, const Nearest& q) {
          for (int q_seen = 0; q_seen < seen; ++q_seen)
            if (q.px == seen_x[q_seen] && q.py == seen_y[q_seen]) return;
          if (seen < 8) {
            seen_x[seen] = q.px;
            seen_y[seen++] = q.py;
          }
          const double d = std::sqrt(q.d2);
          if (!(d > 0.0)) return;
          const double nx = (xi - q.px) / d, ny = (yi - q.py) / d, gap = ri - d;
          double fn = Aw * std::exp(gap * inv_Bw);
          if (gap > 0.0) {
            fn += k * gap;
            const double tx = -ny, ty = nx, vt = vxi * tx + vyi * ty;
            const double c = std::min(kappa * gap, mi * inv_step);
            fx -= c * vt * tx;
            fy -= c * vt * ty;
          }
          fx += fn * nx;
          fy += fn * ny;
        });
      a[i] += fx / mi;
      a[st + i] += fy / mi;
    }
  });
}

bool SocialForce::constrain(ParticleStore& store, std::int64_t, double dt) const {
  const std::size_t n = store.size(), st = store.stride();
  if (walls_.empty() || !(d_.wall_guard > 0.0)) return false;
  double* x = store.vec(Attr::Position);
  double* v = store.vec(Attr::Velocity);
  const double* radius = store.scalar(Attr::Radius);
  std::atomic<std::uint64_t> pushes{0};
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    std::uint64_t local = 0;
    for (std::size_t i = b; i < e; ++i) {
      bool moved = false;
      // The path since the last step, against every wall near its start:
      // one that crosses a wall is undone, however far it went (a crushed
      // crowd's explicit step can fling an agent through).
      if (dt > 0.0) {
        const Segment path{x[i] - dt * v[i], x[st + i] - dt * v[st + i], x[i], x[st + i]};
        const double len = path.length(), cell = walls_.cell();
        bool crossed = false;
        double nx = 0.0, ny = 0.0;
        // Every wall a path crosses is within one cell of a point of it
        // taken each cell along (a long path is an unstable step's).
        const int samples = std::isfinite(len) ? static_cast<int>(std::min(1e6, std::floor(len / cell))) : 0;
        for (int k = 0; k <= samples && !crossed; ++k) {
          const double f = samples > 0 ? static_cast<double>(k) / samples : 0.0;
          const double sx = path.x0 + f * (path.x1 - path.x0), sy = path.y0 + f * (path.y1 - path.y0);
          walls_.for_each_near(sx, sy, std::min(cell, len + radius[i]), [&](std::size_t w, const Nearest&) {
            if (crossed || !segments_meet(path, walls_.walls()[w])) return;
            crossed = true;
            const Nearest q = nearest_on(walls_.walls()[w], path.x0, path.y0);
            const double d = std::sqrt(q.d2);
            if (d > 0.0) {
              nx = (path.x0 - q.px) / d;
              ny = (path.y0 - q.py) / d;
            }
          });
        }
        if (crossed) {
          x[i] = path.x0;
          x[st + i] = path.y0;
          const double vn = v[i] * nx + v[st + i] * ny;
          if (vn < 0.0) {
            v[i] -= vn * nx;
            v[st + i] -= vn * ny;
          }
          moved = true;
        }
      }
      const double keep = d_.wall_guard * radius[i];
      // The walls in index order, each against the position the previous
      // ones left: a corner pushes out of both.
      walls_.for_each_near(x[i], x[st + i], keep, [&](std::size_t w, const Nearest&) {
        const Nearest q = nearest_on(walls_.walls()[w], x[i], x[st + i]);
        if (q.d2 >= keep * keep) return;
        double d = std::sqrt(q.d2), nx = 0.0, ny = 0.0;
        if (d > 0.0) {
          nx = (x[i] - q.px) / d;
          ny = (x[st + i] - q.py) / d;
        } else {
          // On the wall itself: back the way it came.
          const double sp = std::hypot(v[i], v[st + i]);
          if (!(sp > 0.0)) return;
          nx = -v[i] / sp;
          ny = -v[st + i] / sp;
        }
        x[i] = q.px + nx * keep;
        x[st + i] = q.py + ny * keep;
        const double vn = v[i] * nx + v[st + i] * ny;
        if (vn < 0.0) {
          v[i] -= vn * nx;
          v[st + i] -= vn * ny;
        }
        moved = true;
      });
      local += moved ? 1 : 0;
    }
    pushes += local;
  });
  guard_pushes_ += pushes.load();
  return pushes.load() > 0;
}

void SocialForce::count_cells(const ForceState& s) const {
  count_.assign(map_sum_.size(), 0);
  const std::size_t n = s.n(), st = s.stride();
  const double inv = 1.0 / d_.density_cell;
  for (std::size_t i = 0; i < n; ++i) {
    const double fx = std::floor((s.x[i] - map_x0_) * inv), fy = std::floor((s.x[st + i] - map_y0_) * inv);
    if (fx >= 0.0 && fy >= 0.0 && fx < static_cast<double>(map_nx_) && fy < static_cast<double>(map_ny_))
      ++count_[static_cast<std::size_t>(fy) * static_cast<std::size_t>(map_nx_) + static_cast<std::size_t>(fx)];
  }
}

void SocialForce::end_step(const ForceState& s, double dt) {
  if (!doors_.empty() && dt > 0.0) {
    // Serial, in index order: the records' order is the same for any
    // thread count. A step longer than the index's cell (200 m/s) is not
    // looked along.
    const std::size_t n = s.n(), st = s.stride();
    for (std::size_t i = 0; i < n; ++i) {
      const Segment path{s.x[i] - dt * s.v[i], s.x[st + i] - dt * s.v[st + i], s.x[i], s.x[st + i]};
      const double len = path.length();
      if (!(len > 0.0)) continue;
      doors_.for_each_near(path.x0, path.y0, std::min(doors_.cell(), len), [&](std::size_t k, const Nearest&) {
        const Segment& door = doors_.walls()[k];
        if (!segments_meet(path, door)) return;
        const double side = (door.x1 - door.x0) * (path.y1 - door.y0) - (door.y1 - door.y0) * (path.x1 - door.x0);
        if (side == 0.0) return;  // ends on the line: counted by the step that leaves it
        door_records_.push_back({s.t, static_cast<std::int32_t>(k), side > 0.0 ? 1 : -1});
      });
    }
  }
  if (map_sum_.empty()) return;
  count_cells(s);
  const double per_m2 = 1.0 / (d_.density_cell * d_.density_cell);
  for (std::size_t c = 0; c < count_.size(); ++c) {
    const double rho = count_[c] * per_m2;
    map_sum_[c] += rho * dt;
    map_max_[c] = std::max(map_max_[c], rho);
    if (rho >= d_.density_threshold) map_above_[c] += dt;
  }
  map_time_ += dt;
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

void SocialForce::outputs(KernelOutputs& out) const {
  if (!d_.plan.exits.empty()) {
    KernelTable t{"exits", {"id", "time", "exit"}, {}};
    for (const ExitRecord& r : records_)
      t.rows.push_back({std::to_string(r.id), num(r.time), d_.plan.exits[static_cast<std::size_t>(r.exit)].name});
    out.tables.push_back(std::move(t));
    KernelTable f{"exit_flow", {"time"}, {}};
    for (const Exit& e : d_.plan.exits) f.columns.push_back(e.name);
    double last = 0.0;
    for (const ExitRecord& r : records_) last = std::max(last, r.time);
    const double bin = std::max(d_.flow_interval, last / 1e6);  // at most a million rows
    const std::size_t bins = records_.empty() ? 0 : static_cast<std::size_t>(std::floor(last / bin)) + 1;
    std::vector<std::vector<double>> counts(bins, std::vector<double>(d_.plan.exits.size(), 0.0));
    for (const ExitRecord& r : records_)
      counts[std::min(bins - 1, static_cast<std::size_t>(std::floor(r.time / bin)))]
            [static_cast<std::size_t>(r.exit)] += 1.0;
    for (std::size_t k = 0; k < bins; ++k) {
      std::vector<std::string> row{num(static_cast<double>(k) * bin)};
      for (double c : counts[k]) row.push_back(num(c / bin));
      f.rows.push_back(std::move(row));
    }
    out.tables.push_back(std::move(f));
  }
  if (!d_.plan.doors.empty()) {
    KernelTable f{"door_flow", {"time"}, {}};
    for (const Exit& e : d_.plan.doors) {
      f.columns.push_back(e.name);
      f.columns.push_back(e.name + "_net_left");
    }
    double last = 0.0;
    for (const DoorRecord& r : door_records_) last = std::max(last, r.time);
    const double bin = std::max(d_.flow_interval, last / 1e6);  // at most a million rows
    const std::size_t bins = door_records_.empty() ? 0 : static_cast<std::size_t>(std::floor(last / bin)) + 1;
    std::vector<std::vector<double>> counts(bins, std::vector<double>(2 * d_.plan.doors.size(), 0.0));
    for (const DoorRecord& r : door_records_) {
      auto& row = counts[std::min(bins - 1, static_cast<std::size_t>(std::floor(r.time / bin)))];
      row[2 * static_cast<std::size_t>(r.door)] += 1.0;
      row[2 * static_cast<std::size_t>(r.door) + 1] += r.way;
    }
    for (std::size_t k = 0; k < bins; ++k) {
      std::vector<std::string> row{num(static_cast<double>(k) * bin)};
      for (double c : counts[k]) row.push_back(num(c / bin));
      f.rows.push_back(std::move(row));
    }
    out.tables.push_back(std::move(f));
  }
  if (map_sum_.empty()) return;
  std::vector<std::array<double, 4>> lines;
  for (const Segment& w : d_.plan.walls) lines.push_back({w.x0, w.y0, w.x1, w.y1});
  KernelMap mean{"density_mean",
                 "1/m^2",
                 map_x0_,
                 map_y0_,
                 d_.density_cell,
                 static_cast<std::size_t>(map_nx_),
                 static_cast<std::size_t>(map_ny_),
                 {},
                 0.0,
                 lines};
  mean.values.resize(map_sum_.size());
  for (std::size_t c = 0; c < map_sum_.size(); ++c) mean.values[c] = map_time_ > 0.0 ? map_sum_[c] / map_time_ : 0.0;
  KernelMap peak = mean;
  peak.name = "density_max";
  peak.values = map_max_;
  // The maximum's top colour is twice the bottleneck threshold; the mean
  // and the time above the threshold (where the bottlenecks show) are
  // scaled to their own largest values.
  peak.scale_max = 2.0 * d_.density_threshold;
  KernelMap above = mean;
  above.name = "bottleneck_time";
  above.unit = "s";
  above.values = map_above_;
  out.maps.push_back(std::move(mean));
  out.maps.push_back(std::move(peak));
  out.maps.push_back(std::move(above));
  KernelTable b{"bottlenecks", {"x", "y", "time_above_threshold", "max_density", "mean_density"}, {}};
  std::vector<std::size_t> hot;
  for (std::size_t c = 0; c < map_above_.size(); ++c)
    if (map_above_[c] > 0.0) hot.push_back(c);
  std::stable_sort(hot.begin(), hot.end(), [&](std::size_t a, std::size_t c) { return map_above_[a] > map_above_[c]; });
  for (std::size_t c : hot) {
    const double x = map_x0_ + (static_cast<double>(c % static_cast<std::size_t>(map_nx_)) + 0.5) * d_.density_cell;
    const double y = map_y0_ + (static_cast<double>(c / static_cast<std::size_t>(map_nx_)) + 0.5) * d_.density_cell;
    b.rows.push_back(
        {num(x), num(y), num(map_above_[c]), num(map_max_[c]), num(map_time_ > 0.0 ? map_sum_[c] / map_time_ : 0.0)});
  }
  out.tables.push_back(std::move(b));
}

bool SocialForce::cull(const ForceState& s, std::span<std::uint8_t> keep) {
  const std::size_t n = s.n(), st = s.stride();
  const double* radius = s.store.scalar(Attr::Radius);
  const std::uint64_t* ids = s.store.ids();
  bool any = false;
  // Serial: exits are few and the records keep index order.
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    for (std::size_t k = 0; k < d_.plan.exits.size(); ++k) {
      const double r = radius[i];
      if (nearest_on(d_.plan.exits[k].line, s.x[i], s.x[st + i]).d2 <= r * r) {
        keep[i] = 0;
        records_.push_back({ids[i], s.t, static_cast<std::int32_t>(k)});
        any = true;
        break;
      }
    }
  }
  return any;
}

std::vector<std::uint8_t> SocialForce::save_state() const {
  const std::size_t cells = map_sum_.size();
  std::vector<std::uint8_t> out(8 + 8 + records_.size() * 20 + 16 + 24 * cells + 8 + 16 * door_records_.size());
  const std::uint64_t count = records_.size(), pushes = guard_pushes_.load();
  std::memcpy(out.data(), &count, 8);
  std::memcpy(out.data() + 8, &pushes, 8);
  std::uint8_t* o = out.data() + 16;
  for (const ExitRecord& r : records_) {
    std::memcpy(o, &r.id, 8);
    std::memcpy(o + 8, &r.time, 8);
    std::memcpy(o + 16, &r.exit, 4);
    o += 20;
  }
  const std::uint64_t c64 = cells;
  std::memcpy(o, &c64, 8);
  std::memcpy(o + 8, &map_time_, 8);
  o += 16;
  for (const std::vector<double>* m : {&map_sum_, &map_max_, &map_above_}) {
    if (cells > 0) std::memcpy(o, m->data(), 8 * cells);
    o += 8 * cells;
  }
  const std::uint64_t doors = door_records_.size();
  std::memcpy(o, &doors, 8);
  o += 8;
  for (const DoorRecord& r : door_records_) {
    std::memcpy(o, &r.time, 8);
    std::memcpy(o + 8, &r.door, 4);
    std::memcpy(o + 12, &r.way, 4);
    o += 16;
  }
  return out;
}

void SocialForce::restore_state(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 16) throw std::invalid_argument("social_force: state shorter than its header");
  std::uint64_t count = 0, pushes = 0;
  std::memcpy(&count, bytes.data(), 8);
  std::memcpy(&pushes, bytes.data() + 8, 8);
  if (count > (bytes.size() - 16) / 20 || bytes.size() < 32 + count * 20)
    throw std::invalid_argument("social_force: state of the wrong length");
  std::uint64_t cells = 0;
  std::memcpy(&cells, bytes.data() + 16 + count * 20, 8);
  const std::size_t head = 32 + count * 20 + 24 * cells;
  if (cells != map_sum_.size() || bytes.size() < head + 8)
    throw std::invalid_argument("social_force: state of the wrong length (another plan's density map?)");
  std::uint64_t doors = 0;
  std::memcpy(&doors, bytes.data() + head, 8);
  if (doors > (bytes.size() - head - 8) / 16 || bytes.size() != head + 8 + 16 * doors)
    throw std::invalid_argument("social_force: state of the wrong length");
  std::vector<ExitRecord> recs(count);
  const std::uint8_t* o = bytes.data() + 16;
  for (ExitRecord& r : recs) {
    std::memcpy(&r.id, o, 8);
    std::memcpy(&r.time, o + 8, 8);
    std::memcpy(&r.exit, o + 16, 4);
    if (r.exit < 0 || static_cast<std::size_t>(r.exit) >= d_.plan.exits.size())
      throw std::invalid_argument("social_force: state names an exit the plan lacks");
    o += 20;
  }
  std::memcpy(&map_time_, o + 8, 8);
  o += 16;
  for (std::vector<double>* m : {&map_sum_, &map_max_, &map_above_}) {
    if (cells > 0) std::memcpy(m->data(), o, 8 * cells);
    o += 8 * cells;
  }
  o += 8;
  std::vector<DoorRecord> door_recs(doors);
  for (DoorRecord& r : door_recs) {
    std::memcpy(&r.time, o, 8);
    std::memcpy(&r.door, o + 8, 4);
    std::memcpy(&r.way, o + 12, 4);
    if (r.door < 0 || static_cast<std::size_t>(r.door) >= d_.plan.doors.size())
      throw std::invalid_argument("social_force: state names a door the plan lacks");
    o += 16;
  }
  records_ = std::move(recs);
  door_records_ = std::move(door_recs);
  guard_pushes_ = pushes;
}

std::optional<FrequencyHint> SocialForce::frequency_hint(const ForceState& s) const {
  if (s.n() == 0) return std::nullopt;
  double m_min = s.store.uniform_mass();
  if (s.store.has(Attr::Mass)) {
    m_min = INFINITY;
    for (std::size_t i = 0; i < s.n(); ++i) m_min = std::min(m_min, s.store.mass(i));
  }
  // Two agents in contact: reduced mass m / 2 on the body spring k.
  FrequencyHint h;
  h.omega = std::sqrt(2.0 * d_.body / m_min);
  char buf[160];
  std::snprintf(buf, sizeof buf, "body compression of two agents of %g kg (k %g kg/s^2)", m_min, d_.body);
  h.what = buf;
  return h;
}

void SocialForce::measures(const ForceState& s, std::vector<std::pair<std::string, double>>& out) const {
  const std::size_t n = s.n(), st = s.stride();
  const double sum = n > 0 ? deterministic_sum(n, [&](std::size_t i) { return std::hypot(s.v[i], s.v[st + i]); }) : 0.0;
  out.emplace_back("mean_speed", n > 0 ? sum / static_cast<double>(n) : 0.0);
  if (!d_.plan.exits.empty()) {
    std::vector<double> counts(d_.plan.exits.size(), 0.0);
    double last = 0.0;
    for (const ExitRecord& r : records_) {
      counts[static_cast<std::size_t>(r.exit)] += 1.0;
      last = std::max(last, r.time);
    }
    out.emplace_back("evacuated", static_cast<double>(records_.size()));
    for (std::size_t k = 0; k < counts.size(); ++k) out.emplace_back("exit_" + d_.plan.exits[k].name, counts[k]);
    out.emplace_back("last_exit_time", last);
  }
  if (!d_.plan.doors.empty()) {
    std::vector<double> counts(d_.plan.doors.size(), 0.0);
    for (const DoorRecord& r : door_records_) counts[static_cast<std::size_t>(r.door)] += 1.0;
    for (std::size_t k = 0; k < counts.size(); ++k) out.emplace_back("door_" + d_.plan.doors[k].name, counts[k]);
  }
  if (!map_sum_.empty()) {
    count_cells(s);
    std::uint32_t most = 0;
    for (std::uint32_t c : count_) most = std::max(most, c);
    out.emplace_back("max_density", most / (d_.density_cell * d_.density_cell));
  }
  out.emplace_back("wall_guard_pushes", static_cast<double>(guard_pushes_.load()));
  if (s.store.has(desired_direction_attribute()) && n > 0) {
    const double* e = s.store.vec(desired_direction_attribute());
    std::map<std::pair<std::int64_t, std::int64_t>, std::pair<int, int>> cells;  // (cell) -> (toward +x, all)
    for (std::size_t i = 0; i < n; ++i) {
      const auto key = std::make_pair(static_cast<std::int64_t>(std::floor(s.x[i] / 5.0)),
                                      static_cast<std::int64_t>(std::floor(s.x[st + i] / 0.5)));
      auto& c = cells[key];
      c.first += e[i] > 0.0 ? 1 : 0;
      c.second += 1;
    }
    double num = 0.0, den = 0.0;
    for (const auto& [key, c] : cells) {
      if (c.second < 2) continue;
      const double f = static_cast<double>(c.first) / c.second;
      num += c.second * (2.0 * f - 1.0) * (2.0 * f - 1.0);
      den += c.second;
    }
    out.emplace_back("lane_order", den > 0.0 ? num / den : 0.0);
  }
}

}  // namespace partix
