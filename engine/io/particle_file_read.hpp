#pragma once
// Shared by the readers of particle files.
#include <string>
#include <vector>

#include "partix/io/particle_file.hpp"

namespace partix::detail {

/// Scalar F64 attributes a file may give per particle: those scenes may
/// set (radius, charge, host attributes with scene values).
std::vector<Attr> readable_scalars();

/// Masses and radii must be > 0 where the attribute says so; counts were
/// checked by the reader.
void check_columns(const ParticleColumns& c, const std::string& path);

ParticleColumns read_csv(const std::string& path);
ParticleColumns read_hdf5(const std::string& path, const std::vector<int>& part_types);

}  // namespace partix::detail
