#pragma once
/// \file
/// CSV outputs: diagnostics rows and particle snapshots, every value with 17
/// significant digits so that two runs compare bit for bit.
#include <cstdio>
#include <string>

#include "partix/system.hpp"

namespace partix {

/// Appends one row per call to DIR/diagnostics.csv (header on creation):
/// step, time, n, kinetic, potential, energy, px, py, pz, lx, ly, lz.
class DiagnosticsWriter {
 public:
  /// append: continue a resumed run's file (its header is there).
  explicit DiagnosticsWriter(const std::string& path, bool append = false);
  ~DiagnosticsWriter();
  DiagnosticsWriter(const DiagnosticsWriter&) = delete;
  DiagnosticsWriter& operator=(const DiagnosticsWriter&) = delete;
  /// Throws OutputError when a row cannot be written whole.
  void write(const Diagnostics& d);
  /// Closes the file, reporting a failed final write (the destructor cannot).
  void close();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  bool header_written_ = false;
};

/// Writes the id, then every allocated attribute under its registered column
/// names (x, y, z, vx, vy, vz, ax, ay, az, then mass, radius, ... where the
/// store has them). Written to a temporary name and renamed, so a snapshot
/// on disk is always whole. Throws OutputError.
void write_snapshot_csv(const System& sys, const std::string& path);

/// Writes text to path whole or not at all: under a temporary name, every
/// write and the close checked, then renamed (the temporary removed on
/// failure). Throws OutputError naming the file.
void write_file_whole(const std::string& path, const std::string& text);

/// Appends a number with 17 significant digits (shortest exact for doubles
/// is not needed; fixed precision keeps columns comparable).
void append_number(std::string& out, double v);

}  // namespace partix
