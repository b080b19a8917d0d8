#include "partix/io/csv.hpp"

#include <charconv>
#include <filesystem>
#include <stdexcept>

namespace partix {

void append_number(std::string& out, double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

DiagnosticsWriter::DiagnosticsWriter(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(path + ": cannot open for writing");
}

DiagnosticsWriter::~DiagnosticsWriter() {
  if (f_) std::fclose(f_);
}

void DiagnosticsWriter::write(const Diagnostics& d) {
  // The header waits for the first row: kernels' measures add columns.
  if (!header_written_) {
    std::string header = "step,time,n,kinetic,potential,energy,px,py,pz,lx,ly,lz";
    for (const auto& [name, value] : d.extra) header += "," + name;
    std::fputs((header + "\n").c_str(), f_);
    header_written_ = true;
  }
  std::string line = std::to_string(d.step);
  const double values[] = {d.time,
                           static_cast<double>(d.n),
                           d.kinetic,
                           d.potential,
                           d.energy(),
                           d.momentum.x,
                           d.momentum.y,
                           d.momentum.z,
                           d.angular_momentum.x,
                           d.angular_momentum.y,
                           d.angular_momentum.z};
  for (double v : values) {
    line += ',';
    append_number(line, v);
  }
  for (const auto& [name, v] : d.extra) {
    line += ',';
    append_number(line, v);
  }
  line += '\n';
  if (std::fputs(line.c_str(), f_) < 0) throw std::runtime_error(path_ + ": write failed");
  // Flushed per row: a run stopped by a non-finite state keeps every row
  // up to the last good step.
  std::fflush(f_);
}

void write_snapshot_csv(const System& sys, const std::string& path) {
  const ParticleStore& s = sys.store();
  const bool mass = s.has(Attr::Mass), radius = s.has(Attr::Radius);
  const std::size_t st = s.stride();
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw std::runtime_error(tmp + ": cannot open for writing");
  std::string buf = "id,x,y,z,vx,vy,vz,ax,ay,az";
  if (mass) buf += ",mass";
  if (radius) buf += ",radius";
  buf += '\n';
  const Attr vecs[3] = {Attr::Position, Attr::Velocity, Attr::Acceleration};
  for (std::size_t i = 0; i < s.size(); ++i) {
    buf += std::to_string(s.ids()[i]);
    for (Attr a : vecs)
      for (int c = 0; c < 3; ++c) {
        buf += ',';
        append_number(buf, s.vec(a)[c * st + i]);
      }
    if (mass) buf += ',', append_number(buf, s.scalar(Attr::Mass)[i]);
    if (radius) buf += ',', append_number(buf, s.scalar(Attr::Radius)[i]);
    buf += '\n';
    if (buf.size() > (1u << 20)) {
      std::fwrite(buf.data(), 1, buf.size(), f);
      buf.clear();
    }
  }
  const bool ok = std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error(tmp + ": write failed");
  std::filesystem::rename(tmp, path);
}

}  // namespace partix
