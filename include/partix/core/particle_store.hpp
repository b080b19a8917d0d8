#pragma once
/// \file
/// Structure-of-arrays particle storage.
///
/// Each attribute is one aligned allocation. A 3-vector attribute holds its
/// components as three blocks of `stride()` doubles each (x block, y block,
/// z block), so every component is contiguous and the whole attribute is also
/// one contiguous vector of 3*stride doubles that Eigen can map for
/// phase-space algebra. Slots in [size, stride) are kept at zero so that maps
/// over the full block stay harmless.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "partix/core/aligned_buffer.hpp"
#include "partix/core/attr_view.hpp"
#include "partix/core/attributes.hpp"
#include "partix/core/particle_arrays.hpp"

namespace partix {

class ParticleStore {
 public:
  ParticleStore();

  std::size_t size() const { return size_; }
  /// Distance between the component blocks of a 3-vector attribute.
  std::size_t stride() const { return stride_; }
  /// Length of a full 3-vector block: 3 * stride.
  std::size_t vec_len() const { return 3 * stride_; }

  /// Rotating spheres (granular contacts with friction): position, velocity
  /// and acceleration then hold three more blocks each, the integrated
  /// rotation vector, the angular velocity omega (rad/time) and the angular
  /// acceleration, so that every integrator advances the spins with the
  /// translations as one state vector of state_len() doubles. Existing
  /// values are kept; the new blocks start at zero. Cannot be turned off.
  void enable_spin();
  bool spin() const { return spin_; }
  /// Length of the phase-space blocks the integrator sees: 3 or 6 * stride.
  std::size_t state_len() const { return (spin_ ? 6 : 3) * stride_; }
  /// Blocks of one attribute: its components, or 6 for the spinning state.
  int rows(Attr a) const;
  /// omega's three blocks (after velocity's); only when spin().
  double* angular_velocity() { return vec(Attr::Velocity) + 3 * stride_; }
  const double* angular_velocity() const { return vec(Attr::Velocity) + 3 * stride_; }

  /// Allocates an attribute (zero-filled) if the store does not have it yet.
  void allocate(Attr a);
  void allocate(AttrSet attrs);
  bool has(Attr a) const { return allocated_.contains(a); }
  AttrSet attributes() const { return allocated_; }

  /// Mass of every particle when the Mass attribute is absent.
  double uniform_mass() const { return uniform_mass_; }
  void set_uniform_mass(double m) { uniform_mass_ = m; }
  double mass(std::size_t i) const { return has(Attr::Mass) ? scalar(Attr::Mass)[i] : uniform_mass_; }

  /// Component block c (0, 1, 2) of a 3-vector attribute.
  double* component(Attr a, int c) { return vec(a) + static_cast<std::size_t>(c) * stride_; }
  const double* component(Attr a, int c) const { return vec(a) + static_cast<std::size_t>(c) * stride_; }
  /// The whole 3 * stride block of a 3-vector attribute.
  double* vec(Attr a) { return reinterpret_cast<double*>(column(a).data()); }
  const double* vec(Attr a) const { return reinterpret_cast<const double*>(column(a).data()); }
  double* scalar(Attr a) { return reinterpret_cast<double*>(column(a).data()); }
  const double* scalar(Attr a) const { return reinterpret_cast<const double*>(column(a).data()); }
  std::uint8_t* flags(Attr a) { return reinterpret_cast<std::uint8_t*>(column(a).data()); }
  const std::uint8_t* flags(Attr a) const { return reinterpret_cast<const std::uint8_t*>(column(a).data()); }
  const std::uint64_t* ids() const { return reinterpret_cast<const std::uint64_t*>(column(Attr::Id).data()); }

  /// Typed views (core/attr_view.hpp): T is double for f64 attributes,
  /// std::uint64_t for the id, std::uint8_t for flags. Throws
  /// std::invalid_argument for an attribute the store lacks or a wrong T.
  template <class T>
  AttrView<T> view(Attr a) {
    check_view(a, sizeof(T), std::is_floating_point_v<T>);
    return {reinterpret_cast<T*>(column(a).data()), stride_, size_, attr_info(a).components, layout_version_};
  }
  template <class T>
  AttrView<const T> view(Attr a) const {
    check_view(a, sizeof(T), std::is_floating_point_v<T>);
    return {reinterpret_cast<const T*>(column(a).data()), stride_, size_, attr_info(a).components, layout_version_};
  }
  AttrView<double> positions() { return view<double>(Attr::Position); }
  AttrView<double> velocities() { return view<double>(Attr::Velocity); }
  AttrView<const double> positions() const { return view<double>(Attr::Position); }
  AttrView<const double> velocities() const { return view<double>(Attr::Velocity); }
  /// An owner that keeps attribute a's current block allocated after the
  /// store lets it go (growth, swaps, removal, reordering): what a host's
  /// zero-copy view (the Python module's NumPy arrays) holds. While it
  /// lives the store never writes that block again once it is no longer
  /// current, so a stale view reads the values of its time, never freed or
  /// reused memory. layout_version() tells that it is stale.
  std::shared_ptr<const void> share(Attr a) const { return column(a).share(); }
  /// Changes whenever a view's pointers or indices would go stale: growth,
  /// removal, reordering, a committed step's block swap.
  std::uint64_t layout_version() const { return layout_version_; }

  /// Appends `count` zero-filled particles with fresh ids (in increasing
  /// order) and returns the index of the first. Ids are never reused.
  std::size_t add(std::size_t count);
  /// Appends the host's arrays (core/particle_arrays.hpp) with fresh ids;
  /// returns the index of the first. Throws std::invalid_argument, before
  /// changing anything, for spans of different lengths, a non-finite value,
  /// or an attribute the store lacks.
  std::size_t append(const ParticleArrays& a);
  /// Keeps particle i where keep[i] != 0, preserving order. Parallel.
  /// Returns the number removed.
  std::size_t compact(std::span<const std::uint8_t> keep);
  /// New particle i is old particle perm[i], for every attribute. Parallel.
  void permute(std::span<const std::uint32_t> perm);
  /// Reserves room for `count` particles without changing size().
  void reserve(std::size_t count);
  /// Index of the particle with this id, or size() if none (linear search:
  /// for tests and error reports, not for hot paths).
  std::size_t find(std::uint64_t id) const;

  /// Back buffers of position and velocity: a second 3 * stride block each,
  /// into which a step writes its new state, so that the last good state
  /// stays in place until the step is committed with swap_back(). Contents
  /// are not part of the state (not kept by add, compact or permute).
  double* back(Attr a);
  void swap_back(Attr a);

  /// Bytes per particle of the allocated attributes (uniform mass: zero;
  /// back buffers not included).
  std::size_t bytes_per_particle() const;
  std::uint64_t next_id() const { return next_id_; }
  /// Takes back ids from `next` on, after the particles that held them were
  /// removed unobserved (a failed step's emission). Throws
  /// std::invalid_argument when a particle still holds one.
  void rewind_ids(std::uint64_t next);
  /// A checkpoint's restore: the ids column was written whole; the next id
  /// issued is next (above every id held). Throws std::invalid_argument.
  void restore_ids(std::uint64_t next);
  /// A checkpoint's restore: ids as they were (the column is otherwise
  /// never written from outside).
  std::uint64_t* mutable_ids() { return reinterpret_cast<std::uint64_t*>(column(Attr::Id).data()); }

 private:
  AlignedBuffer& column(Attr a) { return columns_[static_cast<int>(a)]; }
  const AlignedBuffer& column(Attr a) const { return columns_[static_cast<int>(a)]; }
  void grow_to(std::size_t capacity);
  std::size_t column_bytes(Attr a, std::size_t stride) const;

  static int back_slot(Attr a);
  void check_view(Attr a, std::size_t element_bytes, bool floating) const;

  std::array<AlignedBuffer, kMaxAttrs> columns_;
  std::array<AlignedBuffer, 2> back_;  ///< position, velocity
  std::array<AlignedBuffer, 4>
      scratch_;  ///< reused by compact and permute: 3-vectors, 8-byte scalars, bytes, spinning state
  AttrSet allocated_;
  std::size_t size_ = 0;
  std::size_t stride_ = 0;
  double uniform_mass_ = 1.0;
  std::uint64_t next_id_ = 0;
  std::uint64_t layout_version_ = 0;
  bool spin_ = false;
};

}  // namespace partix
