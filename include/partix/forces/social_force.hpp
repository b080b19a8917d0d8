#pragma once
/// \file
/// Pedestrians by the social force model: Helbing & Molnar (1995) with the
/// body and friction forces of Helbing, Farkas & Vicsek (2000, "Simulating
/// dynamical features of escape panic", Nature 407). Agents are discs in
/// the xy plane (z is left alone); each feels
///   m (v0 e - v) / tau                                      driving
///   sum_j [A exp((r_ij - d_ij) / B) w + k g(r_ij - d_ij)] n_ij
///         + kappa g(r_ij - d_ij) (dv_ji . t_ij) t_ij          other agents
///   sum_W [A_W exp((r_i - d_iW) / B_W) + k g(r_i - d_iW)] n_iW
///         - kappa g(r_i - d_iW) (v_i . t_iW) t_iW              walls
/// with g(x) = max(x, 0), r_ij = r_i + r_j, n from the other towards i,
/// t = n rotated by +90 degrees, and w = lambda + (1 - lambda)(1 + cos phi)/2
/// the anisotropy (phi between e_i and the direction to j; lambda = 1:
/// isotropic, as in the 2000 paper). e is the walking direction: down the
/// plan's floor field (the geodesic distance to the nearest exit, by fast
/// marching) when the plan has exits, else a fixed direction.
///
/// Agents whose disc touches an exit line leave in the cull phase; the
/// kernel records each one's id, time and exit (exit_records()).
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/crowd/floor_field.hpp"
#include "partix/crowd/plan.hpp"
#include "partix/forces/force_kernel.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

/// The per-agent desired speed v0 (m/s), a registered attribute
/// ("desired_speed"); 0 means the kernel's desired_speed.
Attr desired_speed_attribute();
/// The exit an agent walks to ("exit_target", 1 byte): 0 the nearest, k + 1
/// the plan's exit k. Allocated when a crowd names an exit.
Attr exit_target_attribute();
/// A fixed walking direction per agent ("desired_direction", 3 doubles;
/// zero: none), which overrides the floor field: the two streams of a
/// corridor. Allocated when a crowd gives a direction.
Attr desired_direction_attribute();

struct SocialForceDesc {
  static constexpr std::string_view kType = "social_force";
  double strength = 2000.0;       ///< A, N
  double range = 0.08;            ///< B, m
  double body = 1.2e5;            ///< k, kg/s^2
  double friction = 2.4e5;        ///< kappa, kg/(m s)
  double relaxation_time = 0.5;   ///< tau, s
  double desired_speed = 1.34;    ///< v0 of agents without their own, m/s
  double wall_strength = 2000.0;  ///< A_W, N
  double wall_range = 0.08;       ///< B_W, m
  double anisotropy = 1.0;        ///< lambda in [0, 1]
  double cutoff = 0.6;            ///< m of clearance between discs beyond which the exponential term is dropped
  /// The guard against crossing walls: an agent's centre is kept at least
  /// this fraction of its radius from every wall (pushed back, its inward
  /// velocity removed); the body force alone holds agents farther out
  /// unless a crowd crushes them.
  double wall_guard = 0.5;
  /// Friction damps sliding at kappa g (1/m_i + 1/m_j), which an explicit
  /// step of dt integrates stably only below 2 / dt: in a jam the overlap
  /// g grows until it does not. With limit_friction, kappa g is capped at
  /// m_ij / step (m_ij the reduced mass; a wall's: m_i), half the limit,
  /// so that one step removes at most the sliding velocity.
  bool limit_friction = true;
  double step = 0.0;  ///< the step the cap assumes (build() sets the scene's dt when 0)
  /// The density map: persons per m^2 counted in square cells of this
  /// side after every step (0: off), time-averaged and its maximum, and
  /// the time each cell spends at or above density_threshold.
  double density_cell = 1.0;
  double density_threshold = 4.0;   ///< persons per m^2: a cell this dense is a bottleneck
  double flow_interval = 1.0;       ///< s: the bins of exit_flow.csv
  std::optional<Vec3> direction{};  ///< walking direction when the plan has no exits
  /// Periodic axes (x and/or y) of a corridor or a box: agents wrap
  /// around, pairs interact across the boundary; walls do not wrap.
  PeriodicBox periodic{};
  Plan plan{};
  FloorFieldDesc field{};
  AttrSet attributes() const { return {Attr::Radius, Attr::Mass, desired_speed_attribute()}; }
  void check(const SceneDesc& s, Keys& k) const;
  std::unique_ptr<ForceKernel> build(BuildContext& c) const;
};

/// One agent that left: its id, the time and the exit (index into the plan's exits).
struct ExitRecord {
  std::uint64_t id;
  double time;
  std::int32_t exit;
};

/// One crossing of a door: the time, the door (index into the plan's doors)
/// and the way (+1: to the left of the door's line from its first point to
/// its second, -1: to the right).
struct DoorRecord {
  double time;
  std::int32_t door;
  std::int32_t way;
};

class SocialForce final : public ForceKernel {
 public:
  /// max_radius: the largest agent radius the neighbour search must reach
  /// (SocialForceDesc::build measures it); bounds {xmin, ymin, xmax, ymax}:
  /// where agents walk, which the floor field covers with the plan (and
  /// field.margin around both).
  /// targets: the exits (indices) some agents walk to, each given its own floor field.
  SocialForce(const SocialForceDesc& d, double max_radius, const std::vector<double>& bounds = {},
              const std::vector<int>& targets = {});
  std::string_view name() const override { return "social_force"; }
  KernelNeeds needs() const override;
  std::string describe() const override;
  void accumulate(const ForceState& s, double* a) const override;
  /// accumulate()'s parts, for profiling: the driving term and the other
  /// agents' forces, and the walls' (both: the same bits as accumulate()).
  void accumulate_part(const ForceState& s, double* a, bool agents, bool walls) const;
  bool conservative() const override { return false; }
  /// The wall guard (see SocialForceDesc::wall_guard): an agent whose path
  /// of the step (from x - dt v, where semi-implicit Euler started it)
  /// crossed a wall goes back to the path's start, its velocity into the
  /// wall removed, whatever its speed; then every centre is kept off the
  /// walls.
  bool constrain(ParticleStore& store, std::int64_t step, double dt) const override;
  bool culls() const override { return !d_.plan.exits.empty(); }
  bool cull(const ForceState& s, std::span<std::uint8_t> keep) override;
  std::vector<std::uint8_t> save_state() const override;
  void restore_state(std::span<const std::uint8_t> bytes) override;
  std::optional<FrequencyHint> frequency_hint(const ForceState& s) const override;
  /// Counts the agents into the density map (see SocialForceDesc::density_cell)
  /// and the crossings of the plan's doors (each agent's step, from
  /// x - dt v to x, against the door lines).
  void end_step(const ForceState& s, double dt) override;
  /// exits.csv (id, time, exit of every agent out), exit_flow.csv (persons
  /// per second through each exit, in flow_interval bins), door_flow.csv
  /// (the same through each door, both ways, and net to the left),
  /// density_mean / density_max maps, bottlenecks.csv (the cells at or above
  /// density_threshold, longest first).
  void outputs(KernelOutputs& out) const override;
  /// evacuated, exit_<name> (agents out through each exit so far),
  /// last_exit_time, door_<name> (crossings of each door so far, both
  /// ways), mean_speed, max_density (the densest cell now),
  /// wall_guard_pushes, and with agents' own directions lane_order: the
  /// agents binned in cells 5 m along x by 0.5 m across, sum over cells
  /// with two or more of n (2 f - 1)^2 / sum n, f the cell's fraction
  /// walking toward +x (1: every cell one stream, lanes; about 1/n mixed).
  void measures(const ForceState& s, std::vector<std::pair<std::string, double>>& out) const override;

  const SocialForceDesc& desc() const { return d_; }
  const FloorField& field() const { return field_; }
  /// The field toward exit k alone (empty unless some agents target it).
  const FloorField& exit_field(std::size_t k) const { return exit_fields_.at(k); }
  const WallIndex& walls() const { return walls_; }
  const std::vector<ExitRecord>& exit_records() const { return records_; }
  const std::vector<DoorRecord>& door_records() const { return door_records_; }
  /// The walking direction at (x, y): the floor field's, or the fixed one.
  void walking_direction(double x, double y, double& ex, double& ey) const;
  /// Agent i's walking direction: its own, its target exit's field, the
  /// nearest exit's, or the fixed one.
  void agent_direction(const ParticleStore& store, std::size_t i, double x, double y, double& ex, double& ey) const;
  double interaction_radius() const { return 2.0 * max_radius_ + d_.cutoff; }

 private:
  SocialForceDesc d_;
  double max_radius_;
  WallIndex walls_;
  FloorField field_;
  std::vector<FloorField> exit_fields_{};  ///< one per exit that agents target (others empty)
  double dir_x_ = 0.0, dir_y_ = 0.0;
  std::vector<ExitRecord> records_{};
  std::vector<DoorRecord> door_records_{};
  WallIndex doors_;
  mutable std::atomic<std::uint64_t> guard_pushes_{0};
  // The density map's grid and what it gathered (part of the saved state).
  double map_x0_ = 0.0, map_y0_ = 0.0;
  std::int64_t map_nx_ = 0, map_ny_ = 0;
  double map_time_ = 0.0;
  std::vector<double> map_sum_{}, map_max_{}, map_above_{};
  mutable std::vector<std::uint32_t> count_{};  ///< scratch of count_cells()
  void count_cells(const ForceState& s) const;
};

}  // namespace partix
