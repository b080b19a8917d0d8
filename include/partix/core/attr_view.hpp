#pragma once
/// \file
/// AttrView: typed access to one attribute of a ParticleStore without
/// knowing its layout. view(i, c) is component c of particle i; each
/// component is also one contiguous span (the store is a structure of
/// arrays). A view holds raw pointers: it is valid until the store next
/// adds, removes or reorders particles, or a step commits (the position and
/// velocity blocks are swapped then); ParticleStore::layout_version() tells
/// a holder whether that happened.
#include <cstddef>
#include <cstdint>
#include <span>

namespace partix {

template <class T>
class AttrView {
 public:
  AttrView() = default;
  AttrView(T* data, std::size_t stride, std::size_t size, int components, std::uint64_t version)
      : data_(data), stride_(stride), size_(size), components_(components), version_(version) {}

  std::size_t size() const { return size_; }
  int components() const { return components_; }
  /// The store's layout version this view was taken at.
  std::uint64_t version() const { return version_; }
  T& operator()(std::size_t i, int c = 0) const { return data_[static_cast<std::size_t>(c) * stride_ + i]; }
  /// Component c of every particle, contiguous.
  std::span<T> component(int c) const { return {data_ + static_cast<std::size_t>(c) * stride_, size_}; }

 private:
  T* data_ = nullptr;
  std::size_t stride_ = 0;
  std::size_t size_ = 0;
  int components_ = 0;
  std::uint64_t version_ = 0;
};

}  // namespace partix
