#pragma once
/// \file
/// HDF5 snapshots in the GADGET-4 layout (yt, pynbody and GADGET's own tools
/// open them unchanged) with a VTKHDF 1.0 view of the same datasets
/// (ParaView 5.10+ opens the file directly), and reading particles back
/// from that layout.
#include <array>
#include <cstdint>
#include <string>

#include "partix/core/attributes.hpp"
#include "partix/core/units.hpp"
#include "partix/system.hpp"

namespace partix {

/// The dataset under /PartTypeK that holds attribute a: GADGET's names for
/// theirs (Coordinates, Velocities, Acceleration, Masses, ParticleIDs), the
/// attribute's name in CamelCase for partix's own (Radius, Charge, ...) and a
/// host attribute's registered name as it is.
std::string hdf5_dataset_name(Attr a);

/// One file of a snapshot written by several processes.
struct SnapshotFiles {
  int files = 1;                         ///< NumFilesPerSnapshot
  std::array<std::uint64_t, 6> total{};  ///< NumPart_Total: each component's particles in all files
};

/// Writes the system's particles to path (through a temporary name, fsynced
/// and renamed: a file under its real name is always whole):
/// - /Header: NumPart_ThisFile, NumPart_Total (uint64[6]),
///   NumPart_Total_HighWord (uint32[6], zeros), MassTable (float64[6]),
///   Time, Redshift 0, BoxSize 0 (not periodic), NumFilesPerSnapshot 1,
///   Omega0 0, OmegaLambda 0, HubbleParam 1, Flag_DoublePrecision 1;
/// - /Parameters: the units, and partix's step index;
/// - /PartTypeK for each component K present (all PartType1 without a type
///   attribute): Coordinates, Velocities, Acceleration (N x 3 float64),
///   ParticleIDs (uint64), Masses in every group when masses differ within
///   one (else MassTable[K]), every other allocated attribute,
///   AngularVelocity for spinning spheres;
/// - /VTKHDF: an UnstructuredGrid of VTK_VERTEX cells whose Points and
///   PointData are hard links to the datasets of the one group, or HDF5
///   virtual datasets concatenating the groups in PartType order (with
///   PointData/PartType), so nothing is copied.
/// Throws OutputError naming the file.
///
/// With part, the file is one of part->files that together hold one
/// snapshot (GADGET's multi-file layout, snapshot_NNN.K.hdf5, which yt opens
/// from file .0): NumFilesPerSnapshot and NumPart_Total are the whole
/// snapshot's, and every group has Masses where the store has a mass array.
void write_snapshot_hdf5(const System& sys, const std::string& path, const Units& units = {},
                         const SnapshotFiles* part = nullptr);

}  // namespace partix
