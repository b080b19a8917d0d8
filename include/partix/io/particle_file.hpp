#pragma once
/// \file
/// Particles read from a file: partix's own snapshots and other codes'
/// exports, in the GADGET-4 HDF5 layout or as CSV with a header naming the
/// columns. What the `file` generator and `partix render` read.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "partix/core/attributes.hpp"

namespace partix {

/// Columns of one file, every value finite and every column of length n.
struct ParticleColumns {
  std::size_t n = 0;
  std::array<std::vector<double>, 3> position;
  std::array<std::vector<double>, 3> velocity;  ///< empty when the file has none (at rest)
  std::vector<double> mass;                     ///< empty: uniform_mass, else the scene's
  std::optional<double> uniform_mass;           ///< HDF5 MassTable entry, when it holds the mass
  std::vector<std::uint64_t> ids;               ///< empty when the file has none
  /// Each particle's component (PartType 0..5): from the HDF5 group it came
  /// from, or a CSV `type` column; empty when all are PartType1.
  std::vector<std::uint8_t> types;
  /// Per-particle scalar attributes (radius, charge, host ones), by id.
  std::vector<std::pair<Attr, std::vector<double>>> scalars;
  double time = 0.0;  ///< HDF5 Header/Time (0 for CSV)
};

enum class ParticleFileFormat { Auto, Hdf5, Csv };

/// Reads path. Auto picks HDF5 for .hdf5/.h5/.hdf files and CSV for .csv.
/// part_types (HDF5): the PartTypeK groups to read, in order; empty reads
/// every group present. Throws SceneError naming the file (and its line,
/// for CSV) with what was expected: a missing file, a truncated or corrupt
/// HDF5 file, a missing dataset or column, a wrong shape, a non-finite
/// value, counts that do not match.
ParticleColumns read_particle_file(const std::string& path, ParticleFileFormat format = ParticleFileFormat::Auto,
                                   const std::vector<int>& part_types = {});

/// The CSV columns read_particle_file() understands (x, y, z required; vx,
/// vy, vz together; mass and every per-particle scene attribute) and those
/// it skips (id, accelerations, age, lifetime, pinned, wx, wy, wz: the
/// state a run recomputes or resets).
std::vector<std::string> csv_read_columns();
std::vector<std::string> csv_skipped_columns();

}  // namespace partix
