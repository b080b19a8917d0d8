#include "partix/io/svg_plan.hpp"

#include <pugixml.hpp>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace partix {
namespace {

using Affine = std::array<double, 6>;  // x' = a x + c y + e, y' = b x + d y + f (SVG's matrix order)

Affine compose(const Affine& m, const Affine& n) {  // m after n
  return {m[0] * n[0] + m[2] * n[1], m[1] * n[0] + m[3] * n[1],        m[0] * n[2] + m[2] * n[3],
          m[1] * n[2] + m[3] * n[3], m[0] * n[4] + m[2] * n[5] + m[4], m[1] * n[4] + m[3] * n[5] + m[5]};
}

struct Reader {
  std::string path;
  double scale;
  double flip = 0.0;  // top + height of the drawing
  Plan plan{};
  std::string text{};  // the file, for line numbers

  [[noreturn]] void fail(const pugi::xml_node& e, const std::string& what) const {
    std::string where = path;
    if (e) {
      const std::ptrdiff_t off = e.offset_debug();
      if (off >= 0) {
        long line = 1;
        for (std::ptrdiff_t k = 0; k < off && k < static_cast<std::ptrdiff_t>(text.size()); ++k)
          line += text[static_cast<std::size_t>(k)] == '\n';
        where += ":" + std::to_string(line);
      }
      where += ": <" + std::string(e.name()) + ">";
      if (const char* id = e.attribute("id").value(); *id) where += " id=\"" + std::string(id) + "\"";
    }
    throw std::runtime_error(where + ": " + what);
  }

  static std::vector<double> numbers(const char* s, bool& ok) {
    std::vector<double> out;
    ok = true;
    while (*s) {
      while (*s && (std::isspace(static_cast<unsigned char>(*s)) || *s == ',')) ++s;
      if (!*s) break;
      char* end = nullptr;
      const double v = std::strtod(s, &end);
      if (end == s || !std::isfinite(v)) {
        ok = false;
        return out;
      }
      out.push_back(v);
      s = end;
    }
    return out;
  }

  double length(const pugi::xml_node& e, const char* name, bool required) const {
    const pugi::xml_attribute a = e.attribute(name);
    if (!a) {
      if (required) fail(e, std::string("expected attribute ") + name);
      return 0.0;
    }
    char* end = nullptr;
    const double v = std::strtod(a.value(), &end);
    if (end == a.value() || !std::isfinite(v)) fail(e, std::string("attribute ") + name + " is not a number");
    while (*end == ' ') ++end;
    if (*end && std::string(end) != "px")
      fail(e, std::string("attribute ") + name + " has unit '" + end + "'; expected plain user units (or px)");
    return v;
  }

  Affine transform_of(const pugi::xml_node& e, const Affine& parent) const {
    const char* t = e.attribute("transform").value();
    Affine m = parent;
    std::string s(t);
    std::size_t pos = 0;
    while (true) {
      while (pos < s.size() && (std::isspace(static_cast<unsigned char>(s[pos])) || s[pos] == ',')) ++pos;
      if (pos >= s.size()) break;
      const std::size_t open = s.find('(', pos), close = s.find(')', pos);
      if (open == std::string::npos || close == std::string::npos || close < open)
        fail(e, "malformed transform '" + s + "'");
      std::string name = s.substr(pos, open - pos);
      while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
      bool ok = true;
      const std::vector<double> a = numbers(s.substr(open + 1, close - open - 1).c_str(), ok);
      if (!ok) fail(e, "malformed transform '" + s + "'");
      Affine n{1, 0, 0, 1, 0, 0};
      if (name == "matrix" && a.size() == 6) {
        n = {a[0], a[1], a[2], a[3], a[4], a[5]};
      } else if (name == "translate" && (a.size() == 1 || a.size() == 2)) {
        n = {1, 0, 0, 1, a[0], a.size() == 2 ? a[1] : 0.0};
      } else if (name == "scale" && (a.size() == 1 || a.size() == 2)) {
        n = {a[0], 0, 0, a.size() == 2 ? a[1] : a[0], 0, 0};
      } else if (name == "rotate" && (a.size() == 1 || a.size() == 3)) {
        const double r = a[0] * std::numbers::pi / 180.0, c = std::cos(r), sn = std::sin(r);
        const Affine rot{c, sn, -sn, c, 0, 0};
        if (a.size() == 3) {
          n = compose(compose(Affine{1, 0, 0, 1, a[1], a[2]}, rot), Affine{1, 0, 0, 1, -a[1], -a[2]});
        } else {
          n = rot;
        }
      } else {
        fail(e, "unsupported transform '" + name + "' with " + std::to_string(a.size()) +
                    " arguments (expected matrix, translate, scale or rotate)");
      }
      m = compose(m, n);
      pos = close + 1;
    }
    return m;
  }

  void emit(const pugi::xml_node& e, const Affine& m, const std::vector<double>& xy, bool closed) {
    // A point repeated (a closed shape that ends on its start before Z, as
    // CAD exports write them) draws no segment.
    std::vector<double> out;
    for (std::size_t k = 0; k + 1 < xy.size(); k += 2) {
      const double x = m[0] * xy[k] + m[2] * xy[k + 1] + m[4], y = m[1] * xy[k] + m[3] * xy[k + 1] + m[5];
      const double px = scale * x, py = scale * (flip - y);
      if (!std::isfinite(px) || !std::isfinite(py)) fail(e, "a coordinate is not finite after its transform");
      if (out.size() >= 2 && out[out.size() - 2] == px && out.back() == py) continue;
      out.push_back(px);
      out.push_back(py);
    }
    if (closed && out.size() >= 4 && out[0] == out[out.size() - 2] && out[1] == out.back()) out.resize(out.size() - 2);
    if (out.size() < 4) return;  // a single point
    const std::string id = e.attribute("id").value(), cls = e.attribute("class").value();
    if (id.rfind("door", 0) == 0 || cls.rfind("door", 0) == 0) {
      if (out.size() != 4) fail(e, "a door must be one straight segment (a <line> or a two-point path)");
      plan.doors.push_back(
          {id.empty() ? "door" + std::to_string(plan.doors.size()) : id, {out[0], out[1], out[2], out[3]}});
      return;
    }
    if (id.rfind("exit", 0) == 0 || cls.rfind("exit", 0) == 0) {
      if (out.size() != 4) fail(e, "an exit must be one straight segment (a <line> or a two-point path)");
      plan.exits.push_back(
          {id.empty() ? "exit" + std::to_string(plan.exits.size()) : id, {out[0], out[1], out[2], out[3]}});
      return;
    }
    plan.add_polyline(out, closed);
  }

  // A path of straight segments; each subpath becomes one polyline.
  void path_element(const pugi::xml_node& e, const Affine& m) {
    const std::string d = e.attribute("d").value();
    std::size_t pos = 0;
    char cmd = 0;
    double cx = 0, cy = 0, sx = 0, sy = 0;
    std::vector<double> cur;
    auto flush = [&](bool closed) {
      if (cur.size() >= 4) emit(e, m, cur, closed);
      cur.clear();
    };
    auto number = [&](double& v) {
      while (pos < d.size() && (std::isspace(static_cast<unsigned char>(d[pos])) || d[pos] == ',')) ++pos;
      char* end = nullptr;
      v = std::strtod(d.c_str() + pos, &end);
      if (end == d.c_str() + pos || !std::isfinite(v))
        fail(e, "malformed path data near character " + std::to_string(pos));
      pos = static_cast<std::size_t>(end - d.c_str());
    };
    while (true) {
      while (pos < d.size() && (std::isspace(static_cast<unsigned char>(d[pos])) || d[pos] == ',')) ++pos;
      if (pos >= d.size()) break;
      if (std::isalpha(static_cast<unsigned char>(d[pos]))) {
        cmd = d[pos++];
        if (cmd == 'Z' || cmd == 'z') {
          cx = sx;
          cy = sy;
          flush(true);
          cur = {};
          cmd = 0;  // a command must follow
          continue;
        }
        if (std::string("MmLlHhVv").find(cmd) == std::string::npos)
          fail(e, std::string("path command '") + cmd +
                      "' draws a curve; walls must be straight (convert curves to line segments)");
      } else if (cmd == 0) {
        fail(e, "expected a path command (M, L, H, V or Z) near character " + std::to_string(pos));
      }
      const bool rel = std::islower(static_cast<unsigned char>(cmd));
      double x = cx, y = cy;
      switch (std::tolower(static_cast<unsigned char>(cmd))) {
        case 'm':
        case 'l': {
          double a = 0, b = 0;
          number(a);
          number(b);
          x = rel ? cx + a : a;
          y = rel ? cy + b : b;
          break;
        }
        case 'h': {
          double a = 0;
          number(a);
          x = rel ? cx + a : a;
          break;
        }
        default: {
          double b = 0;
          number(b);
          y = rel ? cy + b : b;
        }
      }
      if (cmd == 'M' || cmd == 'm') {
        flush(false);
        sx = x;
        sy = y;
        cmd = rel ? 'l' : 'L';  // further pairs are line-tos
        cur = {x, y};
      } else {
        if (cur.empty()) cur = {cx, cy};
        cur.push_back(x);
        cur.push_back(y);
      }
      cx = x;
      cy = y;
    }
    flush(false);
  }

  void element(const pugi::xml_node& e, const Affine& parent) {
    const std::string tag = e.name(), id = e.attribute("id").value(), cls = e.attribute("class").value();
    if (id.rfind("ignore", 0) == 0 || cls.rfind("ignore", 0) == 0) return;
    const Affine m = transform_of(e, parent);
    bool ok = true;
    if (tag == "g" || tag == "svg" || tag == "a") {
      for (const pugi::xml_node& c : e.children())
        if (c.type() == pugi::node_element) element(c, m);
    } else if (tag == "line") {
      emit(e, m, {length(e, "x1", false), length(e, "y1", false), length(e, "x2", false), length(e, "y2", false)},
           false);
    } else if (tag == "polyline" || tag == "polygon") {
      const std::vector<double> xy = numbers(e.attribute("points").value(), ok);
      if (!ok || xy.size() % 2 != 0 || xy.size() < 4) fail(e, "expected points as at least two x,y pairs");
      emit(e, m, xy, tag == "polygon");
    } else if (tag == "rect") {
      const double x = length(e, "x", false), y = length(e, "y", false), w = length(e, "width", true),
                   h = length(e, "height", true);
      if (!(w > 0.0 && h > 0.0)) fail(e, "expected width and height > 0");
      emit(e, m, {x, y, x + w, y, x + w, y + h, x, y + h}, true);
    } else if (tag == "path") {
      path_element(e, m);
    } else if (tag == "circle" || tag == "ellipse") {
      fail(e, "curved shapes are not walls; draw columns as polygons");
    }
    // Anything else (text, title, defs, metadata, style) draws no wall.
  }
};

}  // namespace

Plan load_svg_plan(const std::string& path, double scale) {
  if (!(scale > 0.0)) throw std::invalid_argument("svg scale must be > 0");
  Reader r{path, scale};
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the plan");
  std::ostringstream ss;
  ss << in.rdbuf();
  r.text = ss.str();
  pugi::xml_document doc;
  const pugi::xml_parse_result res = doc.load_buffer(r.text.data(), r.text.size());
  if (!res) {
    long line = 1;
    for (std::ptrdiff_t k = 0; k < res.offset && k < static_cast<std::ptrdiff_t>(r.text.size()); ++k)
      line += r.text[static_cast<std::size_t>(k)] == '\n';
    throw std::runtime_error(path + ":" + std::to_string(line) + ": malformed SVG: " + res.description());
  }
  const pugi::xml_node root = doc.child("svg");
  if (!root) throw std::runtime_error(path + ": not an SVG drawing (no <svg> root element)");
  bool ok = true;
  if (const char* vb = root.attribute("viewBox").value(); *vb) {
    const std::vector<double> v = Reader::numbers(vb, ok);
    if (!ok || v.size() != 4) r.fail(root, "expected viewBox as four numbers");
    r.flip = v[1] + v[3];
  } else {
    r.flip = r.length(root, "height", false);
  }
  r.element(root, Affine{1, 0, 0, 1, 0, 0});
  if (r.plan.walls.empty() && r.plan.exits.empty())
    throw std::runtime_error(path + ": the drawing has no walls or exits");
  return r.plan;
}

}  // namespace partix
