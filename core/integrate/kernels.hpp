#pragma once
/// Definitions of the step kernels (included by the instantiation files only).
///
/// Two force kernels per effect set: computeForces, the scalar reference (a loop over particles
/// and their neighbours), and computeForcesSimd, vectorised over particles: the lanes are kLanes
/// consecutive (spatially sorted) particles, the loop runs over the slot-major rows of their
/// block (NeighborList), and each row's partners come as packed 32-byte records transposed in
/// registers (core/simd/records.hpp). Both read the same records, evaluate the same template
/// contactForce<E, T> in the same order per particle, so they agree bit for bit (tested); walls
/// stay scalar and shared (a few contacts per wall-touching grain, not worth lanes). A step is
/// two passes: kickDrift (half kick, drift, records refreshed) and the force pass, which ends
/// each particle with its second half kick (c.kick); with friction the spins' half kick follows
/// the whole pass (kickSpins), because rows read each partner's w from its spin record.
///
/// Measured (Zen 5, AVX-512, 16 lanes, settled 50k fcc bed, 1 thread; assets/bench/zen5-2core):
/// with double positions in two records per partner, 3.8e7 particle-steps/s; with one record
/// (fixed-point positions), one division beside the sqrt, the kick fused and the drift's clamps
/// vectorised, 4.4-5.9e7 in the same runs' conditions. The profile is flat after that: the force
/// pass ~63 % (frictionless) / ~80 % (friction 0.5), the drift ~19 % / ~13 %.
/// Not tried here: per-component gathers (xsimd gather); the probes measured them 2.6-4x
/// slower than record loads plus a transpose on this machine.
/// Tried and dropped (50k pack, pinned best-of-3 A/B in one run):
/// - two rows evaluated side by side (a pair-of-registers type, so the two rows' ~150-cycle
///   dependency chains interleave in one instruction stream): friction -10 to -18 %,
///   frictionless -3 %; twice the live registers spilled, and loadRecords stopped inlining;
/// - FMA contraction everywhere (-ffp-contract=fast, an upper bound for explicit fma in both
///   kernels): friction +5.6 %, frictionless +1.8 %; not worth exact software fma on SSE2 and
///   scalar builds;
/// - the next step's kick and drift inside the force pass (each 256-grain span
///   drifted as soon as no later row reads its records, i.e. L.reach indices behind the rows,
///   the spans near a thread's ends after a barrier; World::advanceSteps fused all steps but the
///   last, so the state between calls stayed step()'s; same hashes): 1M grains, 1 thread +0.6 %,
///   2 threads +3 %, 50k -3.7 %. At 1M the rows run ~7k grains ahead of the drift, so the forces
///   and records it re-reads have left L2 anyway; not worth a second step protocol;
/// Not worth trying: neighbours ordered touching-first (to skip more rows). Counted with
/// friction 0.5: 0.8 % of rows have no touching lane, and touching lanes fill 13.2 of the 16
/// lanes of the rest, so there is little to skip; the Coulomb cap's branch runs in 0.9 % of rows.
#include <omp.h>

#include <algorithm>
#include <limits>
#include <type_traits>
#include <vector>

#include "core/integrate/stepper.hpp"
#include "core/contact/laws.hpp"
#include "core/simd/records.hpp"

namespace dem {

/// Grains of a drift sub-chunk (its buffers live on the stack).
inline constexpr std::ptrdiff_t kDriftSub = 256;

/// a = f / m (+ g) in double: the one expression the drift, the fused kick and the repack share
/// (the records' u must come out the same bits whichever of them computed it).
template <EffectSet E>
inline void accelerationOf(float fx, float fy, float fz, float invMass, double gx, double gy, double gz, double& ax,
                           double& ay, double& az) {
  double im = static_cast<double>(invMass);
  ax = static_cast<double>(fx) * im;
  ay = static_cast<double>(fy) * im;
  az = static_cast<double>(fz) * im;
  if constexpr (E.has(Effect::Gravity)) {
    ax += gx;
    ay += gy;
    az += gz;
  }
}

/// Half kick of the angular velocities of particles [i0, i1), w += dt/2 t / I, in their spin
/// records: the drift's and kickSpins' (the same operations).
inline void spinKick(Particles& p, float hf, std::size_t i0, std::size_t i1) {
  // Raw views: through the vectors the stores could alias their data pointers and the loop
  // stayed scalar.
  SpinRecord* __restrict s = p.spin.data();
  const float* __restrict tx = p.tx.data();
  const float* __restrict ty = p.ty.data();
  const float* __restrict tz = p.tz.data();
#pragma omp simd
  for (std::size_t i = i0; i < i1; ++i) {
    float ii = s[i].invInertia;
    s[i].wx += hf * tx[i] * ii;
    s[i].wy += hf * ty[i] * ii;
    s[i].wz += hf * tz[i] * ii;
  }
}

/// Refreshes the records' u from the columns (after a build: new order or count); the position
/// quanta, radius and 1/m, whose home the records are, stay. The records are the only home of
/// the velocity the damping terms see, u (no column of its own: 12 bytes a grain less, 24 less
/// streamed by every drift). Where a drift has just run (c.kick: the forces of a step) u is
/// recomputed from v and the forces still in the columns, with the drift's own expression, so
/// it is the same bits; at the start of a run u = v.
template <EffectSet E>
inline void packRecords(const StepContext& c) {
  Particles& p = *c.p;
  NeighborList& L = *c.list;
  const std::size_t np = p.paddedSize();
  const double h = 0.5 * c.dt;
  const double gx = c.gravity[0], gy = c.gravity[1], gz = c.gravity[2];
  for (std::size_t i = 0; i < np; ++i) {
    PairRecord& r = p.rec[i];
    r.ux = static_cast<float>(p.vx[i]);
    r.uy = static_cast<float>(p.vy[i]);
    r.uz = static_cast<float>(p.vz[i]);
    if (c.kick && i < p.size()) {  // padding keeps u = 0, as the drift leaves it
      double ax, ay, az;
      accelerationOf<E>(p.fx[i], p.fy[i], p.fz[i], r.invMass, gx, gy, gz, ax, ay, az);
      r.ux = static_cast<float>(p.vx[i] + h * ax);
      r.uy = static_cast<float>(p.vy[i] + h * ay);
      if constexpr (!E.has(Effect::Planar2D)) r.uz = static_cast<float>(p.vz[i] + h * az);
    }
  }
  L.packed = true;
  L.packedN = p.size();
}

/// Position quanta, radius and 1/m of the first whole registers' worth of `count` consecutive
/// records into field arrays (transposed in registers, as the force kernels load them);
/// returns how many were done (0 in scalar builds: the caller's loop does the rest).
template <class W>
inline std::ptrdiff_t loadOwnFields(const PairRecord* rec, std::ptrdiff_t count, std::int32_t* qx, std::int32_t* qy,
                                    std::int32_t* qz, float* radius, float* invMass) {
  std::ptrdiff_t k = 0;
  if constexpr (!std::is_same_v<W, float>) {
    using I = typename IntOf<W>::type;
    constexpr auto kL = static_cast<std::ptrdiff_t>(W::size);
    for (; k + kL <= count; k += kL) {
      I x, y, z;
      W r, im, ux, uy, uz;
      loadRecords<W, I>(rec + k, SelfRow{}, x, y, z, r, im, ux, uy, uz);
      x.store_aligned(qx + k);
      y.store_aligned(qy + k);
      z.store_aligned(qz + k);
      r.store_aligned(radius + k);
      im.store_aligned(invMass + k);
    }
  }
  return k;
}

/// kickDrift over its sub-chunks [s0, s1) of kSub grains: the largest step squared, +inf if any
/// is NaN. A function of its own (not a lambda, whose captures kept the drift loop scalar: the
/// settled 50k pack's step 1.5x slower), run by each thread on its share or by one on all.
template <EffectSet E>
double driftSubChunks(StepContext& c, std::ptrdiff_t s0, std::ptrdiff_t s1) {
  Particles& p = *c.p;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
  const double h = 0.5 * c.dt;
  const double dt = c.dt;
  const double gx = c.gravity[0], gy = c.gravity[1], gz = c.gravity[2];
  // The packed records both force kernels read are refreshed here, fused with the drift that
  // computes them (saves a pass over the columns per step): their position quanta move with the
  // grain (they are the position's whole part), u is recomputed. Records whose u is not set for
  // this order and count (a restart, grains just emitted) get it first; the drift then
  // overwrites it.
  PairRecord* rec = p.rec.data();
  const double qsx = p.frame().scaleOn(0), qsy = p.frame().scaleOn(1), qsz = p.frame().scaleOn(2);
  // Raw restrict pointers, a sub-chunk buffer for the displacement and `omp simd`: with the
  // max/NaN test and the record stores inside it, GCC kept this loop scalar (22 % of a SIMD step
  // on the settled 50k pack, perf); split and marked, the arithmetic loop vectorises (lanes are
  // independent particles: the results are the same as the scalar loop's, IEEE ops without FMA).
  std::int32_t* __restrict rx = p.rx.data();
  std::int32_t* __restrict ry = p.ry.data();
  std::int32_t* __restrict rz = p.rz.data();
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  const float* __restrict fx = p.fx.data();
  const float* __restrict fy = p.fy.data();
  const float* __restrict fz = p.fz.data();
  constexpr std::ptrdiff_t kSub = kDriftSub;
  double maxD2 = 0.0;
  for (std::ptrdiff_t c0 = s0 * kSub; c0 < std::min(n, s1 * kSub); c0 += kSub) {
    const std::ptrdiff_t c1 = std::min(n, c0 + kSub);
    double d2buf[kSub];
    alignas(64) std::int32_t qxb[kSub], qyb[kSub], qzb[kSub];
    alignas(64) float uxb[kSub], uyb[kSub], uzb[kSub];
    // Position quanta, radius and 1/m from the records (their only home) for the drift, the kick
    // and the records' rewrite: the lines are about to be written anyway.
    // Loaded kLanes records at a time and transposed in registers, as the force kernels do (a
    // strided per-field loop became gathers: -10 % of a frictionless step).
    alignas(64) float rb[kSub], imb[kSub];
    const std::ptrdiff_t k0 = loadOwnFields<Wide<float>>(rec + c0, c1 - c0, qxb, qyb, qzb, rb, imb);
    for (std::ptrdiff_t k = k0; k < c1 - c0; ++k) {
      const PairRecord& r = rec[c0 + k];
      qxb[k] = r.qx;
      qyb[k] = r.qy;
      qzb[k] = r.qz;
      rb[k] = r.radius;
      imb[k] = r.invMass;
    }
#pragma omp simd
    for (std::ptrdiff_t i = c0; i < c1; ++i) {
      double ax, ay, az;
      accelerationOf<E>(fx[i], fy[i], fz[i], imb[i - c0], gx, gy, gz, ax, ay, az);
      // Half kick, drift, and the velocity predicted at the new time for the damping terms:
      // u = v(n+1/2) + a(n) dt/2 makes Eq. 3's dashpot see v(n+1) to O(dt^2), not v(n+1/2).
      vx[i] += h * ax;
      vy[i] += h * ay;
      const double sx = dt * vx[i], sy = dt * vy[i];  // this step's displacement, m
      advanceFixed(qxb[i - c0], rx[i], sx * qsx);
      advanceFixed(qyb[i - c0], ry[i], sy * qsy);
      uxb[i - c0] = static_cast<float>(vx[i] + h * ax);
      uyb[i - c0] = static_cast<float>(vy[i] + h * ay);
      uzb[i - c0] = static_cast<float>(vz[i]);
      double d2 = sx * sx + sy * sy;
      if constexpr (!E.has(Effect::Planar2D)) {
        vz[i] += h * az;
        const double sz = dt * vz[i];
        advanceFixed(qzb[i - c0], rz[i], sz * qsz);
        uzb[i - c0] = static_cast<float>(vz[i] + h * az);
        d2 += sz * sz;
      }
      d2buf[i - c0] = d2;
    }
    if constexpr (E.has(Effect::Friction))
      spinKick(p, static_cast<float>(h), static_cast<std::size_t>(c0), static_cast<std::size_t>(c1));
    // The largest step, and whether any is NaN (reported as +inf so the caller sees it).
    const auto from = static_cast<std::ptrdiff_t>(std::min(c.stepFrom, static_cast<std::size_t>(n)));
    const auto to = static_cast<std::ptrdiff_t>(std::min(c.stepTo, static_cast<std::size_t>(n)));
    if (c0 < from || c1 > to)
      for (std::ptrdiff_t k = 0; k < c1 - c0; ++k)
        if (c0 + k < from || c0 + k >= to) d2buf[k] = 0.0;
    double m = maxD2;
    int nan = 0;
#pragma omp simd reduction(max : m) reduction(| : nan)
    for (std::ptrdiff_t k = 0; k < c1 - c0; ++k) {
      double d2 = d2buf[k];
      m = d2 > m ? d2 : m;
      nan |= d2 != d2;
    }
    maxD2 = nan ? std::numeric_limits<double>::infinity() : m;
    storeRecords(rec + c0, c1 - c0, qxb, qyb, qzb, rb, imb, uxb, uyb, uzb);
  }
  return maxD2;
}

template <EffectSet E>
double kickDrift(StepContext& c) {
  if (c.list && (!c.list->packed || c.list->packedN != c.p->size())) packRecords<E>(c);
  const std::size_t n = c.p->size();
  const auto subs = static_cast<std::ptrdiff_t>((n + kDriftSub - 1) / kDriftSub);
  const int threads = threadsFor(n, c.threads);
  double maxD2 = 0.0;
  // A team only for two threads or more (see onThreads); each takes a contiguous share, as
  // schedule(static) did. The steps do not depend on the share, nor their largest on the order.
  if (threads > 1) {
#pragma omp parallel num_threads(threads) reduction(max : maxD2)
    {
      const std::ptrdiff_t t = omp_get_thread_num(), nt = omp_get_num_threads();
      maxD2 = std::max(maxD2, driftSubChunks<E>(c, subs * t / nt, subs * (t + 1) / nt));
    }
  } else {
    maxD2 = driftSubChunks<E>(c, 0, subs);
  }
  return std::sqrt(maxD2);
}

/// Second half kick of the velocities of particles [i0, i1), fused into the force kernels
/// (c.kick): the forces of a particle are final once its own row and its walls are summed, so
/// the kick needs no pass of its own (the records, not v, are what other rows read). Shared by
/// both kernels (same operations per particle).
template <EffectSet E>
inline void kickRange(StepContext& c, std::size_t i0, std::size_t i1) {
  Particles& p = *c.p;
  const double h = 0.5 * c.dt;
  const double gx = c.gravity[0], gy = c.gravity[1], gz = c.gravity[2];
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  const float* __restrict fx = p.fx.data();
  const float* __restrict fy = p.fy.data();
  const float* __restrict fz = p.fz.data();
  const PairRecord* __restrict rec = p.rec.data();
#pragma omp simd
  for (std::size_t i = i0; i < i1; ++i) {
    double ax, ay, az;
    accelerationOf<E>(fx[i], fy[i], fz[i], rec[i].invMass, gx, gy, gz, ax, ay, az);
    vx[i] += h * ax;
    vy[i] += h * ay;
    if constexpr (!E.has(Effect::Planar2D)) vz[i] += h * az;
  }
  // The spins' half kick waits for the whole pass (kickSpins): later rows still read w.
}

/// The second half kick of every grain's angular velocity, after the force pass's rows: the
/// kernels read each partner's w from its spin record, so a grain's w may change only once no
/// row can read it any more. Called inside the force pass's parallel region, after its loop's
/// barrier (the for below shares the chunks among that region's threads; alone, one thread).
inline void kickSpins(StepContext& c) {
  Particles& p = *c.p;
  const std::size_t n = p.size();
  const float hf = static_cast<float>(0.5 * c.dt);  // as the drift's
  const std::ptrdiff_t chunks = static_cast<std::ptrdiff_t>((n + kChunk - 1) / kChunk);
  // nowait: the region's end is the barrier (a passive wait's wake-up costs ~20 us here).
#pragma omp for schedule(static) nowait
  for (std::ptrdiff_t ch = 0; ch < chunks; ++ch) {
    const std::size_t i0 = static_cast<std::size_t>(ch) * kChunk;
    spinKick(p, hf, i0, std::min(n, i0 + kChunk));
  }
}

/// Distance d = |r_ij|, 1/d and the effective mass 1/(1/m_i + 1/m_j) from d2 = |r_ij|^2 and
/// a = 1/m_i + 1/m_j, with one division and a square root that do not wait for each other:
/// with q = 1/(a d2), m_eff = q d2 and 1/d = d (q a). The direct form (sqrt, then
/// 1/d, then 1/a) chained two divisions behind the sqrt; on Zen 5 that chain was the largest
/// stall of the SIMD kernel (perf annotate). A few ulps from the direct form, identical in both
/// kernels.
template <class T>
inline void pairScalars(T d2, T a, T& d, T& inv, T& mEff) {
  using std::sqrt;
  d = sqrt(d2);
  T q = T(1.0f) / (a * d2);
  inv = d * (q * a);
  mEff = q * d2;
}

/// The fraction of the contact point's tangential velocity that history-free friction's stick
/// would remove in one step (docs/MODEL.md, History-free friction), and its force per unit
/// velocity over m_eff / dt. The contact point of two solid spheres (or a sphere on a wall)
/// answers a tangential impulse with 1 / m_t = 3.5 / m_eff (translation and both spins), so
/// the rate is the fraction over 3.5; a quarter keeps grains with up to 8 touching neighbours
/// stable, as kRollingStop, and never reverses a lone contact's sliding.
inline constexpr float kStickFraction = 0.25f;
inline constexpr float kStickRate = kStickFraction / 3.5f;

/// Force of one contact on particle i under Law (Eqs. 3-5 for the linear laws). n points from
/// the partner to i; (vx, vy, vz) is v_i - v_partner at the centres; (qx, qy, qz) = r_i w_i +
/// r_j w_j for the rotational part; rStar the reduced radius (read only by laws whose
/// kReducedRadius is set). The slip (s*) is the per-slot tangential history. Adds to f, and
/// n x F_t to t (the torque without its factor -r_i, applied in finishRange), where `on` (every
/// lane of the reference, which passes true); returns the normal force. T is float (the
/// reference) or Wide<float>; lanes that are off add exact zeros, so each lane's sum is the
/// reference's.
template <class Law, EffectSet E, class T, class M = bool>
inline T contactForce(const ContactCoefficients& k, T dt, T mEff, T overlap, T rStar, T nx, T ny, T nz, T vx, T vy,
                      T vz, T qx, T qy, T qz, T& sx, T& sy, T& sz, T& fx, T& fy, T& fz, T& tx, T& ty, T& tz,
                      M on = true) {
  using std::abs;
  using std::sqrt;
  const T zero = T(0.0f);
  auto add = [&](T& acc, T v) { acc += selectLanes(on, v, zero); };
  const T mu = T(k.friction);
  const typename Law::template Pair<T> pr = Law::template pair<T>(k, mEff, overlap, rStar);
  T vn = vx * nx + vy * ny + vz * nz;
  T fn = Law::template normal<E.has(Effect::NormalDamping), T>(k, pr, mEff, overlap, vn);
  // NormalClip::Force: no pull. A branch on the per-call constant, not an unconditional max
  // with a -inf floor: that max cost 2 % of a frictionless step (50k pack, pinned).
  if constexpr (E.has(Effect::NormalDamping))
    if (k.clipNormal) fn = maxWide(fn, zero);
  add(fx, fn * nx);
  add(fy, fn * ny);
  add(fz, fn * nz);
  if constexpr (E.has(Effect::Friction)) {
    // Contact-point velocity: v_i - v_j + (w_i r_i + w_j r_j) x (-n). Its normal part is vn:
    // (q x n) . n = 0, so the tangential part is c - vn n (five operations fewer than c . n).
    T cx = vx - (qy * nz - qz * ny);
    T cy = vy - (qz * nx - qx * nz);
    T cz = vz - (qx * ny - qy * nx);
    T utx = cx - vn * nx, uty = cy - vn * ny, utz = cz - vn * nz;
    // NormalClip::Cap and Force: the cap sees the pushing part only.
    T cap = k.clipCap ? mu * abs(maxWide(fn, zero)) : mu * abs(fn);
    constexpr bool kHistory = keepsHistory(E);
    T fsx, fsy, fsz;
    [[maybe_unused]] T ks = zero;
    if constexpr (kHistory) {
      ks = Law::template tangentialStiffness<T>(k, pr);
      // Rotate the stored slip into the current tangent plane, then accumulate.
      T sn = sx * nx + sy * ny + sz * nz;
      sx = sx - sn * nx + utx * dt;
      sy = sy - sn * ny + uty * dt;
      sz = sz - sn * nz + utz * dt;
      fsx = -ks * sx;
      fsy = -ks * sy;
      fsz = -ks * sz;
    } else {
      // No slip kept: a viscous stick that would remove kStickFraction of the contact point's
      // tangential velocity in a step, capped by Coulomb (docs/MODEL.md, History-free friction).
      const T eta = mEff * (T(kStickRate) / dt);
      fsx = zero - eta * utx;
      fsy = zero - eta * uty;
      fsz = zero - eta * utz;
    }
    T fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
    if constexpr (std::is_floating_point_v<T>) {
      if (fs2 > cap * cap) {
        // Coulomb cap of Eq. 4; the slip is shortened to match (sliding). The slip matching a
        // capped force is -F/ks, as a product: three divisions per sliding row were ~10 % of
        // the friction kernel (perf annotate); for the linear laws 1/ks is a per-call constant.
        T scale = cap / sqrt(fs2);
        fsx *= scale;
        fsy *= scale;
        fsz *= scale;
        if constexpr (kHistory) {
          const T invKs = Law::template inverseTangential<T>(k, ks);
          // 0 - x, not -x: a cap of zero (a clipped F_n) gives +0 in both kernels, not a zero
          // whose sign depends on how each rounded the slip before it was capped.
          sx = zero - fsx * invKs;
          sy = zero - fsy * invKs;
          sz = zero - fsz * invKs;
        }
      }
    } else {
      // Only touching lanes: an off lane's numbers are meaningless and would take the branch.
      auto capped = (fs2 > cap * cap) && on;
      if (anyLane(capped)) {
        // The same per lane; lanes not capped keep their values (not x * 1: the slip's
        // -(-ks s) / ks would not round-trip).
        T scale = cap / sqrt(fs2);
        fsx = selectLanes(capped, fsx * scale, fsx);
        fsy = selectLanes(capped, fsy * scale, fsy);
        fsz = selectLanes(capped, fsz * scale, fsz);
        if constexpr (kHistory) {
          const T invKs = Law::template inverseTangential<T>(k, ks);
          sx = selectLanes(capped, zero - fsx * invKs, sx);
          sy = selectLanes(capped, zero - fsy * invKs, sy);
          sz = selectLanes(capped, zero - fsz * invKs, sz);
        }
      }
    }
    T visc = Law::template tangentialDamping<T>(k, pr, mEff);
    T ftx = fsx - visc * utx, fty = fsy - visc * uty, ftz = fsz - visc * utz;
    add(fx, ftx);
    add(fy, fty);
    add(fz, ftz);
    // Torque on i: (-r_i n) x F_t; summed here as n x F_t, the factor -r_i applied once per
    // particle when its sums are final (finishRange): three products fewer per contact.
    add(tx, ny * ftz - nz * fty);
    add(ty, nz * ftx - nx * ftz);
    add(tz, nx * fty - ny * ftx);
  }
  return fn;
}

/// The fraction of the relative spin one contact's rolling torque may remove in a step
/// (docs/MODEL.md, Rolling resistance). 1 would stop a lone contact's relative spin in one
/// step; with N contacts on a grain the capped torques act as a viscous coupling whose explicit
/// step is stable while about N kRollingStop < 2 (Gershgorin on the pair Laplacian of equal
/// grains, each pair weighing 1/2), so a quarter keeps grains with up to 8 touching neighbours
/// stable, and it never reverses a lone contact's relative spin. The price is creep at rest,
/// which scales as 1 / kRollingStop (MODEL.md).
inline constexpr float kRollingStop = 0.25f;

/// Rolling resistance of one contact on particle i (Effect::RollingResistance): a constant
/// torque mu_r R_eff |F_n| against the relative angular velocity w_r = w_i - w_j (Ai, Chen,
/// Rotter & Ooi 2011, model type A), capped so that it removes at most kRollingStop of w_r in
/// one step with the pair's rotational inertia: |M| = min(mu_r R_eff |F_n|, kRollingStop |w_r|
/// / (dt (1/I_i + 1/I_j))). w_r whole, its twist about n included (LIGGGHTS' torsionTorque on):
/// nothing else brakes a grain spinning about its contact normal (friction's contact velocity
/// is zero there), and such spins kept a settled heap's kinetic energy constant.
/// invInertia = 1/I_i + 1/I_j; R_eff = r_i rj / rs (a wall passes rj = rs = 1: R_eff = r_i); fn
/// what contactForce returned, |F_n| as the Coulomb cap takes it. Adds to t the torque divided
/// by -r_i (finishRange's factor), where `on`; one division, and no 1/|w_r| at rest:
///   t += h w_r,  h = min(mu_r |F_n| rj D, kRollingStop |w_r| rs) / max(rs D |w_r|, FLT_MIN),
///   D = dt r_i (1/I_i + 1/I_j).
template <EffectSet E, class T, class M = bool>
inline void rollingTorque(const ContactCoefficients& k, T fn, T dt, T ri, T rj, T rs, T invInertia, T wx, T wy, T wz,
                          T& tx, T& ty, T& tz, M on = true) {
  using std::abs;
  using std::sqrt;
  const T zero = T(0.0f);
  auto add = [&](T& acc, T v) { acc += selectLanes(on, v, zero); };
  const T fnMag = k.clipCap ? abs(maxWide(fn, zero)) : abs(fn);
  // In 2D w is along z.
  T wm = E.has(Effect::Planar2D) ? abs(wz) : sqrt(wx * wx + wy * wy + wz * wz);
  T d = dt * ri * invInertia;
  T h = minWide(T(k.rolling) * fnMag * rj * d, T(kRollingStop) * wm * rs) /
        maxWide(rs * d * wm, T(std::numeric_limits<float>::min()));
  if constexpr (!E.has(Effect::Planar2D)) {
    add(tx, h * wx);
    add(ty, h * wy);
  }
  add(tz, h * wz);
}

/// Stores particle i's force (and torque) sums; in 2D the out-of-plane components are zero.
template <EffectSet E>
inline void storeSums(Particles& p, std::size_t i, float fx, float fy, float fz, float tx, float ty, float tz) {
  p.fx[i] = fx;
  p.fy[i] = fy;
  p.fz[i] = E.has(Effect::Planar2D) ? 0.0f : fz;
  if constexpr (E.has(Effect::Friction)) {
    p.tx[i] = E.has(Effect::Planar2D) ? 0.0f : tx;
    p.ty[i] = E.has(Effect::Planar2D) ? 0.0f : ty;
    p.tz[i] = tz;
  }
}

/// Wall contacts of wall grain g (particle c.wallGrain[g], the candidates found at the last
/// rebuild), added to the pair sums already stored in its force (and torque) columns. Scalar in
/// both kernels, so they agree.
template <EffectSet E, class R = float>
inline void addWalls(StepContext& c, std::size_t g, float dt, ForceTotals& acc) {
  Particles& p = *c.p;
  const std::size_t i = c.wallGrain[g];
  const DepthMode depth = E.has(Effect::Planar2D) ? DepthMode::Ignore : DepthMode::Use;
  const double xi = p.px(i), yi = p.py(i), zi = p.pz(i);
  const PairRecord& me = p.rec[i];  // radius, 1/m and u live in the records only
  const R ri = R(me.radius), imi = R(me.invMass);
  const R vxi = R(me.ux), vyi = R(me.uy), vzi = R(me.uz);
  R wxi = 0, wyi = 0, wzi = 0;
  if constexpr (E.has(Effect::Friction)) {
    wxi = R(p.spin[i].wx);
    wyi = R(p.spin[i].wy);
    wzi = R(p.spin[i].wz);
  }
  R fx = R(p.fx[i]), fy = R(p.fy[i]), fz = R(p.fz[i]), tx = 0, ty = 0, tz = 0;
  if constexpr (E.has(Effect::Friction)) {
    tx = R(p.tx[i]);
    ty = R(p.ty[i]);
    tz = R(p.tz[i]);
  }
  for (std::uint32_t s = c.wallStart[g]; s < c.wallStart[g + 1]; ++s) {
    const WallKernel& w = c.walls[c.wallIndex[s]];
    // Cutoff r_i: beyond it the contact is off whatever the exact distance (overlap <= 0).
    SurfaceDistance sd =
        w.active ? surfaceDistance(w, xi, yi, zi, depth, static_cast<double>(ri)) : SurfaceDistance{1e30, 0, 1, 0};
    R overlap = ri - static_cast<R>(sd.dist);
    if (overlap <= R(0.0f)) {
      if constexpr (keepsHistory(E)) {
        c.wsx[s] = 0;
        c.wsy[s] = 0;
        c.wsz[s] = 0;
      }
      continue;
    }
    R nx = static_cast<R>(sd.nx), ny = static_cast<R>(sd.ny), nz = static_cast<R>(sd.nz);
    R mEff = R(1.0f) / imi;
    R qx = 0, qy = 0, qz = 0, sx = 0, sy = 0, sz = 0;
    if constexpr (E.has(Effect::Friction)) {
      qx = ri * wxi;
      qy = ri * wyi;
      qz = ri * wzi;
    }
    if constexpr (keepsHistory(E)) {
      sx = R(c.wsx[s]);
      sy = R(c.wsy[s]);
      sz = R(c.wsz[s]);
    }
    R bx = fx, by = fy, bz = fz;
    // The wall's surface velocity under the grain: its translation, plus omega x (x - pivot now)
    // at the surface point x = c - dist n for a turning wall (in double, as the geometry).
    double vwx = w.vel[0], vwy = w.vel[1], vwz = w.vel[2];
    if (w.rotating) {
      const double ax = xi - sd.dist * sd.nx - (w.pivot[0] + w.disp[0]);
      const double ay = yi - sd.dist * sd.ny - (w.pivot[1] + w.disp[1]);
      const double az = zi - sd.dist * sd.nz - (w.pivot[2] + w.disp[2]);
      vwx += w.omega[1] * az - w.omega[2] * ay;
      vwy += w.omega[2] * ax - w.omega[0] * az;
      vwz += w.omega[0] * ay - w.omega[1] * ax;
    }
    // Each wall has a law of its own (a wall is a flat body: R* = r_i, m* = m_i).
    [[maybe_unused]] const R fn = withLaw(w.coeff.law, [&](auto law) {
      return contactForce<decltype(law), E, R>(w.coeff, R(dt), mEff, overlap, ri, nx, ny, nz, vxi - static_cast<R>(vwx),
                                               vyi - static_cast<R>(vwy), vzi - static_cast<R>(vwz), qx, qy, qz, sx, sy,
                                               sz, fx, fy, fz, tx, ty, tz);
    });
    // The relative spin is w_i less a turning wall's omega (a drum's shell carries its grains);
    // R_eff = r_i (rj = rs = 1), I_eff = I_i (the wall's inertia is infinite).
    if constexpr (E.has(Effect::RollingResistance)) {
      R rwx = wxi, rwy = wyi, rwz = wzi;
      if (w.rotating) {
        rwx -= static_cast<R>(w.omega[0]);
        rwy -= static_cast<R>(w.omega[1]);
        rwz -= static_cast<R>(w.omega[2]);
      }
      rollingTorque<E, R>(w.coeff, fn, R(dt), ri, R(1.0f), R(1.0f), R(p.spin[i].invInertia), rwx, rwy, rwz, tx, ty, tz);
    }
    if constexpr (keepsHistory(E)) {
      c.wsx[s] = static_cast<float>(sx);
      c.wsy[s] = static_cast<float>(sy);
      c.wsz[s] = static_cast<float>(sz);
    }
    acc.wallForce[0].addChunkTerm(static_cast<double>(fx - bx));
    acc.wallForce[1].addChunkTerm(static_cast<double>(fy - by));
    acc.wallForce[2].addChunkTerm(static_cast<double>(fz - bz));
    // The force on the grain times the wall's surface velocity under it: the wall's power.
    if (vwx != 0.0 || vwy != 0.0 || vwz != 0.0)
      acc.wallPower.addChunkTerm(static_cast<double>(fx - bx) * vwx + static_cast<double>(fy - by) * vwy +
                                 static_cast<double>(fz - bz) * vwz);
    acc.maxOverlap = std::max(acc.maxOverlap, static_cast<double>(overlap));
    ++acc.wallContacts;
  }
  storeSums<E>(p, i, static_cast<float>(fx), static_cast<float>(fy), static_cast<float>(fz), static_cast<float>(tx),
               static_cast<float>(ty), static_cast<float>(tz));
}

/// Walls, the torques' factor -r_i, then the fused half kick of the velocities (the spins'
/// follows the pass: kickSpins), for particles [i0, i1) whose pair sums are stored.
template <EffectSet E, class R = float>
inline void finishRange(StepContext& c, std::size_t i0, std::size_t i1, float dt, ForceTotals& acc) {
  const std::uint32_t* g = std::lower_bound(c.wallGrain, c.wallGrain + c.wallGrains, static_cast<std::uint32_t>(i0));
  for (const std::uint32_t* end = c.wallGrain + c.wallGrains; g != end && *g < i1; ++g)
    addWalls<E, R>(c, static_cast<std::size_t>(g - c.wallGrain), dt, acc);
  if constexpr (E.has(Effect::Friction)) {
    Particles& p = *c.p;
    float* __restrict tx = p.tx.data();
    float* __restrict ty = p.ty.data();
    float* __restrict tz = p.tz.data();
    const PairRecord* __restrict rec = p.rec.data();
#pragma omp simd
    for (std::size_t i = i0; i < i1; ++i) {
      const float r = rec[i].radius;
      tx[i] *= -r;
      ty[i] *= -r;
      tz[i] *= -r;
    }
  }
  if (c.kick) kickRange<E>(c, i0, i1);
}

/// Sums the per-chunk partials in chunk order (thread-count independent).
inline ForceTotals reduceChunks(const ForceTotals* part, std::size_t chunks) {
  ForceTotals total;
  for (std::size_t ch = 0; ch < chunks; ++ch) {
    const ForceTotals& a = part[ch];
    total.maxOverlap = std::max(total.maxOverlap, a.maxOverlap);
    total.pairSlots += a.pairSlots;
    total.wallContacts += a.wallContacts;
    for (int k = 0; k < 3; ++k) total.wallForce[k].add(a.wallForce[k]);
    total.wallPower.add(a.wallPower);
  }
  return total;
}

/// The scalar reference over one offset width (Off: the list's int16 or int32 j - i).
template <class Law, EffectSet E, class Off, class R>
ForceTotals computeForcesOver(StepContext& c, const Off* off) {
  Particles& p = *c.p;
  NeighborList& L = *c.list;
  const std::size_t n = p.size();
  if (!L.packed || L.packedN != n) packRecords<E>(c);
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  c.partials->resize(chunks);  // reuses its capacity: no allocation once warm
  ForceTotals* part = c.partials->data();
  const float dt = static_cast<float>(c.dt);
  // Per axis: a periodic axis has a quantum of its own (PositionFrame::period).
  const PositionFrame& frame = p.frame();
  const float qxq = static_cast<float>(frame.quantumOn(0)), qyq = static_cast<float>(frame.quantumOn(1)),
              qzq = static_cast<float>(frame.quantumOn(2));
  const double qxd = frame.quantumOn(0), qyd = frame.quantumOn(1), qzd = frame.quantumOn(2);
  const PairRecord* rec = p.rec.data();
  const SpinRecord* spin = p.spin.data();
  const int threads = threadsFor(n, c.threads);
  // One parallel region for the pass and the spins' kick after it (one wake-up a step, not two).
  onThreads(threads, [&] {
#pragma omp for schedule(static)
    for (std::ptrdiff_t ch = 0; ch < static_cast<std::ptrdiff_t>(chunks); ++ch) {
      ForceTotals acc;
      const std::size_t begin = static_cast<std::size_t>(ch) * kChunk, end = std::min(n, begin + kChunk);
      for (std::size_t i = begin; i < end; ++i) {
        R fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
        const PairRecord& me = rec[i];
        const R ri = R(me.radius), imi = R(me.invMass);
        R rwxi = 0, rwyi = 0, rwzi = 0;
        if constexpr (E.has(Effect::Friction)) {
          rwxi = ri * R(spin[i].wx);
          rwyi = ri * R(spin[i].wy);
          rwzi = ri * R(spin[i].wz);
        }
        const std::size_t depth = L.depth(i);
        for (std::size_t k = 0; k < depth; ++k) {
          const std::size_t hs = L.historySlot(i, k);  // slot-major entry, shared with the SIMD kernel
          if (off[hs] == 0) break;                     // the end of i's neighbours (padding slots)
          const std::size_t j = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + off[hs]);
          const PairRecord& o = rec[j];
          // Exact integer differences, one rounding to fp32 (docs/MODEL.md, Precision); the fp64
          // reference keeps them exact.
          R dx, dy, dz;
          if constexpr (std::is_same_v<R, float>) {
            dx = fixedDifference(me.qx, o.qx, qxq);
            dy = fixedDifference(me.qy, o.qy, qyq);
            dz = fixedDifference(me.qz, o.qz, qzq);
          } else {
            dx = fixedDifference64(me.qx, o.qx, qxd);
            dy = fixedDifference64(me.qy, o.qy, qyd);
            dz = fixedDifference64(me.qz, o.qz, qzd);
          }
          const R rj = R(o.radius);
          R rs = ri + rj;
          R d2 = dx * dx + dy * dy + dz * dz;
          if (!(d2 > R(0.0f) && d2 < rs * rs)) {  // d2 = 0: the padding's self-pairs (never a real pair)
            if constexpr (keepsHistory(E)) {
              L.sx[hs] = 0;
              L.sy[hs] = 0;
              L.sz[hs] = 0;
            }
            continue;
          }
          R d, inv, mEff;
          pairScalars<R>(d2, imi + R(o.invMass), d, inv, mEff);
          R nx = dx * inv, ny = dy * inv, nz = dz * inv;
          R overlap = rs - d;
          const R rStar = Law::kReducedRadius ? ri * rj / rs : R(0.0f);
          R qx = 0, qy = 0, qz = 0;
          R sx = 0, sy = 0, sz = 0;
          if constexpr (E.has(Effect::Friction)) {
            const SpinRecord& w = spin[j];
            qx = rwxi + rj * R(w.wx);
            qy = rwyi + rj * R(w.wy);
            qz = rwzi + rj * R(w.wz);
          }
          if constexpr (keepsHistory(E)) {
            sx = R(L.sx[hs]);
            sy = R(L.sy[hs]);
            sz = R(L.sz[hs]);
          }
          [[maybe_unused]] const R fn = contactForce<Law, E, R>(
              c.pp, R(dt), mEff, overlap, rStar, nx, ny, nz, R(me.ux) - R(o.ux), R(me.uy) - R(o.uy), R(me.uz) - R(o.uz),
              qx, qy, qz, sx, sy, sz, fx, fy, fz, tx, ty, tz);
          if constexpr (E.has(Effect::RollingResistance)) {
            const SpinRecord& wi = spin[i];
            const SpinRecord& wj = spin[j];
            rollingTorque<E, R>(c.pp, fn, R(dt), ri, rj, rs, R(wi.invInertia) + R(wj.invInertia), R(wi.wx) - R(wj.wx),
                                R(wi.wy) - R(wj.wy), R(wi.wz) - R(wj.wz), tx, ty, tz);
          }
          if constexpr (keepsHistory(E)) {
            L.sx[hs] = static_cast<float>(sx);
            L.sy[hs] = static_cast<float>(sy);
            L.sz[hs] = static_cast<float>(sz);
          }
          acc.maxOverlap = std::max(acc.maxOverlap, static_cast<double>(overlap));
          ++acc.pairSlots;
        }
        storeSums<E>(p, i, static_cast<float>(fx), static_cast<float>(fy), static_cast<float>(fz),
                     static_cast<float>(tx), static_cast<float>(ty), static_cast<float>(tz));
      }
      // As the SIMD kernel: walls, torque factors and the kick per chunk (per grain, in order).
      finishRange<E, R>(c, begin, end, dt, acc);
      part[static_cast<std::size_t>(ch)] = acc;
    }
    // The for's barrier has passed: every row has read its partners' w.
    if constexpr (E.has(Effect::Friction))
      if (c.kick) kickSpins(c);
  });
  return reduceChunks(part, chunks);
}

template <class Law, EffectSet E, class R>
ForceTotals computeForces(StepContext& c) {
  return c.list->withOffsets([&](const auto* off) {
    return computeForcesOver<Law, E, std::remove_cv_t<std::remove_pointer_t<decltype(off)>>, R>(c, off);
  });
}

/// The SIMD kernel over one offset width (Off: the list's int16 or int32 j - i).
template <class Law, EffectSet E, class Off>
ForceTotals computeForcesSimdOver(StepContext& c, const Off* __restrict off) {
  using W = Wide<float>;
  using I = typename IntOf<W>::type;
  constexpr std::size_t kL = kLanes;
  constexpr bool kFriction = E.has(Effect::Friction);
  constexpr bool kRolling = E.has(Effect::RollingResistance);
  constexpr bool kHistory = keepsHistory(E);
  Particles& p = *c.p;
  NeighborList& L = *c.list;
  const std::size_t n = p.size();
  if (!L.packed || L.packedN != n) packRecords<E>(c);
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  c.partials->resize(chunks);
  ForceTotals* part = c.partials->data();
  const float dtf = static_cast<float>(c.dt);
  const W dt(dtf), zero(0.0f);
  // Per axis: a periodic axis has a quantum of its own (PositionFrame::period).
  const W qxq(static_cast<float>(p.frame().quantumOn(0))), qyq(static_cast<float>(p.frame().quantumOn(1))),
      qzq(static_cast<float>(p.frame().quantumOn(2)));
  // A local copy: the history stores (float*) could alias c.pp's floats, which would make
  // every row reload and re-broadcast the coefficients.
  const ContactCoefficients pp = c.pp;
  const PairRecord* rec = p.rec.data();
  const SpinRecord* spin = p.spin.data();
  // Raw views: through the vectors, each history store could alias their data pointers, which
  // the loop then reloaded every row (perf annotate), with friction's registers already short.
  const std::uint32_t* __restrict blockStart = L.blockStart.data();
  float* __restrict hsx = L.sx.data();
  float* __restrict hsy = L.sy.data();
  float* __restrict hsz = L.sz.data();
  static_assert(kChunk % kBlock == 0 && kBlock % kLanes == 0);
  const int threads = threadsFor(n, c.threads);
  // One parallel region for the pass and the spins' kick after it (one wake-up a step, not two).
  onThreads(threads, [&] {
#pragma omp for schedule(static)
    for (std::ptrdiff_t ch = 0; ch < static_cast<std::ptrdiff_t>(chunks); ++ch) {
      ForceTotals acc;
      const std::size_t b0 = static_cast<std::size_t>(ch) * (kChunk / kBlock);
      const std::size_t b1 = std::min((n + kBlock - 1) / kBlock, b0 + kChunk / kBlock);
      for (std::size_t b = b0; b < b1; ++b) {
        const std::size_t depth = (blockStart[b + 1] - blockStart[b]) / kBlock;
        for (std::size_t h = 0; h < kBlock; h += kL) {
          const std::size_t base = b * kBlock + h;
          if (base >= n) break;  // only padding lanes left
          // The lanes' own records (padding lanes are inert: radius 0, and only themselves as partners).
          const PairRecord* recBase = rec + base;  // rows index relative to the lanes' first particle
          const SpinRecord* spinBase = kFriction ? spin + base : nullptr;
          const SelfRow self;
          I qxi, qyi, qzi;
          W ri, imi, vxi, vyi, vzi, rwxi = zero, rwyi = zero, rwzi = zero;
          // The own w and 1/I, kept for the rolling torque (its relative spin w_i - w_j).
          W wxi = zero, wyi = zero, wzi = zero, iii = zero;
          loadRecords<W, I>(recBase, self, qxi, qyi, qzi, ri, imi, vxi, vyi, vzi);
          if constexpr (kRolling) {
            loadSpin<W>(spinBase, self, wxi, wyi, wzi, iii);
            rwxi = ri * wxi;
            rwyi = ri * wyi;
            rwzi = ri * wzi;
          } else if constexpr (kFriction) {
            loadSpin<W>(spinBase, self, rwxi, rwyi, rwzi);
            rwxi = ri * rwxi;
            rwyi = ri * rwyi;
            rwzi = ri * rwzi;
          }
          W fx = zero, fy = zero, fz = zero, tx = zero, ty = zero, tz = zero;
          W maxOv = zero;
          int touching = 0;
          for (std::size_t k = 0; k < depth; ++k) {
            const std::size_t e = blockStart[b] + k * kBlock + h;
            const PartnerRow<Off> row{off + e};
            I qxj, qyj, qzj;
            W rj, imj, uxj, uyj, uzj;
            loadRecords<W, I>(recBase, row, qxj, qyj, qzj, rj, imj, uxj, uyj, uzj);
            W dx = fixedDifference(qxi, qxj, qxq);
            W dy = fixedDifference(qyi, qyj, qyq);
            W dz = fixedDifference(qzi, qzj, qzq);
            W rs = ri + rj;
            W d2 = dx * dx + dy * dy + dz * dz;
            auto on = andLanes(d2 > zero, d2 < rs * rs);  // d2 = 0: the padding's self-pairs
            if (!anyLane(on)) {
              // No lane touches: skip the row (most rows near the end of a block are padding).
              if constexpr (kHistory) {
                storeLanes(hsx + e, zero);
                storeLanes(hsy + e, zero);
                storeLanes(hsz + e, zero);
              }
              continue;
            }
            W d, inv, mEff;
            pairScalars(d2, imi + imj, d, inv, mEff);
            W nx = dx * inv, ny = dy * inv, nz = dz * inv;
            W overlap = rs - d;
            W rStar = zero;
            if constexpr (Law::kReducedRadius) rStar = ri * rj / rs;
            W qx = zero, qy = zero, qz = zero, sx = zero, sy = zero, sz = zero;
            W wxj = zero, wyj = zero, wzj = zero, iij = zero;
            if constexpr (kFriction) {
              if constexpr (kRolling)
                loadSpin<W>(spinBase, row, wxj, wyj, wzj, iij);
              else
                loadSpin<W>(spinBase, row, wxj, wyj, wzj);
              qx = rwxi + rj * wxj;
              qy = rwyi + rj * wyj;
              qz = rwzi + rj * wzj;
            }
            if constexpr (kHistory) {
              sx = loadLanes<W>(hsx + e);
              sy = loadLanes<W>(hsy + e);
              sz = loadLanes<W>(hsz + e);
            }
            [[maybe_unused]] const W fn =
                contactForce<Law, E, W>(pp, dt, mEff, overlap, rStar, nx, ny, nz, vxi - uxj, vyi - uyj, vzi - uzj, qx,
                                        qy, qz, sx, sy, sz, fx, fy, fz, tx, ty, tz, on);
            if constexpr (kRolling)
              rollingTorque<E, W>(pp, fn, dt, ri, rj, rs, iii + iij, wxi - wxj, wyi - wyj, wzi - wzj, tx, ty, tz, on);
            if constexpr (kHistory) {
              storeLanes(hsx + e, selectLanes(on, sx, zero));
              storeLanes(hsy + e, selectLanes(on, sy, zero));
              storeLanes(hsz + e, selectLanes(on, sz, zero));
            }
            maxOv = maxWide(maxOv, selectLanes(on, overlap, zero));
            touching += countLanes(on);
          }
          acc.maxOverlap = std::max(acc.maxOverlap, static_cast<double>(maxLanes(maxOv)));
          acc.pairSlots += static_cast<std::size_t>(touching);
          // Pair sums straight into the columns (padding lanes sum exact zeros); walls and the
          // kick follow per chunk, per particle in order, as the reference.
          storeLanes(&p.fx[base], fx);
          storeLanes(&p.fy[base], fy);
          storeLanes(&p.fz[base], E.has(Effect::Planar2D) ? zero : fz);
          if constexpr (kFriction) {
            storeLanes(&p.tx[base], E.has(Effect::Planar2D) ? zero : tx);
            storeLanes(&p.ty[base], E.has(Effect::Planar2D) ? zero : ty);
            storeLanes(&p.tz[base], tz);
          }
        }
      }
      // Walls, torque factors and the kick once per chunk (the sums of its grains are final):
      // per 16 lanes the short loops and calls were ~15 % of a friction step (perf). The same
      // operations per grain, in the same grain order.
      finishRange<E>(c, b0 * kBlock, std::min(n, b1 * kBlock), dtf, acc);
      part[static_cast<std::size_t>(ch)] = acc;
    }
    // The for's barrier has passed: every row has read its partners' w.
    if constexpr (E.has(Effect::Friction))
      if (c.kick) kickSpins(c);
  });
  return reduceChunks(part, chunks);
}

template <class Law, EffectSet E>
ForceTotals computeForcesSimd(StepContext& c) {
  return c.list->withOffsets([&](const auto* off) { return computeForcesSimdOver<Law, E>(c, off); });
}

}  // namespace dem
