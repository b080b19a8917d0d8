#pragma once
/// \file
/// `[[generators]] type = "file"`: particles from a snapshot or a table (a
/// GADGET or REBOUND export, a Solar System table) without writing C++.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/io/particle_file.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

/// Places every particle of a file read at load time (so a bad file is a
/// scene error before anything runs): positions moved by offset, velocities
/// by velocity; masses, radii, charges and other per-particle attributes
/// the file has are placed with them (else the scene's uniform values).
struct FileGeneratorDesc {
  static constexpr std::string_view kType = "file";
  std::shared_ptr<const ParticleColumns> data;  ///< read_particle_file()'s result
  std::string path;                             ///< where data came from (outputs never overwrite it)
  Vec3 offset{};
  Vec3 velocity{};
  std::size_t particles() const { return data ? data->n : 0; }
  AttrSet attributes() const;
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void place(PlaceContext& c) const;
};

}  // namespace partix
