#pragma once
/// The SoA column type and its padding: what the state and the neighbour list are made of,
/// without the SIMD headers (core/simd/wide.hpp has those), so that a file which sees the World
/// or a scene compiles no intrinsics.
#include <cstddef>
#include <new>
#include <vector>

namespace dem {

/// Every SoA column is padded to a multiple of this many elements (inert padding lanes).
inline constexpr std::size_t kPadding = 16;
/// Alignment of every SoA column in bytes (one cache line, enough for AVX-512).
inline constexpr std::size_t kAlignment = 64;

/// Allocates on kAlignment-byte boundaries (aligned loads of a column's registers).
template <class T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{kAlignment})); }
  void deallocate(T* p, std::size_t) { ::operator delete (p, std::align_val_t{kAlignment}); }
  template <class U>
  bool operator==(const AlignedAllocator<U>&) const {
    return true;
  }
};

/// An aligned, SIMD-padded column of one quantity.
template <class T>
using Column = std::vector<T, AlignedAllocator<T>>;

/// Frees a vector's memory (clear() keeps the capacity): for buffers rebuilt from scratch.
template <class V>
inline void releaseMemory(V& v) {
  V().swap(v);
}

/// Rounds n up to the column padding.
constexpr std::size_t padded(std::size_t n) { return (n + kPadding - 1) / kPadding * kPadding; }

}  // namespace dem
