#pragma once
/// The only place that names an xsimd architecture. Kernels are templates over `float`
/// (the reference) or `Wide<float>`; a scalar build (DEM_SIMD_SCALAR) makes both the same.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <xsimd/xsimd.hpp>
#if !defined(DEM_SIMD_SCALAR)
#include <immintrin.h>
#endif

#include "core/state/column.hpp"

namespace dem {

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

/// Lane k of a comparison as bit k (xsimd 8.1 has no batch_bool::mask(); 9 added it): what
/// a loop that keeps the lanes passing a test (the neighbour build) walks with countr_zero.
inline std::uint32_t laneBits(bool m) { return m ? 1u : 0u; }
#if !defined(DEM_SIMD_SCALAR)
inline std::uint32_t laneBits(const xsimd::batch_bool<float, Arch>& m) {
#if defined(__AVX512F__)
  return static_cast<std::uint32_t>(static_cast<__mmask16>(m));
#elif defined(__AVX__)
  return static_cast<std::uint32_t>(_mm256_movemask_ps(m));
#else
  return static_cast<std::uint32_t>(_mm_movemask_ps(m));
#endif
}
#endif

/// Writes base + k for each set bit k of bits (bits < 2^kLanes) to out, ascending, and returns
/// how many. out must have room for kLanes whatever bits holds (AVX-512 stores a whole register).
/// AVX-512 compresses in a register: the bit-by-bit loop mispredicts on the 0-3 hits a row of
/// the neighbour build has (0.37 against 0.21 ms a build on the softened dryer).
inline std::size_t appendLaneIndices(std::uint32_t* out, std::uint32_t bits, std::uint32_t base) {
#if !defined(DEM_SIMD_SCALAR) && defined(__AVX512F__)
  static_assert(kLanes == 16, "one zmm of int32 per float register");
  const __m512i index = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(base)),
                                         _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
  _mm512_storeu_si512(out, _mm512_maskz_compress_epi32(static_cast<__mmask16>(bits), index));
  return static_cast<std::size_t>(std::popcount(bits));
#else
  std::size_t k = 0;
  for (; bits != 0; bits &= bits - 1) out[k++] = base + static_cast<std::uint32_t>(std::countr_zero(bits));
  return k;
#endif
}

}  // namespace dem
