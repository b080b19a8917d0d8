#pragma once
/// \file
/// Writes what the kernels leave for the run folder (ForceKernel::outputs):
/// each table as `<name>.csv`, each map as `<name>.csv` (x, y of the cell
/// centre and the value) and as a heat map `<name>.png` with the map's
/// lines (a plan's walls) drawn over it. Every file goes through a
/// temporary name, renamed when whole.
#include <string>
#include <vector>

namespace partix {

class System;
struct KernelMap;
struct Image;

/// Returns the names of the files written. Throws OutputError.
std::vector<std::string> write_kernel_outputs(const System& sys, const std::string& dir);

/// The heat map: cells coloured from black (0) through purple and orange
/// to pale yellow (scale_max, or the largest value), north up, at least
/// 2 pixels per cell and otherwise at most 2048 pixels along the longer
/// side; lines in light grey.
Image heat_map(const KernelMap& m);

}  // namespace partix
