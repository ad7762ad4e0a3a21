#pragma once
/// Definitions of the step kernels (included by the instantiation files only).
#include <omp.h>

#include <limits>
#include <vector>

#include "core/integrate/stepper.hpp"

namespace dem {

template <EffectSet E>
double kickDrift(StepContext& c) {
  Particles& p = *c.p;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
  const double h = 0.5 * c.dt;
  const double dt = c.dt;
  const double gx = c.gravity[0], gy = c.gravity[1], gz = c.gravity[2];
  double maxD2 = 0.0;
#pragma omp parallel for schedule(static) num_threads(c.threads) reduction(max : maxD2) if (n >= StepContext::kParallelMinParticles)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double im = p.invMass[i];
    double ax = p.fx[i] * im, ay = p.fy[i] * im, az = p.fz[i] * im;
    if constexpr (E.has(Effect::Gravity)) { ax += gx; ay += gy; az += gz; }
    // Half kick, drift, and the velocity predicted at the new time for the damping terms:
    // u = v(n+1/2) + a(n) dt/2 makes Eq. 3's dashpot see v(n+1) to O(dt^2), not v(n+1/2).
    p.vx[i] += h * ax;
    p.vy[i] += h * ay;
    p.x[i] += dt * p.vx[i];
    p.y[i] += dt * p.vy[i];
    p.ux[i] = static_cast<float>(p.vx[i] + h * ax);
    p.uy[i] = static_cast<float>(p.vy[i] + h * ay);
    double dx = p.x[i] - static_cast<double>(p.x0[i]);
    double dy = p.y[i] - static_cast<double>(p.y0[i]);
    double d2 = dx * dx + dy * dy;
    if constexpr (!E.has(Effect::Planar2D)) {
      p.vz[i] += h * az;
      p.z[i] += dt * p.vz[i];
      p.uz[i] = static_cast<float>(p.vz[i] + h * az);
      double dz = p.z[i] - static_cast<double>(p.z0[i]);
      d2 += dz * dz;
    }
    if constexpr (E.has(Effect::Friction)) {
      float ii = p.invInertia[i], hf = static_cast<float>(h);
      p.wx[i] += hf * p.tx[i] * ii;
      p.wy[i] += hf * p.ty[i] * ii;
      p.wz[i] += hf * p.tz[i] * ii;
    }
    // NaN fails every comparison; turn it into +inf so the caller sees it.
    if (!(d2 <= maxD2)) maxD2 = std::isnan(d2) ? std::numeric_limits<double>::infinity() : d2;
  }
  return std::sqrt(maxD2);
}

template <EffectSet E>
void kick(StepContext& c) {
  Particles& p = *c.p;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
  const double h = 0.5 * c.dt;
  const double gx = c.gravity[0], gy = c.gravity[1], gz = c.gravity[2];
#pragma omp parallel for schedule(static) num_threads(c.threads) if (n >= StepContext::kParallelMinParticles)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double im = p.invMass[i];
    double ax = p.fx[i] * im, ay = p.fy[i] * im, az = p.fz[i] * im;
    if constexpr (E.has(Effect::Gravity)) { ax += gx; ay += gy; az += gz; }
    p.vx[i] += h * ax;
    p.vy[i] += h * ay;
    if constexpr (!E.has(Effect::Planar2D)) p.vz[i] += h * az;
    if constexpr (E.has(Effect::Friction)) {
      float ii = p.invInertia[i], hf = static_cast<float>(h);
      p.wx[i] += hf * p.tx[i] * ii;
      p.wy[i] += hf * p.ty[i] * ii;
      p.wz[i] += hf * p.tz[i] * ii;
    }
  }
}

/// Force of one contact on particle i (Eqs. 3-5). n points from the partner to i; (vx, vy, vz)
/// is v_i - v_partner at the centres; (qx, qy, qz) = r_i w_i + r_j w_j for the rotational part.
/// The slip (s*) is the per-slot tangential history. Adds to f and t; returns the normal force.
template <EffectSet E, class T>
inline T contactForce(const ContactCoefficients& k, T dt, T mEff, T overlap, T nx, T ny, T nz, T vx, T vy,
                      T vz, T ri, T qx, T qy, T qz, T& sx, T& sy, T& sz, T& fx, T& fy, T& fz, T& tx, T& ty,
                      T& tz) {
  T vn = vx * nx + vy * ny + vz * nz;
  T fn = k.kn * overlap;
  if constexpr (E.has(Effect::NormalDamping)) fn = normalForce<T>(k.kn, k.muN, mEff, overlap, vn);
  fx += fn * nx;
  fy += fn * ny;
  fz += fn * nz;
  if constexpr (E.has(Effect::Friction)) {
    // Contact-point velocity: v_i - v_j + (w_i r_i + w_j r_j) x (-n).
    T cx = vx - (qy * nz - qz * ny);
    T cy = vy - (qz * nx - qx * nz);
    T cz = vz - (qx * ny - qy * nx);
    T cn = cx * nx + cy * ny + cz * nz;
    T utx = cx - cn * nx, uty = cy - cn * ny, utz = cz - cn * nz;
    // Rotate the stored slip into the current tangent plane, then accumulate.
    T sn = sx * nx + sy * ny + sz * nz;
    sx = sx - sn * nx + utx * dt;
    sy = sy - sn * ny + uty * dt;
    sz = sz - sn * nz + utz * dt;
    T fsx = -k.ks * sx, fsy = -k.ks * sy, fsz = -k.ks * sz;
    T fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
    T cap = k.friction * std::abs(fn);
    if (fs2 > cap * cap) {
      // Coulomb cap of Eq. 4; the slip is shortened to match (sliding).
      T scale = cap / std::sqrt(fs2);
      fsx *= scale; fsy *= scale; fsz *= scale;
      sx = -fsx / k.ks; sy = -fsy / k.ks; sz = -fsz / k.ks;
    }
    T visc = k.muS * mEff;
    T ftx = fsx - visc * utx, fty = fsy - visc * uty, ftz = fsz - visc * utz;
    fx += ftx; fy += fty; fz += ftz;
    // Torque on i: (-r_i n) x F_t.
    tx += -ri * (ny * ftz - nz * fty);
    ty += -ri * (nz * ftx - nx * ftz);
    tz += -ri * (nx * fty - ny * ftx);
  }
  return fn;
}

template <EffectSet E>
ForceTotals computeForces(StepContext& c) {
  Particles& p = *c.p;
  NeighborList& L = *c.list;
  const std::size_t n = p.size();
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  c.partials->resize(chunks);  // reuses its capacity: no allocation once warm
  ForceTotals* part = c.partials->data();
  const DepthMode depth = E.has(Effect::Planar2D) ? DepthMode::Ignore : DepthMode::Use;
  const float dt = static_cast<float>(c.dt);
#pragma omp parallel for schedule(static) num_threads(c.threads) if (static_cast<std::ptrdiff_t>(n) >= StepContext::kParallelMinParticles)
  for (std::ptrdiff_t ch = 0; ch < static_cast<std::ptrdiff_t>(chunks); ++ch) {
    ForceTotals acc;
    std::size_t end = std::min(n, (static_cast<std::size_t>(ch) + 1) * kChunk);
    for (std::size_t i = static_cast<std::size_t>(ch) * kChunk; i < end; ++i) {
      float fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
      const double xi = p.x[i], yi = p.y[i], zi = p.z[i];
      const float ri = p.radius[i], imi = p.invMass[i];
      const float vxi = p.ux[i], vyi = p.uy[i], vzi = p.uz[i];
      float wxi = 0, wyi = 0, wzi = 0;
      if constexpr (E.has(Effect::Friction)) { wxi = p.wx[i]; wyi = p.wy[i]; wzi = p.wz[i]; }
      for (std::uint32_t s = L.start[i]; s < L.start[i + 1]; ++s) {
        std::uint32_t j = L.j[s];
        // Differences in double, then fp32: the overlap keeps its digits (README, Precision).
        float dx = static_cast<float>(xi - p.x[j]);
        float dy = static_cast<float>(yi - p.y[j]);
        float dz = static_cast<float>(zi - p.z[j]);
        float rs = ri + p.radius[j];
        float d2 = dx * dx + dy * dy + dz * dz;
        if (d2 >= rs * rs) {
          if constexpr (E.has(Effect::Friction)) { L.sx[s] = 0; L.sy[s] = 0; L.sz[s] = 0; }
          continue;
        }
        float d = std::sqrt(d2);
        float inv = 1.0f / d;
        float nx = dx * inv, ny = dy * inv, nz = dz * inv;
        float overlap = rs - d;
        float mEff = 1.0f / (imi + p.invMass[j]);
        float qx = 0, qy = 0, qz = 0;
        float sx = 0, sy = 0, sz = 0;
        if constexpr (E.has(Effect::Friction)) {
          float rj = p.radius[j];
          qx = ri * wxi + rj * p.wx[j]; qy = ri * wyi + rj * p.wy[j]; qz = ri * wzi + rj * p.wz[j];
          sx = L.sx[s]; sy = L.sy[s]; sz = L.sz[s];
        }
        contactForce<E, float>(c.pp, dt, mEff, overlap, nx, ny, nz, vxi - p.ux[j], vyi - p.uy[j], vzi - p.uz[j],
                               ri, qx, qy, qz, sx, sy, sz, fx, fy, fz, tx, ty, tz);
        if constexpr (E.has(Effect::Friction)) { L.sx[s] = sx; L.sy[s] = sy; L.sz[s] = sz; }
        acc.maxOverlap = std::max(acc.maxOverlap, static_cast<double>(overlap));
        ++acc.pairSlots;
      }
      // Walls: the candidates found at the last rebuild.
      for (std::uint32_t s = c.wallStart[i]; s < c.wallStart[i + 1]; ++s) {
        const WallKernel& w = c.walls[c.wallIndex[s]];
        SurfaceDistance sd = w.active ? surfaceDistance(w, xi, yi, zi, depth) : SurfaceDistance{1e30, 0, 1, 0};
        float overlap = ri - static_cast<float>(sd.dist);
        if (overlap <= 0.0f) {
          if constexpr (E.has(Effect::Friction)) { c.wsx[s] = 0; c.wsy[s] = 0; c.wsz[s] = 0; }
          continue;
        }
        float nx = static_cast<float>(sd.nx), ny = static_cast<float>(sd.ny), nz = static_cast<float>(sd.nz);
        float mEff = 1.0f / imi;
        float qx = 0, qy = 0, qz = 0, sx = 0, sy = 0, sz = 0;
        if constexpr (E.has(Effect::Friction)) {
          qx = ri * wxi; qy = ri * wyi; qz = ri * wzi;
          sx = c.wsx[s]; sy = c.wsy[s]; sz = c.wsz[s];
        }
        float bx = fx, by = fy, bz = fz;
        contactForce<E, float>(w.coeff, dt, mEff, overlap, nx, ny, nz, vxi - static_cast<float>(w.vel[0]),
                               vyi - static_cast<float>(w.vel[1]), vzi - static_cast<float>(w.vel[2]), ri, qx, qy,
                               qz, sx, sy, sz, fx, fy, fz, tx, ty, tz);
        if constexpr (E.has(Effect::Friction)) { c.wsx[s] = sx; c.wsy[s] = sy; c.wsz[s] = sz; }
        acc.wallForce[0] += static_cast<double>(fx - bx);
        acc.wallForce[1] += static_cast<double>(fy - by);
        acc.wallForce[2] += static_cast<double>(fz - bz);
        acc.maxOverlap = std::max(acc.maxOverlap, static_cast<double>(overlap));
        ++acc.wallContacts;
      }
      p.fx[i] = fx; p.fy[i] = fy;
      p.fz[i] = E.has(Effect::Planar2D) ? 0.0f : fz;
      if constexpr (E.has(Effect::Friction)) {
        p.tx[i] = E.has(Effect::Planar2D) ? 0.0f : tx;
        p.ty[i] = E.has(Effect::Planar2D) ? 0.0f : ty;
        p.tz[i] = tz;
      }
    }
    part[static_cast<std::size_t>(ch)] = acc;
  }
  ForceTotals total;
  for (std::size_t ch = 0; ch < chunks; ++ch) {
    const ForceTotals& a = part[ch];
    total.maxOverlap = std::max(total.maxOverlap, a.maxOverlap);
    total.pairSlots += a.pairSlots;
    total.wallContacts += a.wallContacts;
    for (int k = 0; k < 3; ++k) total.wallForce[k] += a.wallForce[k];
  }
  return total;
}

}  // namespace dem
