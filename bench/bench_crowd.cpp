// Crowds: whole steps of agents walking to the exits of a large plan with
// walls (a 2 m-wide maze of 10 m rooms with 2 m doors, four exits), at
// about 2 agents per m^2, N = 1e4 and 1e5, 1 and 2 threads. Counters:
// agent_steps_per_second, bytes_per_particle (store, grid, the plan's
// index and floor field), and the split of a step: the neighbour search
// (the grid's rebuild), the agents' forces (driving and pairs) and the
// walls' forces, each timed alone on the last state, and the rest
// (integration, the wall guard, exits, the density map).
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "bench_common.hpp"
#include "partix/partix_scene.hpp"

namespace {

using namespace partix;

std::unique_ptr<System> crowd_system(long n, int threads) {
  SceneDesc s;
  s.system.dt = 0.005;
  s.system.integrator = "semi-implicit-euler";
  s.system.threads = threads;
  // 2 per m^2 of floor; radii 0.2-0.25 m (at 0.25-0.35 m random placement
  // jams near 1.6 per m^2).
  const double side = 10.0 * std::ceil(std::sqrt(static_cast<double>(n) / 2.0) / 10.0);
  SocialForceDesc d;
  d.field.resolution = 0.125;
  // Room walls every 10 m, with a 2 m door in the middle of each.
  for (double c = 0.0; c <= side + 1e-9; c += 10.0)
    for (double r = 0.0; r < side - 1e-9; r += 10.0) {
      const bool outer = c == 0.0 || c >= side - 1e-9;
      if (outer) {
        d.plan.add_polyline({c, r, c, r + 10.0}, false);
        d.plan.add_polyline({r, c, r + 10.0, c}, false);
      } else {
        d.plan.add_polyline({c, r, c, r + 4.0}, false);
        d.plan.add_polyline({c, r + 6.0, c, r + 10.0}, false);
        d.plan.add_polyline({r, c, r + 4.0, c}, false);
        d.plan.add_polyline({r + 6.0, c, r + 10.0, c}, false);
      }
    }
  // Exits outside gaps cut into the middle of each outer wall.
  const double mid = 10.0 * std::floor(side / 20.0);
  d.plan.walls.erase(std::remove_if(d.plan.walls.begin(), d.plan.walls.end(),
                                    [&](const Segment& w) {
                                      const bool vertical = w.x0 == w.x1, on_edge = vertical
                                                                                        ? (w.x0 == 0.0 || w.x0 == side)
                                                                                        : (w.y0 == 0.0 || w.y0 == side);
                                      return on_edge && std::min(vertical ? w.y0 : w.x0, vertical ? w.y1 : w.x1) == mid;
                                    }),
                     d.plan.walls.end());
  d.plan.exits = {{"west", {-1, mid, -1, mid + 10}},
                  {"east", {side + 1, mid, side + 1, mid + 10}},
                  {"south", {mid, -1, mid + 10, -1}},
                  {"north", {mid, side + 1, mid + 10, side + 1}}};
  const double rooms = (side / 10.0) * (side / 10.0);
  for (double x = 0.0; x < side - 1e-9; x += 10.0)
    for (double y = 0.0; y < side - 1e-9; y += 10.0)
      s.generators.push_back(CrowdDesc{.region = {x + 0.3, y + 0.3, x + 9.7, y + 9.7},
                                       .count = std::max<std::int64_t>(1, std::lround(static_cast<double>(n) / rooms)),
                                       .radius_min = 0.2,
                                       .radius_max = 0.25,
                                       .speed_sd = 0.26});
  s.forces.push_back(d);
  return build_system(s);
}

void crowd(benchmark::State& st) {
  auto sys = crowd_system(st.range(0), static_cast<int>(st.range(1)));
  sys->set_profiling(true);
  sys->step();  // buffers in place
  const Profile before = sys->profile();
  std::int64_t steps = 0;
  for (auto _ : st) {
    sys->step();
    ++steps;
  }
  const double np = static_cast<double>(sys->store().size());
  bench::rate(st, "agent_steps_per_second", np);
  st.counters["N"] = np;
  const auto* k = static_cast<const SocialForce*>(sys->kernels()[0].get());
  const double store = static_cast<double>(sys->store().bytes_per_particle() + 16 * 3);
  st.counters["bytes_per_particle"] =
      store + sys->spatial_bytes_per_particle() + static_cast<double>(k->field().bytes() + k->walls().bytes()) / np;
  const double total = bench::seconds_since(sys->profile(), before, "step");
  if (total > 0.0 && steps > 0) {
    const double per_step = total / static_cast<double>(steps);
    const double nb = bench::seconds_since(sys->profile(), before, "rebuild") / static_cast<double>(steps);
    // The two force parts alone, on the last state, through the system's arena.
    const ParticleStore& ps = sys->store();
    std::vector<double> a(3 * ps.stride(), 0.0);
    const ForceState fs{ps, ps.vec(Attr::Position), ps.vec(Attr::Velocity), sys->time(), sys->neighbors()};
    oneapi::tbb::task_arena arena(static_cast<int>(st.range(1)));
    auto timed = [&](bool agents, bool walls) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int r = 0; r < 3; ++r) arena.execute([&] { k->accumulate_part(fs, a.data(), agents, walls); });
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 3.0;
    };
    const double agents = timed(true, false), walls = timed(false, true);
    st.counters["share_neighbours"] = nb / per_step;
    st.counters["share_agent_forces"] = agents / per_step;
    st.counters["share_wall_forces"] = walls / per_step;
    st.counters["share_rest"] = 1.0 - (nb + agents + walls) / per_step;
  }
}

}  // namespace

int main(int argc, char** argv) {
  auto* b = benchmark::RegisterBenchmark("crowd", crowd);
  b->ArgNames({"N", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
  for (long n : bench::sizes({10000, 100000}))
    for (long t : bench::thread_counts()) b->Args({n, t});
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
