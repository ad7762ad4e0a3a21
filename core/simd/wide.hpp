#pragma once
/// The only place that names an xsimd architecture. Kernels are templates over `float`
/// (the reference) or `Wide<float>`; a scalar build (DEM_SIMD_SCALAR) makes both the same.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <xsimd/xsimd.hpp>

namespace dem {

/// Every SoA column is padded to a multiple of this many elements (inert padding lanes).
inline constexpr std::size_t kPadding = 16;
/// Alignment of every SoA column in bytes (one cache line, enough for AVX-512).
inline constexpr std::size_t kAlignment = 64;

/// An aligned, SIMD-padded column of one quantity.
template <class T>
using Column = std::vector<T, xsimd::aligned_allocator<T, kAlignment>>;

/// Frees a vector's memory (clear() keeps the capacity): for buffers rebuilt from scratch.
template <class V>
inline void releaseMemory(V& v) {
  V().swap(v);
}

/// Rounds n up to the column padding.
constexpr std::size_t padded(std::size_t n) { return (n + kPadding - 1) / kPadding * kPadding; }

#if defined(DEM_SIMD_SCALAR)
/// Scalar build: one lane.
struct Arch {
  static constexpr const char* name() { return "scalar"; }
};
template <class T>
using Wide = T;
inline constexpr std::size_t kLanes = 1;
#else
/// The architecture chosen at build time (-march, see DEM_SIMD_ARCH).
using Arch = xsimd::default_arch;
/// A SIMD register of T for Arch.
template <class T>
using Wide = xsimd::batch<T, Arch>;
/// Lanes of a Wide<float>.
inline constexpr std::size_t kLanes = Wide<float>::size;
#endif
static_assert(kPadding % kLanes == 0, "padding must be a whole number of SIMD registers");

/// Name of the architecture the kernels were compiled for ("avx512bw", "avx2", "sse2", "scalar").
inline const char* archName() { return Arch::name(); }

}  // namespace dem
