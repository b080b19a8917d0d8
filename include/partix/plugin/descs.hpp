#pragma once
/// \file
/// Descriptions of plug-in instances, as a scene lists them: each holds one
/// plug-in's own parameter struct by value behind a small interface, so a
/// scene mixes any kernels, generators, colliders and emitter shapes, those
/// a host registers included. A C++ host writes
///   scene.forces.push_back(partix::GravityDesc{.theta = 0.5});
/// and a scene file reaches the same struct through the plug-in's reader.
///
/// What a parameter struct D provides, by kind (optional members in []):
///   force kernel:  static constexpr std::string_view kType;
///                  std::unique_ptr<ForceKernel> build(BuildContext&) const;
///                  [AttrSet attributes() const]  allocated before any particle is placed
///                  [void check(const SceneDesc&, Keys&) const]  whole-scene validation
///   generator:     kType; std::size_t particles() const;  how many it places
///                  void masses(const SceneDesc&, std::vector<double>&) const;  every per-particle mass it places
///                  void place(PlaceContext&) const;
///                  [attributes()], [check()]
///   collider:      kType; std::unique_ptr<Collider> build() const;
///   emitter shape: kType; Vec3 sample(Rng&, const Vec3& axis) const;  a point of the shape
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <type_traits>
#include <typeinfo>
#include <vector>

#include "partix/core/attributes.hpp"
#include "partix/core/rng.hpp"
#include "partix/core/vec3.hpp"
#include "partix/forces/force_kernel.hpp"
#include "partix/scene/fills.hpp"
#include "partix/system/collider.hpp"

namespace partix {

class System;
class Keys;
class ParticleStore;
struct SceneDesc;
struct Spring;

/// What a force description's build() may use.
struct BuildContext {
  System& system;          ///< particles already placed; kernels added so far
  const SceneDesc& scene;  ///< the whole scene (seed, other descriptions)
};

/// What a generator's place() may use. Particles are appended to the store,
/// whose attributes (every plug-in's) are allocated before any is placed.
struct PlaceContext {
  ParticleStore& store;
  const SceneDesc& scene;
  std::uint64_t seed;            ///< the scene's seed
  std::uint64_t stream;          ///< this generator's first random stream (64 are its own)
  double uniform_radius;         ///< the scene's [particles] radius (0: none)
  std::vector<Spring>& springs;  ///< bonds it creates: one springs kernel serves every generator
  /// Appends one particle; mass and radius fall back to the uniform values.
  std::size_t place(const Vec3& x, const Vec3& v, std::optional<double> mass = {}, std::optional<double> radius = {},
                    bool pinned = false);
};

namespace detail {

/// Value semantics (copies clone) over a polymorphic model.
template <class Model>
class Holder {
 public:
  Holder() = default;
  explicit Holder(std::unique_ptr<Model> p) : p_(std::move(p)) {}
  Holder(const Holder& o) : p_(o.p_ ? o.p_->clone() : nullptr) {}
  Holder& operator=(const Holder& o) {
    if (this != &o) p_ = o.p_ ? o.p_->clone() : nullptr;
    return *this;
  }
  Holder(Holder&&) noexcept = default;
  Holder& operator=(Holder&&) noexcept = default;
  Model* get() const { return p_.get(); }

 private:
  std::unique_ptr<Model> p_;
};

template <class Model>
struct ModelBase {
  virtual ~ModelBase() = default;
  virtual std::unique_ptr<Model> clone() const = 0;
  virtual std::string_view type() const = 0;
  virtual const std::type_info& info() const = 0;
};

/// The parameter struct and what every model reports of it.
template <class Model, class D>
struct ModelOf : Model {
  explicit ModelOf(D v) : d(std::move(v)) {}
  std::string_view type() const override { return D::kType; }
  const std::type_info& info() const override { return typeid(D); }
  D d;
};

/// A description of kind Model: constructible from any parameter struct D
/// for which Impl<D> compiles, with typed access to it.
template <class Model, template <class> class Impl>
class Desc {
 public:
  template <class D>
  requires(!std::is_base_of_v<Desc, std::decay_t<D>>) Desc(D d) : h_(std::make_unique<Impl<D>>(std::move(d))) {}
  /// The plug-in's scene name.
  std::string_view type() const { return h_.get()->type(); }
  /// The parameter struct if it is a D, else nullptr.
  template <class D>
  const D* get_if() const {
    return h_.get()->info() == typeid(D) ? &static_cast<const Impl<D>*>(h_.get())->d : nullptr;
  }
  template <class D>
  D* get_if() {
    return h_.get()->info() == typeid(D) ? &static_cast<Impl<D>*>(h_.get())->d : nullptr;
  }

 protected:
  const Model& model() const { return *h_.get(); }

 private:
  Holder<Model> h_;
};

struct ForceModel : ModelBase<ForceModel> {
  virtual std::unique_ptr<ForceKernel> build(BuildContext& c) const = 0;
  virtual AttrSet attributes() const = 0;
  virtual void check(const SceneDesc& s, Keys& k) const = 0;
};
template <class D>
struct ForceImpl final : ModelOf<ForceModel, D> {
  using ModelOf<ForceModel, D>::ModelOf;
  std::unique_ptr<ForceModel> clone() const override { return std::make_unique<ForceImpl>(*this); }
  std::unique_ptr<ForceKernel> build(BuildContext& c) const override { return this->d.build(c); }
  AttrSet attributes() const override {
    if constexpr (requires(const D& x) { x.attributes(); })
      return this->d.attributes();
    else
      return {};
  }
  void check(const SceneDesc& s, Keys& k) const override {
    if constexpr (requires(const D& x) { x.check(s, k); }) this->d.check(s, k);
  }
};

struct GeneratorModel : ModelBase<GeneratorModel> {
  virtual std::size_t particles() const = 0;
  virtual void masses(const SceneDesc& s, std::vector<double>& out) const = 0;
  virtual void place(PlaceContext& c) const = 0;
  virtual AttrSet attributes() const = 0;
  virtual void check(const SceneDesc& s, Keys& k) const = 0;
};
template <class D>
struct GeneratorImpl final : ModelOf<GeneratorModel, D> {
  using ModelOf<GeneratorModel, D>::ModelOf;
  std::unique_ptr<GeneratorModel> clone() const override { return std::make_unique<GeneratorImpl>(*this); }
  std::size_t particles() const override { return this->d.particles(); }
  void masses(const SceneDesc& s, std::vector<double>& out) const override { this->d.masses(s, out); }
  void place(PlaceContext& c) const override { this->d.place(c); }
  AttrSet attributes() const override {
    if constexpr (requires(const D& x) { x.attributes(); })
      return this->d.attributes();
    else
      return {};
  }
  void check(const SceneDesc& s, Keys& k) const override {
    if constexpr (requires(const D& x) { x.check(s, k); }) this->d.check(s, k);
  }
};

struct ColliderModel : ModelBase<ColliderModel> {
  virtual std::unique_ptr<Collider> build() const = 0;
};
template <class D>
struct ColliderImpl final : ModelOf<ColliderModel, D> {
  using ModelOf<ColliderModel, D>::ModelOf;
  std::unique_ptr<ColliderModel> clone() const override { return std::make_unique<ColliderImpl>(*this); }
  std::unique_ptr<Collider> build() const override { return this->d.build(); }
};

struct ShapeModel : ModelBase<ShapeModel> {
  virtual Vec3 sample(Rng& rng, const Vec3& axis) const = 0;
};
template <class D>
struct ShapeImpl final : ModelOf<ShapeModel, D> {
  using ModelOf<ShapeModel, D>::ModelOf;
  std::unique_ptr<ShapeModel> clone() const override { return std::make_unique<ShapeImpl>(*this); }
  Vec3 sample(Rng& rng, const Vec3& axis) const override { return this->d.sample(rng, axis); }
};

}  // namespace detail

/// A force kernel of the scene ([[forces]]).
class ForceDesc : public detail::Desc<detail::ForceModel, detail::ForceImpl> {
 public:
  using Desc::Desc;
  std::unique_ptr<ForceKernel> build(BuildContext& c) const { return model().build(c); }
  AttrSet attributes() const { return model().attributes(); }
  void check(const SceneDesc& s, Keys& k) const { model().check(s, k); }
};

/// An initial-condition generator ([[generators]]).
class GeneratorDesc : public detail::Desc<detail::GeneratorModel, detail::GeneratorImpl> {
 public:
  using Desc::Desc;
  /// Per-particle values of attributes for the particles it places (the
  /// scene's `set` table), applied after place().
  std::vector<AttributeFill> set{};
  std::size_t particles() const { return model().particles(); }
  void masses(const SceneDesc& s, std::vector<double>& out) const { model().masses(s, out); }
  void place(PlaceContext& c) const { model().place(c); }
  AttrSet attributes() const { return model().attributes(); }
  void check(const SceneDesc& s, Keys& k) const { model().check(s, k); }
};

/// A collider ([[colliders]]).
class ColliderDesc : public detail::Desc<detail::ColliderModel, detail::ColliderImpl> {
 public:
  using Desc::Desc;
  std::unique_ptr<Collider> build() const { return model().build(); }
};

/// Where an emitter places its particles ([[emitters]] shape).
class EmitShapeDesc : public detail::Desc<detail::ShapeModel, detail::ShapeImpl> {
 public:
  using Desc::Desc;
  Vec3 sample(Rng& rng, const Vec3& axis) const { return model().sample(rng, axis); }
};

}  // namespace partix
