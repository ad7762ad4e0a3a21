#pragma once
/// Packed per-particle records that the SIMD contact kernel loads for a row of neighbours, and
/// the loads that turn kLanes records into one register per field (a transpose in registers).
///
/// Why records and not per-column gathers: on the development machine (Zen 5) a hardware gather
/// costs ~0.4 ns per fp32 element (issue 4's probes); a contact needs x, y, z, r, 1/m, u and w of
/// the partner, i.e. 11 gathers per row of 16 neighbours. Loading each partner's 32-byte record
/// and transposing 16 of them in registers was 2.6-4x faster in the probes.
///
/// Positions stay double in the record and the kernel subtracts in double, then rounds the
/// difference to fp32 exactly as the scalar reference does (README, Precision): the SIMD kernel
/// gives the reference's results bit for bit (tested), so the overlap keeps its digits.
#include <cstdint>
#include <type_traits>

#include "core/simd/wide.hpp"

#if !defined(DEM_SIMD_SCALAR) && defined(__AVX512F__)
#include <immintrin.h>
#define DEM_RECORDS_AVX512 1
#endif

namespace dem {

/// Position, radius and inverse mass of one particle: what every contact needs (32 bytes).
struct alignas(32) PairRecord {
  double x = 0, y = 0, z = 0;  // m (double: the difference is taken in double, README Precision)
  float radius = 0;            // m
  float invMass = 0;           // 1/kg
};
static_assert(sizeof(PairRecord) == 32);

/// Predicted velocity and angular velocity: what damping and friction need (32 bytes).
struct alignas(32) MotionRecord {
  float ux = 0, uy = 0, uz = 0;  // m/s
  float wx = 0, wy = 0, wz = 0;  // rad/s (0 without friction)
  float pad0 = 0, pad1 = 0;
};
static_assert(sizeof(MotionRecord) == 32);

// Lane helpers that make one kernel template serve float (the reference) and Wide<float>.
/// Lanes of T (1 for float).
template <class T>
struct LanesOf { static constexpr std::size_t value = T::size; };
template <>
struct LanesOf<float> { static constexpr std::size_t value = 1; };
/// A register of T from kLanes consecutive, aligned values (T = float: one value).
template <class T>
inline T loadLanes(const float* p) {
  if constexpr (std::is_same_v<T, float>) return *p;
  else return T::load_aligned(p);
}
template <class T>
inline void storeLanes(float* p, const T& v) {
  if constexpr (std::is_same_v<T, float>) *p = v;
  else v.store_aligned(p);
}
/// m ? a : b per lane.
inline float selectLanes(bool m, float a, float b) { return m ? a : b; }
template <class B, class T>
inline T selectLanes(const B& m, const T& a, const T& b) { return xsimd::select(m, a, b); }
inline bool anyLane(bool m) { return m; }
template <class B>
inline bool anyLane(const B& m) { return xsimd::any(m); }
/// Lane-wise max.
inline float maxWide(float a, float b) { return a > b ? a : b; }
template <class T>
inline T maxWide(const T& a, const T& b) { return xsimd::max(a, b); }
/// Largest lane (the order does not matter for max: thread- and lane-independent).
inline float maxLanes(float v) { return v; }
template <class T>
inline float maxLanes(const T& v) {
  alignas(64) float b[T::size];
  v.store_aligned(b);
  float m = b[0];
  for (std::size_t l = 1; l < T::size; ++l) m = b[l] > m ? b[l] : m;
  return m;
}
/// Sum of lanes holding small whole numbers (exact in fp32).
inline float sumLanes(float v) { return v; }
template <class T>
inline float sumLanes(const T& v) { return xsimd::hadd(v); }

/// For kLanes partners j = row[l]: d* = float(x_i - x_j) (difference in double, as the reference),
/// r_j and 1/m_j. xi/yi/zi point at the kLanes own particles' double positions.
template <class T>
inline void loadPair(const PairRecord* rec, const std::uint32_t* row, const double* xi, const double* yi,
                     const double* zi, T& dx, T& dy, T& dz, T& rj, T& imj) {
#if defined(DEM_RECORDS_AVX512)
  if constexpr (!std::is_same_v<T, float> && T::size == 16) {
    // Two groups of 8 partners. A_m = [record(m) | record(m+4)] as 4 doubles each; a 4x4
    // transpose of doubles per 256-bit half: unpack, then one two-source permute per field.
    const __m512i kLo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    const __m512i kHi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    __m256 fx[2], fy[2], fz[2];
    __m512 w[2];
    for (int g = 0; g < 2; ++g) {
      const std::uint32_t* r = row + 8 * g;
      auto ld = [&](int a, int b) {
        return _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(&rec[r[a]].x)), _mm256_load_pd(&rec[r[b]].x), 1);
      };
      __m512d a0 = ld(0, 4), a1 = ld(1, 5), a2 = ld(2, 6), a3 = ld(3, 7);
      __m512d t0 = _mm512_unpacklo_pd(a0, a1), t1 = _mm512_unpackhi_pd(a0, a1);
      __m512d t2 = _mm512_unpacklo_pd(a2, a3), t3 = _mm512_unpackhi_pd(a2, a3);
      __m512d X = _mm512_permutex2var_pd(t0, kLo, t2), Z = _mm512_permutex2var_pd(t0, kHi, t2);
      __m512d Y = _mm512_permutex2var_pd(t1, kLo, t3), W = _mm512_permutex2var_pd(t1, kHi, t3);
      // Difference in double, rounded to fp32 (round to nearest: the same as static_cast<float>).
      fx[g] = _mm512_cvtpd_ps(_mm512_sub_pd(_mm512_load_pd(xi + 8 * g), X));
      fy[g] = _mm512_cvtpd_ps(_mm512_sub_pd(_mm512_load_pd(yi + 8 * g), Y));
      fz[g] = _mm512_cvtpd_ps(_mm512_sub_pd(_mm512_load_pd(zi + 8 * g), Z));
      w[g] = _mm512_castpd_ps(W);  // (r, 1/m) pairs
    }
    auto join = [](__m256 lo, __m256 hi) {
      return _mm512_castpd_ps(_mm512_insertf64x4(_mm512_castps_pd(_mm512_castps256_ps512(lo)), _mm256_castps_pd(hi), 1));
    };
    dx = T(join(fx[0], fx[1]));
    dy = T(join(fy[0], fy[1]));
    dz = T(join(fz[0], fz[1]));
    const __m512i kEven = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    const __m512i kOdd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
    rj = T(_mm512_permutex2var_ps(w[0], kEven, w[1]));
    imj = T(_mm512_permutex2var_ps(w[0], kOdd, w[1]));
    return;
  }
#endif
  // Portable path (AVX2, SSE2, scalar builds): per-lane loads into an aligned buffer.
  // TODO(perf): an 8x8 transpose for AVX2 like the AVX-512 one above.
  constexpr std::size_t L = LanesOf<T>::value;
  alignas(64) float bx[L], by[L], bz[L], br[L], bm[L];
  for (std::size_t l = 0; l < L; ++l) {
    const PairRecord& q = rec[row[l]];
    bx[l] = static_cast<float>(xi[l] - q.x);
    by[l] = static_cast<float>(yi[l] - q.y);
    bz[l] = static_cast<float>(zi[l] - q.z);
    br[l] = q.radius;
    bm[l] = q.invMass;
  }
  dx = loadLanes<T>(bx); dy = loadLanes<T>(by); dz = loadLanes<T>(bz);
  rj = loadLanes<T>(br); imj = loadLanes<T>(bm);
}

/// For kLanes partners j = row[l]: u_j and (when Rot) w_j.
template <bool Rot, class T>
inline void loadMotion(const MotionRecord* mot, const std::uint32_t* row, T& ux, T& uy, T& uz, T& wx, T& wy, T& wz) {
#if defined(DEM_RECORDS_AVX512)
  if constexpr (!std::is_same_v<T, float> && T::size == 16) {
    // R_k = [record(k) | record(k+8)]: the classic 8x8 fp32 transpose on both 256-bit halves,
    // its last 128-bit shuffle done as one two-source permute.
    auto ld = [&](int a, int b) {
      return _mm512_castpd_ps(_mm512_insertf64x4(_mm512_castps_pd(_mm512_castps256_ps512(_mm256_load_ps(&mot[row[a]].ux))),
                                                 _mm256_castps_pd(_mm256_load_ps(&mot[row[b]].ux)), 1));
    };
    __m512 r0 = ld(0, 8), r1 = ld(1, 9), r2 = ld(2, 10), r3 = ld(3, 11);
    __m512 r4 = ld(4, 12), r5 = ld(5, 13), r6 = ld(6, 14), r7 = ld(7, 15);
    __m512 t0 = _mm512_unpacklo_ps(r0, r1), t1 = _mm512_unpackhi_ps(r0, r1);
    __m512 t2 = _mm512_unpacklo_ps(r2, r3), t3 = _mm512_unpackhi_ps(r2, r3);
    __m512 t4 = _mm512_unpacklo_ps(r4, r5), t5 = _mm512_unpackhi_ps(r4, r5);
    __m512 t6 = _mm512_unpacklo_ps(r6, r7), t7 = _mm512_unpackhi_ps(r6, r7);
    __m512 u0 = _mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0)), u1 = _mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    __m512 u2 = _mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
    __m512 u4 = _mm512_shuffle_ps(t4, t6, _MM_SHUFFLE(1, 0, 1, 0)), u5 = _mm512_shuffle_ps(t4, t6, _MM_SHUFFLE(3, 2, 3, 2));
    __m512 u6 = _mm512_shuffle_ps(t5, t7, _MM_SHUFFLE(1, 0, 1, 0));
    const __m512i kA = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27);
    ux = T(_mm512_permutex2var_ps(u0, kA, u4));
    uy = T(_mm512_permutex2var_ps(u1, kA, u5));
    uz = T(_mm512_permutex2var_ps(u2, kA, u6));
    if constexpr (Rot) {
      const __m512i kB = _mm512_setr_epi32(4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31);
      __m512 u3 = _mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2)), u7 = _mm512_shuffle_ps(t5, t7, _MM_SHUFFLE(3, 2, 3, 2));
      wx = T(_mm512_permutex2var_ps(u3, kA, u7));
      wy = T(_mm512_permutex2var_ps(u0, kB, u4));
      wz = T(_mm512_permutex2var_ps(u1, kB, u5));
    }
    return;
  }
#endif
  constexpr std::size_t L = LanesOf<T>::value;
  alignas(64) float b[6][L];
  for (std::size_t l = 0; l < L; ++l) {
    const MotionRecord& q = mot[row[l]];
    b[0][l] = q.ux; b[1][l] = q.uy; b[2][l] = q.uz;
    b[3][l] = q.wx; b[4][l] = q.wy; b[5][l] = q.wz;
  }
  ux = loadLanes<T>(b[0]); uy = loadLanes<T>(b[1]); uz = loadLanes<T>(b[2]);
  if constexpr (Rot) { wx = loadLanes<T>(b[3]); wy = loadLanes<T>(b[4]); wz = loadLanes<T>(b[5]); }
}

}  // namespace dem
