#include "partix/scene/fills.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "partix/core/parallel.hpp"
#include "partix/core/particle_store.hpp"
#include "partix/core/rng.hpp"
#include "partix/plugin/keys.hpp"

namespace partix {
namespace {

// A distribution clipped to [lo, hi] is resampled; the reader refuses
// clips that would make this loop long (see read_distribution).
constexpr int kMaxDraws = 1000;

double draw(const AttributeFill& f, Rng& rng) {
  switch (f.kind) {
    case FillKind::Uniform:
      return rng.uniform(f.a, f.b);
    case FillKind::Normal:
      return f.a + f.b * rng.normal();
    case FillKind::LogNormal:
      return f.a * std::exp(f.b * rng.normal());
    case FillKind::Constant:
    case FillKind::Cycle:
      break;
  }
  return f.values.empty() ? 0.0 : f.values.front();
}

}  // namespace

double AttributeFill::value(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) const {
  if (kind == FillKind::Constant) return values.front();
  if (kind == FillKind::Cycle) return values[index % values.size()];
  Rng rng(seed, stream, index);
  for (int k = 0; k < kMaxDraws; ++k) {
    const double v = draw(*this, rng);
    if (v >= lo && v <= hi) return v;
  }
  return std::clamp(draw(*this, rng), lo, hi);
}

double AttributeFill::min_value() const {
  switch (kind) {
    case FillKind::Constant:
    case FillKind::Cycle:
      return *std::min_element(values.begin(), values.end());
    case FillKind::Uniform:
      return std::max(a, lo);
    case FillKind::Normal:
    case FillKind::LogNormal:
      return kind == FillKind::LogNormal ? std::max(0.0, lo) : lo;
  }
  return lo;
}

double AttributeFill::max_value() const {
  switch (kind) {
    case FillKind::Constant:
    case FillKind::Cycle:
      return *std::max_element(values.begin(), values.end());
    case FillKind::Uniform:
      return std::min(b, hi);
    case FillKind::Normal:
    case FillKind::LogNormal:
      return hi;
  }
  return hi;
}

void apply_fills(const std::vector<AttributeFill>& fills, ParticleStore& store, std::size_t first, std::size_t count,
                 std::uint64_t seed, std::uint64_t stream) {
  for (std::size_t k = 0; k < fills.size(); ++k) {
    const AttributeFill& f = fills[k];
    double* out = store.scalar(f.attr) + first;
    const std::uint64_t s = stream + k;
    parallel_for(count, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) out[i] = f.value(seed, s, i);
    });
  }
}

namespace {

std::string settable_names() {
  std::string names;
  for (int k = 0; k < attr_count(); ++k) {
    const AttrInfo& i = attr_info(static_cast<Attr>(k));
    if (i.scene_values) names += (names.empty() ? "" : ", ") + std::string(i.name);
  }
  return names;
}

void check_value(Keys& t, std::string_view key, double v, const AttrInfo& info) {
  if (!std::isfinite(v) || (info.positive && !(v > 0.0)))
    t.reject(key,
             std::string("expected ") + (info.positive ? "values > 0" : "finite values") + ", got " + format_number(v));
}

AttributeFill read_distribution(Keys& t, std::string_view key, Attr a) {
  const AttrInfo& info = attr_info(a);
  const std::unique_ptr<Keys> d = t.table(key);
  AttributeFill f{.attr = a};
  const std::string kind = d->require_choice("distribution", {"uniform", "normal", "lognormal"});
  if (kind == "uniform") {
    f.kind = FillKind::Uniform;
    f.a = d->require_number("min");
    f.b = d->require_number("max", Range{f.a, 1e308, true, false});
    check_value(*d, "min", f.a, info);
  } else {
    f.kind = kind == "normal" ? FillKind::Normal : FillKind::LogNormal;
    if (kind == "normal") {
      f.a = d->require_number("mean");
      f.b = d->require_number("sd", kPositive);
    } else {
      f.a = d->require_number("median", kPositive);
      f.b = d->require_number("sigma", kPositive);
    }
    if (auto lo = d->maybe_number("min")) f.lo = *lo;
    if (auto hi = d->maybe_number("max", Range{f.lo, 1e308, true, false})) f.hi = *hi;
    if (info.positive && !(f.lo > 0.0) && kind == "normal")
      d->reject("min", "a normal distribution of " + std::string(info.name) + " (values > 0) needs min > 0");
    // The clip must keep a fair share of the distribution, so resampling
    // ends quickly: at least 1% of draws inside [min, max].
    Rng probe(0, rng_stream(RngDomain::Test, 0), 0);
    int inside = 0;
    for (int k = 0; k < 2000; ++k) {
      const double v = draw(f, probe);
      inside += v >= f.lo && v <= f.hi;
    }
    if (inside < 20) d->reject("min", "[min, max] keeps less than 1% of the distribution");
  }
  d->finish();
  return f;
}

}  // namespace

std::vector<AttributeFill> read_fills(Keys& parent) {
  std::vector<AttributeFill> out;
  const std::unique_ptr<Keys> t = parent.table("set");
  if (!t) return out;
  for (const std::string& name : t->present_keys()) {
    const std::optional<Attr> a = find_attribute(name);
    if (!a || !attr_info(*a).scene_values || attr_info(*a).components != 1 || attr_info(*a).type != AttrType::F64)
      t->reject(name, "not an attribute a scene may set per particle (expected one of: " + settable_names() + ")");
    const AttrInfo& info = attr_info(*a);
    switch (t->kind(name)) {
      case KeyKind::Number: {
        const double v = *t->maybe_number(name);
        check_value(*t, name, v, info);
        out.push_back(AttributeFill::constant(*a, v));
        break;
      }
      case KeyKind::Array: {
        std::vector<double> v = *t->maybe_numbers(name);
        if (v.empty()) t->reject(name, "expected a non-empty array of numbers (cycled by particle)");
        for (double x : v) check_value(*t, name, x, info);
        out.push_back(AttributeFill::cycle(*a, std::move(v)));
        break;
      }
      case KeyKind::Table:
        out.push_back(read_distribution(*t, name, *a));
        break;
      default:
        t->reject(name, "expected a number, an array of numbers (cycled by particle), or a table with distribution");
    }
  }
  t->finish();
  return out;
}

}  // namespace partix
