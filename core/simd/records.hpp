#pragma once
/// Packed per-particle records that the SIMD contact kernel loads for a row of neighbours, and
/// the loads that turn kLanes records into one register per field (a transpose in registers).
///
/// Why records and not per-column gathers: on the development machine (Zen 5) a hardware gather
/// costs ~0.4 ns per fp32 element (issue 4's probes); a contact needs x, y, z, r, 1/m and u of
/// the partner, i.e. 8 gathers per row of 16 neighbours. Loading each partner's 32-byte record
/// and transposing 16 of them in registers was 2.6-4x faster in the probes.
///
/// Positions in the records are the whole quanta of the particles' fixed-point positions, in a
/// frame set at every list build and widened when a grain is added outside it (PositionFrame,
/// core/state/position_frame.hpp): the
/// difference of two neighbours is an exact integer, rounded once to fp32
/// and scaled by a power of two. That is as precise as rounding a double difference to fp32,
/// up to the quantum (extent / 2^30, ~1e-9 m for a 1 m tower; docs/MODEL.md, Precision), and it makes
/// the record 8 x 32 bits: position, radius, 1/m and velocity in one load, where double
/// positions needed two records per partner and twice the shuffles.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "core/simd/wide.hpp"
#include "core/state/particles.hpp"
#include "core/state/position_frame.hpp"

#if !defined(DEM_SIMD_SCALAR) && defined(__AVX512F__)
#include <immintrin.h>
#define DEM_RECORDS_AVX512 1
// GCC 12 reports the undefined pass-through operand inside its own AVX-512 intrinsics
// (_mm512_unpacklo_ps, _mm512_insertf64x4, ...) as (maybe-)uninitialized once they are inlined
// into the kernels' loops (GCC bug 105593); the operands are fully defined here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#elif !defined(DEM_SIMD_SCALAR) && defined(__AVX2__)
#include <immintrin.h>
#define DEM_RECORDS_AVX2 1
#endif

namespace dem {

/// The contact difference of two fixed-point coordinates in metres: an exact wrapping integer
/// difference, one rounding to fp32, an exact power-of-two scale. Bit-identical to the SIMD form.
inline float fixedDifference(std::int32_t a, std::int32_t b, float quantum) {
  auto d = static_cast<std::int32_t>(static_cast<std::uint32_t>(a) - static_cast<std::uint32_t>(b));
  return static_cast<float>(d) * quantum;
}

// Lane helpers that make one kernel template serve float (the reference) and Wide<float>.
/// Lanes of T (1 for float).
template <class T>
struct LanesOf {
  static constexpr std::size_t value = T::size;
};
template <>
struct LanesOf<float> {
  static constexpr std::size_t value = 1;
};
/// A register of T from kLanes consecutive, aligned values (T = float: one value).
template <class T>
inline T loadLanes(const float* p) {
  if constexpr (std::is_same_v<T, float>)
    return *p;
  else
    return T::load_aligned(p);
}
/// The same from kLanes consecutive values at any alignment.
template <class T>
inline T loadLanesUnaligned(const float* p) {
  if constexpr (std::is_same_v<T, float>)
    return *p;
  else
    return T::load_unaligned(p);
}
template <class T>
inline void storeLanes(float* p, const T& v) {
  if constexpr (std::is_same_v<T, float>)
    *p = v;
  else
    v.store_aligned(p);
}
/// m ? a : b per lane.
inline float selectLanes(bool m, float a, float b) { return m ? a : b; }
template <class B, class T>
inline T selectLanes(const B& m, const T& a, const T& b) {
  return xsimd::select(m, a, b);
}
/// a && b per lane.
inline bool andLanes(bool a, bool b) { return a && b; }
template <class B>
inline B andLanes(const B& a, const B& b) {
  return a & b;
}
inline bool anyLane(bool m) { return m; }
template <class B>
inline bool anyLane(const B& m) {
  return xsimd::any(m);
}
/// Lane-wise max.
inline float maxWide(float a, float b) { return a > b ? a : b; }
/// The fp64 reference kernel's scalar forms (KernelKind::ScalarFp64).
inline double maxWide(double a, double b) { return a > b ? a : b; }
inline double selectLanes(bool m, double a, double b) { return m ? a : b; }
/// The contact difference in double: the exact integer difference times the quantum (exact).
inline double fixedDifference64(std::int32_t a, std::int32_t b, double quantum) {
  auto d = static_cast<std::int32_t>(static_cast<std::uint32_t>(a) - static_cast<std::uint32_t>(b));
  return static_cast<double>(d) * quantum;
}
template <class T>
inline T maxWide(const T& a, const T& b) {
  return xsimd::max(a, b);
}
/// Lane-wise min (b where equal, as minps: the scalar and SIMD forms agree).
inline float minWide(float a, float b) { return a < b ? a : b; }
inline double minWide(double a, double b) { return a < b ? a : b; }
template <class T>
inline T minWide(const T& a, const T& b) {
  return xsimd::min(a, b);
}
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
/// Number of lanes set, in a general register (an fp32 counter lane would hold a vector
/// register across the whole row loop, which already spills with friction).
inline int countLanes(bool m) { return m ? 1 : 0; }
template <class B>
inline int countLanes(const B& m) {
  [[maybe_unused]] const auto r = static_cast<typename B::register_type>(m);
#if defined(__AVX512F__)
  if constexpr (B::size == 16) return __builtin_popcount(static_cast<unsigned>(r));
#endif
#if defined(__AVX__)
  if constexpr (B::size == 8) return __builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(r)));
#endif
#if defined(__SSE__)
  if constexpr (B::size == 4) return __builtin_popcount(static_cast<unsigned>(_mm_movemask_ps(r)));
#endif
  int c = 0;
  for (std::size_t l = 0; l < B::size; ++l) c += m.get(l) ? 1 : 0;
  return c;
}
/// Sum of lanes holding small whole numbers (exact in fp32).
inline float sumLanes(float v) { return v; }
template <class T>
inline float sumLanes(const T& v) {
  return xsimd::hadd(v);
}
/// The int32 lane type that goes with T (int32_t for float).
template <class T>
struct IntOf {
  using type = xsimd::batch<std::int32_t, typename T::arch_type>;
};
template <>
struct IntOf<float> {
  using type = std::int32_t;
};
/// fixedDifference per lane (wrapping subtraction, round to nearest fp32, exact scale).
template <class I, class T>
inline T fixedDifference(const I& a, const I& b, const T& quantum) {
  if constexpr (std::is_same_v<T, float>)
    return fixedDifference(a, b, quantum);
  else
    return xsimd::batch_cast<float>(a - b) * quantum;
}

#if defined(DEM_RECORDS_AVX2)
/// The classic 8x8 fp32 transpose (unpack, shuffle, a 128-bit permute per output): records in,
/// fields out, or the reverse, since it is its own inverse.
inline void transpose8x8(__m256 (&m)[8]) {
  __m256 t0 = _mm256_unpacklo_ps(m[0], m[1]), t1 = _mm256_unpackhi_ps(m[0], m[1]);
  __m256 t2 = _mm256_unpacklo_ps(m[2], m[3]), t3 = _mm256_unpackhi_ps(m[2], m[3]);
  __m256 t4 = _mm256_unpacklo_ps(m[4], m[5]), t5 = _mm256_unpackhi_ps(m[4], m[5]);
  __m256 t6 = _mm256_unpacklo_ps(m[6], m[7]), t7 = _mm256_unpackhi_ps(m[6], m[7]);
  // s_k: elements k (low half) and k + 4 (high half) of rows 0-3; v_k the same of rows 4-7.
  __m256 s0 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0)),
         s1 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
  __m256 s2 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0)),
         s3 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
  __m256 v0 = _mm256_shuffle_ps(t4, t6, _MM_SHUFFLE(1, 0, 1, 0)),
         v1 = _mm256_shuffle_ps(t4, t6, _MM_SHUFFLE(3, 2, 3, 2));
  __m256 v2 = _mm256_shuffle_ps(t5, t7, _MM_SHUFFLE(1, 0, 1, 0)),
         v3 = _mm256_shuffle_ps(t5, t7, _MM_SHUFFLE(3, 2, 3, 2));
  m[0] = _mm256_permute2f128_ps(s0, v0, 0x20);
  m[1] = _mm256_permute2f128_ps(s1, v1, 0x20);
  m[2] = _mm256_permute2f128_ps(s2, v2, 0x20);
  m[3] = _mm256_permute2f128_ps(s3, v3, 0x20);
  m[4] = _mm256_permute2f128_ps(s0, v0, 0x31);
  m[5] = _mm256_permute2f128_ps(s1, v1, 0x31);
  m[6] = _mm256_permute2f128_ps(s2, v2, 0x31);
  m[7] = _mm256_permute2f128_ps(s3, v3, 0x31);
}
#endif

/// The partners of one slot-major row of the neighbour list, relative to the row's first
/// particle i0: lane l (particle i0 + l) has partner i0 + l + off[l] (off: the list's j - i,
/// int16 or int32), so the loaders take rec + i0 and fold l into the address.
template <class Off>
struct PartnerRow {
  const Off* off;
  std::ptrdiff_t operator[](std::size_t l) const { return static_cast<std::ptrdiff_t>(l) + off[l]; }
};
/// The lanes' own particles, relative to the first.
struct SelfRow {
  std::ptrdiff_t operator[](std::size_t l) const { return static_cast<std::ptrdiff_t>(l); }
};

/// For kLanes records rec[row[l]]: every field as one register (int fields as I). `rec` is the
/// record of the row's first particle (rows index relative to it).
template <class T, class I, class Row>
inline void loadRecords(const PairRecord* rec, const Row& row, I& qx, I& qy, I& qz, T& r, T& im, T& ux, T& uy, T& uz) {
#if defined(DEM_RECORDS_AVX512)
  if constexpr (!std::is_same_v<T, float> && T::size == 16) {
    // R_k = [record(k) | record(k+8)]: the 8x8 fp32 transpose on both 256-bit halves, its last
    // 128-bit step done as one two-source permute per field.
    auto ld = [&](int a, int b) {
      return _mm512_castpd_ps(_mm512_insertf64x4(
          _mm512_castps_pd(_mm512_zextps256_ps512(_mm256_load_ps(reinterpret_cast<const float*>(&rec[row[a]])))),
          _mm256_castps_pd(_mm256_load_ps(reinterpret_cast<const float*>(&rec[row[b]]))), 1));
    };
    __m512 r0 = ld(0, 8), r1 = ld(1, 9), r2 = ld(2, 10), r3 = ld(3, 11);
    __m512 r4 = ld(4, 12), r5 = ld(5, 13), r6 = ld(6, 14), r7 = ld(7, 15);
    __m512 t0 = _mm512_unpacklo_ps(r0, r1), t1 = _mm512_unpackhi_ps(r0, r1);
    __m512 t2 = _mm512_unpacklo_ps(r2, r3), t3 = _mm512_unpackhi_ps(r2, r3);
    __m512 t4 = _mm512_unpacklo_ps(r4, r5), t5 = _mm512_unpackhi_ps(r4, r5);
    __m512 t6 = _mm512_unpacklo_ps(r6, r7), t7 = _mm512_unpackhi_ps(r6, r7);
    // u_m holds fields m (128-bit lanes 0, 2) and m + 4 (lanes 1, 3) of records 0-3 and 8-11;
    // v_m the same of records 4-7 and 12-15.
    __m512 u0 = _mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0)),
           u1 = _mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    __m512 u2 = _mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0)),
           u3 = _mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
    __m512 v0 = _mm512_shuffle_ps(t4, t6, _MM_SHUFFLE(1, 0, 1, 0)),
           v1 = _mm512_shuffle_ps(t4, t6, _MM_SHUFFLE(3, 2, 3, 2));
    __m512 v2 = _mm512_shuffle_ps(t5, t7, _MM_SHUFFLE(1, 0, 1, 0)),
           v3 = _mm512_shuffle_ps(t5, t7, _MM_SHUFFLE(3, 2, 3, 2));
    const __m512i kA = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27);
    const __m512i kB = _mm512_setr_epi32(4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31);
    qx = I(_mm512_castps_si512(_mm512_permutex2var_ps(u0, kA, v0)));
    qy = I(_mm512_castps_si512(_mm512_permutex2var_ps(u1, kA, v1)));
    qz = I(_mm512_castps_si512(_mm512_permutex2var_ps(u2, kA, v2)));
    r = T(_mm512_permutex2var_ps(u3, kA, v3));
    im = T(_mm512_permutex2var_ps(u0, kB, v0));
    ux = T(_mm512_permutex2var_ps(u1, kB, v1));
    uy = T(_mm512_permutex2var_ps(u2, kB, v2));
    uz = T(_mm512_permutex2var_ps(u3, kB, v3));
    return;
  }
#endif
#if defined(DEM_RECORDS_AVX2)
  if constexpr (!std::is_same_v<T, float> && T::size == 8) {
    // One 256-bit load per record, then the 8x8 transpose.
    __m256 m[8];
    for (int a = 0; a < 8; ++a) m[a] = _mm256_load_ps(reinterpret_cast<const float*>(&rec[row[a]]));
    transpose8x8(m);
    qx = I(_mm256_castps_si256(m[0]));
    qy = I(_mm256_castps_si256(m[1]));
    qz = I(_mm256_castps_si256(m[2]));
    r = T(m[3]);
    im = T(m[4]);
    ux = T(m[5]);
    uy = T(m[6]);
    uz = T(m[7]);
    return;
  }
#endif
  // Portable path (SSE2 and scalar builds): per-lane loads into aligned buffers.
  constexpr std::size_t L = LanesOf<T>::value;
  alignas(64) std::int32_t bq[3][L];
  alignas(64) float bf[5][L];
  for (std::size_t l = 0; l < L; ++l) {
    const PairRecord& q = rec[row[l]];
    bq[0][l] = q.qx;
    bq[1][l] = q.qy;
    bq[2][l] = q.qz;
    bf[0][l] = q.radius;
    bf[1][l] = q.invMass;
    bf[2][l] = q.ux;
    bf[3][l] = q.uy;
    bf[4][l] = q.uz;
  }
  if constexpr (std::is_same_v<T, float>) {
    qx = bq[0][0];
    qy = bq[1][0];
    qz = bq[2][0];
  } else {
    qx = I::load_aligned(bq[0]);
    qy = I::load_aligned(bq[1]);
    qz = I::load_aligned(bq[2]);
  }
  r = loadLanes<T>(bf[0]);
  im = loadLanes<T>(bf[1]);
  ux = loadLanes<T>(bf[2]);
  uy = loadLanes<T>(bf[3]);
  uz = loadLanes<T>(bf[4]);
}

/// For kLanes partners j = row[l]: w_j and 1/I_j (the particles' spin records).
template <class T, class Row>
inline void loadSpin(const SpinRecord* spin, const Row& row, T& wx, T& wy, T& wz, T& invInertia) {
#if defined(DEM_RECORDS_AVX512)
  if constexpr (!std::is_same_v<T, float> && T::size == 16) {
    // R_k = records k, k+4, k+8, k+12 in its four 128-bit lanes; a 4x4 transpose per lane
    // leaves lane m of the result holding records 4m .. 4m+3: in order.
    auto ld = [&](int k) {
      __m512 v = _mm512_zextps128_ps512(_mm_load_ps(&spin[row[k]].wx));
      v = _mm512_insertf32x4(v, _mm_load_ps(&spin[row[k + 4]].wx), 1);
      v = _mm512_insertf32x4(v, _mm_load_ps(&spin[row[k + 8]].wx), 2);
      return _mm512_insertf32x4(v, _mm_load_ps(&spin[row[k + 12]].wx), 3);
    };
    __m512 r0 = ld(0), r1 = ld(1), r2 = ld(2), r3 = ld(3);
    __m512 t0 = _mm512_unpacklo_ps(r0, r1), t1 = _mm512_unpackhi_ps(r0, r1);
    __m512 t2 = _mm512_unpacklo_ps(r2, r3), t3 = _mm512_unpackhi_ps(r2, r3);
    wx = T(_mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0)));
    wy = T(_mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2)));
    wz = T(_mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0)));
    invInertia = T(_mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2)));
    return;
  }
#endif
#if defined(DEM_RECORDS_AVX2)
  if constexpr (!std::is_same_v<T, float> && T::size == 8) {
    // R_k = [record(k) | record(k+4)]; a 4x4 transpose per 128-bit half.
    auto ld = [&](int k) {
      return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(&spin[row[k]].wx)),
                                  _mm_load_ps(&spin[row[k + 4]].wx), 1);
    };
    __m256 r0 = ld(0), r1 = ld(1), r2 = ld(2), r3 = ld(3);
    __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);
    __m256 t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
    wx = T(_mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0)));
    wy = T(_mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2)));
    wz = T(_mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0)));
    invInertia = T(_mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2)));
    return;
  }
#endif
  constexpr std::size_t L = LanesOf<T>::value;
  alignas(64) float b[4][L];
  for (std::size_t l = 0; l < L; ++l) {
    const SpinRecord& q = spin[row[l]];
    b[0][l] = q.wx;
    b[1][l] = q.wy;
    b[2][l] = q.wz;
    b[3][l] = q.invInertia;
  }
  wx = loadLanes<T>(b[0]);
  wy = loadLanes<T>(b[1]);
  wz = loadLanes<T>(b[2]);
  invInertia = loadLanes<T>(b[3]);
}

/// For kLanes partners j = row[l]: w_j alone (the unused 1/I is dead code to the compiler).
template <class T, class Row>
inline void loadSpin(const SpinRecord* spin, const Row& row, T& wx, T& wy, T& wz) {
  T unused;
  loadSpin<T>(spin, row, wx, wy, wz, unused);
}

/// Writes the drift's results into the records of `count` consecutive particles: positions
/// and u from the drift's buffers, radius and 1/m from their columns (unchanged, but the
/// stores are whole records). AVX-512 builds transpose 16 particles into 8 full-line stores
/// (the inverse of loadRecords), AVX2 builds 8 particles into 8 record stores; the per-field
/// scalar stores this replaces were ~a quarter of the frictionless drift (perf annotate).
/// `dst` must be 64-byte aligned (AVX-512; 32 for AVX2): the drift passes rec + c0 with c0 a
/// multiple of 256 into a 64-byte aligned column.
inline void storeRecords(PairRecord* dst, std::ptrdiff_t count, const std::int32_t* qx, const std::int32_t* qy,
                         const std::int32_t* qz, const float* radius, const float* invMass, const float* ux,
                         const float* uy, const float* uz) {
  std::ptrdiff_t i = 0;
#if defined(DEM_RECORDS_AVX512)
  for (; i + 16 <= count; i += 16) {
    auto ldi = [&](const std::int32_t* v) { return _mm512_castsi512_ps(_mm512_loadu_si512(v + i)); };
    __m512 f0 = ldi(qx), f1 = ldi(qy), f2 = ldi(qz), f3 = _mm512_loadu_ps(radius + i);
    __m512 f4 = _mm512_loadu_ps(invMass + i), f5 = _mm512_loadu_ps(ux + i), f6 = _mm512_loadu_ps(uy + i),
           f7 = _mm512_loadu_ps(uz + i);
    // Per 128-bit lane m: t pairs fields (0,1), (2,3), ... of particles 4m .. 4m+3.
    __m512 t0 = _mm512_unpacklo_ps(f0, f1), t1 = _mm512_unpackhi_ps(f0, f1);
    __m512 t2 = _mm512_unpacklo_ps(f2, f3), t3 = _mm512_unpackhi_ps(f2, f3);
    __m512 t4 = _mm512_unpacklo_ps(f4, f5), t5 = _mm512_unpackhi_ps(f4, f5);
    __m512 t6 = _mm512_unpacklo_ps(f6, f7), t7 = _mm512_unpackhi_ps(f6, f7);
    auto lo = [](__m512 a, __m512 b) {
      return _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(a), _mm512_castps_pd(b)));
    };
    auto hi = [](__m512 a, __m512 b) {
      return _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(a), _mm512_castps_pd(b)));
    };
    // u_g, lane m: fields 0-3 (g < 4) or 4-7 (g >= 4) of particle 4m + g % 4.
    __m512 u[8] = {lo(t0, t2), hi(t0, t2), lo(t1, t3), hi(t1, t3), lo(t4, t6), hi(t4, t6), lo(t5, t7), hi(t5, t7)};
    for (int g = 0; g < 4; g += 2) {
      // p: lanes 0, 1 of u_g and u_{g+4}; q: lanes 2, 3. Each store is particles k and k+1.
      __m512 p0 = _mm512_shuffle_f32x4(u[g], u[g + 4], _MM_SHUFFLE(1, 0, 1, 0));
      __m512 p1 = _mm512_shuffle_f32x4(u[g + 1], u[g + 5], _MM_SHUFFLE(1, 0, 1, 0));
      __m512 q0 = _mm512_shuffle_f32x4(u[g], u[g + 4], _MM_SHUFFLE(3, 2, 3, 2));
      __m512 q1 = _mm512_shuffle_f32x4(u[g + 1], u[g + 5], _MM_SHUFFLE(3, 2, 3, 2));
      float* out = reinterpret_cast<float*>(dst + i);
      _mm512_store_ps(out + 8 * (0 + g), _mm512_shuffle_f32x4(p0, p1, _MM_SHUFFLE(2, 0, 2, 0)));
      _mm512_store_ps(out + 8 * (4 + g), _mm512_shuffle_f32x4(p0, p1, _MM_SHUFFLE(3, 1, 3, 1)));
      _mm512_store_ps(out + 8 * (8 + g), _mm512_shuffle_f32x4(q0, q1, _MM_SHUFFLE(2, 0, 2, 0)));
      _mm512_store_ps(out + 8 * (12 + g), _mm512_shuffle_f32x4(q0, q1, _MM_SHUFFLE(3, 1, 3, 1)));
    }
  }
#elif defined(DEM_RECORDS_AVX2)
  for (; i + 8 <= count; i += 8) {
    // The 8x8 transpose of loadRecords is its own inverse: fields in, records out.
    auto ldi = [&](const std::int32_t* v) {
      return _mm256_castsi256_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(v + i)));
    };
    __m256 m[8] = {ldi(qx),
                   ldi(qy),
                   ldi(qz),
                   _mm256_loadu_ps(radius + i),
                   _mm256_loadu_ps(invMass + i),
                   _mm256_loadu_ps(ux + i),
                   _mm256_loadu_ps(uy + i),
                   _mm256_loadu_ps(uz + i)};
    transpose8x8(m);
    float* out = reinterpret_cast<float*>(dst + i);
    for (int a = 0; a < 8; ++a) _mm256_store_ps(out + 8 * a, m[a]);
  }
#endif
  for (; i < count; ++i) {
    PairRecord& r = dst[i];
    r.qx = qx[i];
    r.qy = qy[i];
    r.qz = qz[i];
    r.radius = radius[i];
    r.invMass = invMass[i];
    r.ux = ux[i];
    r.uy = uy[i];
    r.uz = uz[i];
  }
}

}  // namespace dem
