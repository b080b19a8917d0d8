#include "partix/io/csv.hpp"

#include <charconv>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "atomic_file.hpp"
#include "partix/core/error.hpp"

namespace partix {

namespace {

// Closes a temporary file and renames it to its real name, or removes it
// when any write (ok), the close or the rename failed: a file on disk under
// its real name is always whole, and no temporary is left behind.
void finish_temporary(std::FILE* f, bool ok, const std::string& tmp, const std::string& path) {
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw OutputError(path + ": write failed (disk full?)");
  }
  detail::commit_temporary(tmp, path);
}

}  // namespace

void append_number(std::string& out, double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

DiagnosticsWriter::DiagnosticsWriter(const std::string& path, bool append) : path_(path), header_written_(append) {
  f_ = std::fopen(path.c_str(), append ? "a" : "w");
  if (!f_) throw OutputError(path + ": cannot open for writing");
}

DiagnosticsWriter::~DiagnosticsWriter() {
  if (f_) std::fclose(f_);
}

void DiagnosticsWriter::close() {
  std::FILE* f = f_;
  f_ = nullptr;
  if (f && std::fclose(f) != 0) throw OutputError(path_ + ": write failed (disk full?)");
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
  // Flushed per row: a run stopped by a non-finite state keeps every row
  // up to the last good step. A full disk shows here, not at exit.
  if (std::fputs(line.c_str(), f_) < 0 || std::fflush(f_) != 0)
    throw OutputError(path_ + ": write failed (disk full?)");
}

void write_snapshot_csv(const System& sys, const std::string& path) {
  const ParticleStore& s = sys.store();
  const std::size_t st = s.stride();
  // Every allocated attribute, in id order, under its registered column
  // names; the id first.
  std::vector<Attr> attrs;
  for (Attr a : s.attributes())
    if (a != Attr::Id) attrs.push_back(a);
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw OutputError(tmp + ": cannot open for writing");
  std::string buf = "id";
  for (Attr a : attrs) {
    const AttrInfo& info = attr_info(a);
    for (int c = 0; c < info.components; ++c) (buf += ',') += info.columns[static_cast<std::size_t>(c)];
  }
  // Spinning spheres: omega follows the velocity in the store's state.
  if (s.spin()) buf += ",wx,wy,wz";
  buf += '\n';
  bool ok = true;
  for (std::size_t i = 0; i < s.size(); ++i) {
    buf += std::to_string(s.ids()[i]);
    for (Attr a : attrs) {
      const AttrInfo& info = attr_info(a);
      for (int c = 0; c < info.components; ++c) {
        buf += ',';
        const std::size_t k = static_cast<std::size_t>(c) * st + i;
        switch (info.type) {
          case AttrType::F64:
            append_number(buf, s.scalar(a)[k]);
            break;
          case AttrType::U64:
            buf += std::to_string(reinterpret_cast<const std::uint64_t*>(s.scalar(a))[k]);
            break;
          case AttrType::U8:
            buf += std::to_string(static_cast<unsigned>(s.flags(a)[k]));
            break;
        }
      }
    }
    if (s.spin())
      for (int c = 0; c < 3; ++c) {
        buf += ',';
        append_number(buf, s.angular_velocity()[static_cast<std::size_t>(c) * st + i]);
      }
    buf += '\n';
    if (buf.size() > (1u << 20)) {
      ok = ok && std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
      buf.clear();
    }
  }
  ok = ok && std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
  finish_temporary(f, ok, tmp, path);
}

void write_file_whole(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw OutputError(path + ": cannot open for writing");
  finish_temporary(f, std::fwrite(text.data(), 1, text.size(), f) == text.size(), tmp, path);
}

}  // namespace partix
