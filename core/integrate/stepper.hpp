#pragma once
/// The step kernels, one instantiation per effect set (see kernel_table.cpp). Each
/// particle sums the forces on itself over its full neighbour list, so a thread writes only
/// the particles it owns and the sums run in list order: results do not depend on threads.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/contact/effects.hpp"
#include "core/contact/coefficients.hpp"
#include "core/geometry/wall_kernel.hpp"
#include "core/spatial/cell_grid.hpp"
#include "core/state/particles.hpp"

namespace dem {

/// A sum of doubles that does not depend on the order of its terms: each is rounded to a whole
/// number of 2^-64 (N, for the wall force) and added as a 128-bit integer, so threads, chunks
/// and processes that hold the terms in other groups get the same bits. |term| <= 2^62; a total
/// past +-2^62 N saturates there (no real scene's wall force comes near 4.6e18 N; a damaged
/// checkpoint's overlaps did, and overflowing the integer would be undefined).
struct ExactSum {
  __extension__ typedef __int128 Fixed;  // GCC and Clang; __extension__: no -Wpedantic note
  Fixed fixed = 0;
  void add(double v) {
    constexpr double kMost = 4.611686018427387904e18;  // 2^62
    accumulate(units(std::clamp(v, -kMost, kMost)));   // NaN stays NaN, then counts 0
  }
  void add(const ExactSum& o) { accumulate(o.fixed); }
  /// One term of a force pass's chunk partial (a wall contact's force or power: the hot path),
  /// clamped to +-2^36 (6.9e10 N) and added without the saturation check, which such a partial
  /// cannot need: it starts at 0 and takes at most kChunk grains x 2^16 walls = 2^26 terms of at
  /// most 2^100 units, below 2^127. The check cost 11 % of the dryer's step (1 thread); the
  /// partials then meet in add(const ExactSum&), which saturates.
  void addChunkTerm(double v) {
    constexpr double kMost = 68719476736.0;        // 2^36
    fixed += units(std::clamp(v, -kMost, kMost));  // NaN stays NaN, then counts 0
  }
  double value() const { return static_cast<double>(fixed) * 5.42101086242752217e-20; }  // 2^-64

 private:
  static constexpr Fixed kMax = static_cast<Fixed>(1) << 126;  // 2^62 N in units of 2^-64 N
  /// v in whole units of 2^-64, truncated toward zero (what converting v * 2^64 to the 128-bit
  /// integer gives), for |v| <= 2^62; NaN gives 0. Two 64-bit conversions, inline: the 128-bit
  /// conversion is a libgcc call (__fixdfti), 5.6 % of the Galton board's step (4 a wall
  /// contact). Both parts are exact: a - trunc(a) is a double, and so is it times 2^64 (< 2^64).
  static Fixed units(double v) {
    if (!(v == v)) return 0;
    const double a = std::abs(v);
    const auto whole = static_cast<std::uint64_t>(a);
    const auto part = static_cast<std::uint64_t>((a - static_cast<double>(whole)) * 18446744073709551616.0);
    const Fixed m = (static_cast<Fixed>(whole) << 64) | part;
    return v < 0.0 ? -m : m;
  }
  void accumulate(Fixed term) {
    Fixed sum = 0;
    if (__builtin_add_overflow(fixed, term, &sum)) sum = term > 0 ? kMax : -kMax;
    fixed = std::clamp(sum, -kMax, kMax);
  }
};

/// Reductions of one force pass, summed over fixed chunks in a fixed order.
struct ForceTotals {
  double maxOverlap = 0.0;    // m
  std::size_t pairSlots = 0;  // touching list slots (each pair appears twice)
  std::size_t wallContacts = 0;
  ExactSum wallForce[3];  // N
  ExactSum wallPower;     // W, what moving walls do on the grains
};

/// Everything a step kernel reads or writes, as raw views.
struct StepContext {
  Particles* p = nullptr;
  NeighborList* list = nullptr;
  // Wall candidates: the grains that have any (ascending indices), and a CSR over those grains
  // into the wall indices (and the wall history). Only a bed's skin has walls near it, so a
  // chunk visits its few wall grains instead of testing every grain (and 4 bytes a grain less).
  const std::uint32_t* wallGrain = nullptr;
  std::size_t wallGrains = 0;
  const std::uint32_t* wallStart = nullptr;  // wallGrains + 1 entries
  const std::uint16_t* wallIndex = nullptr;
  float* wsx = nullptr;  // wall tangential history per wall slot (friction only)
  float* wsy = nullptr;
  float* wsz = nullptr;
  const WallKernel* walls = nullptr;
  ContactCoefficients pp;
  double dt = 0.0;                // s
  double gravity[3] = {0, 0, 0};  // m/s^2
  int threads = 1;
  std::vector<ForceTotals>* partials = nullptr;  // per-chunk sums, owned by the caller
  /// The force kernels end with the step's second half kick: of each particle's velocity per
  /// chunk (fused: no pass of its own), of the spins after the rows (kickSpins, same parallel
  /// region). Off for the forces at the start of a run.
  bool kick = false;
  /// The grains whose step counts in kickDrift's largest displacement, [stepFrom, stepTo): a
  /// process's own where the grains are split (its ghosts are copies, refreshed after the drift).
  std::size_t stepFrom = 0;
  std::size_t stepTo = static_cast<std::size_t>(-1);
};

/// Fixed chunk of particles whose partial sums are reduced in order (thread-count independent).
inline constexpr std::size_t kChunk = 1024;
static_assert(kChunk <= 1024, "ExactSum::addChunkTerm's bound: 2^10 grains x 2^16 walls a partial");
/// Chunks of work a thread needs before one more thread pays for its wake-ups.
inline constexpr std::size_t kChunksPerThread = 3;

/// Threads the loops over n particles use: at most `threads`, and one per kChunksPerThread
/// chunks, so a small scene does not wake threads it cannot keep busy. Measured on the 2-core
/// dev machine (VM: a passive thread's wake-up costs ~20 us, two per step): the dryer's 4500
/// grains (5 chunks) ran 8.1-9.2k steps/s on 2 threads, 10.8-11.3k on 1; a 10k bed gained
/// 1.37x from the second thread. Results do not depend on it (fixed chunks, ordered sums).
inline int threadsFor(std::size_t n, int threads) {
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  const std::size_t most = std::max<std::size_t>(1, chunks / kChunksPerThread);
  return static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), most));
}

/// Runs body on a team of `threads`, or for one on the calling thread without a team; the
/// body's `omp for` loops share their iterations among the team, or run whole. Not the `if`
/// clause: libgomp forms a team of one for it and ends each region, that one's too, with a futex
/// wake, a system call (about 2.5 us on the development VM, three a step: with libgomp's own
/// work, 16 % of a profile of the Galton board's 300-bead step, whose grains take one thread).
template <class Body>
void onThreads(int threads, Body&& body) {
  if (threads > 1) {
#pragma omp parallel num_threads(threads)
    body();
  } else {
    body();
  }
}

/// Which force kernel a world runs: the scalar reference or the SIMD one (same results).
enum class KernelKind : std::uint8_t { Scalar, Simd, ScalarFp64 };
/// "scalar", "simd" or "fp64" (the scalar kernel in double arithmetic).
inline const char* kernelName(KernelKind k) {
  return k == KernelKind::Simd ? "simd" : k == KernelKind::ScalarFp64 ? "fp64" : "scalar";
}

/// First half kick and drift; returns the largest displacement of a grain in this step (m;
/// +inf if any is NaN), which the world sums into its bound since the last build. It moves the
/// positions' whole quanta in the packed records and rewrites their u (set first from v when a
/// build or new grains left it stale: c.list's packed).
template <EffectSet E>
double kickDrift(StepContext& c);
/// Zeroes and accumulates forces (and torques) from particle contacts under Law and from wall
/// contacts under each wall's law, then (c.kick) the second half kick. R is the arithmetic:
/// float (the reference the SIMD kernel matches) or double (the fp64 reference, which measures
/// fp32's error; the state it reads and writes stays fp32: records, forces, slip).
template <class Law, EffectSet E, class R = float>
ForceTotals computeForces(StepContext& c);
/// The same, vectorised over particles (lanes = consecutive sorted particles); walls scalar.
template <class Law, EffectSet E>
ForceTotals computeForcesSimd(StepContext& c);

/// One entry per kernel variant, picked once from the scene's effect set and pair law.
struct KernelEntry {
  double (*kickDrift)(StepContext&);
  ForceTotals (*forces)(StepContext&);
};
/// The table of variants, indexed by law, kernel kind and kernelIndex(EffectSet).
const KernelEntry& kernelFor(EffectSet set, KernelKind kind = KernelKind::Simd, LawKind law = LawKind::Linear);

}  // namespace dem
