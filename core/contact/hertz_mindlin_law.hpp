#pragma once
/// Hertz-Mindlin contact law with Tsuji's viscous damping, as a stateless evaluator over the
/// lane type T (float the reference, Wide<float> the SIMD form), and its closed forms.
///
///   normal      F_n = 4/3 E* a delta - alpha sqrt(m* k_n) v_n,  k_n = 4/3 E* a,  a = sqrt(R* delta)
///   tangential  F_t = -k_t ds - alpha sqrt(m* k_t) v_t, capped at mu |F_n|,  k_t = 8 G* a
///
/// Hertz (1882) for the elastic normal force, Mindlin (1949) for the no-slip tangential
/// stiffness, and the damping of Tsuji, Tanaka & Ishida (Powder Technol. 71, 1992, Eq. 12):
/// eta = alpha sqrt(m* K) delta^(1/4) with K = 4/3 E* sqrt(R*), the same as sqrt(m* k_n) above.
/// With that power of delta the restitution depends on alpha alone, not on the impact speed
/// (tsujiRestitution), so alpha is found from the asked e once (alphaFromRestitution) and every
/// pair, of any masses and radii, gets e. The tangential slip keeps the linear law's history,
/// rotation into the tangent plane and Coulomb cap; its force is the current stiffness times the
/// accumulated slip.
#include <cmath>
#include <numbers>

#include "core/contact/coefficients.hpp"

namespace dem {

/// Pair modulus E* of two materials: 1 / ((1 - nu_1^2) / E_1 + (1 - nu_2^2) / E_2), Pa.
inline double effectiveYoung(double e1, double nu1, double e2, double nu2) {
  return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
}
/// Pair shear modulus G* = 1 / ((2 - nu_1) / G_1 + (2 - nu_2) / G_2), G = E / (2 (1 + nu)), Pa.
inline double effectiveShear(double e1, double nu1, double e2, double nu2) {
  const double g1 = e1 / (2.0 * (1.0 + nu1)), g2 = e2 / (2.0 * (1.0 + nu2));
  return 1.0 / ((2.0 - nu1) / g1 + (2.0 - nu2) / g2);
}

/// Restitution of Tsuji's damped Hertz contact for damping coefficient alpha: the dimensionless
/// impact x'' = -x^(3/2) - alpha x^(1/4) x', x(0) = 0, x'(0) = 1 (the time scaled by
/// (m*/K)^(1/2) L^(-1/4) and the overlap by L, L^(5/4) = v0 (m*/K)^(1/2), which removes v0),
/// integrated by RK4 until x returns to 0; e = -x'(end). Unclipped, as the kernels.
inline double tsujiRestitution(double alpha) {
  auto acc = [&](double x, double v) {
    const double xp = x > 0.0 ? x : 0.0;
    return -xp * std::sqrt(xp) - alpha * std::sqrt(std::sqrt(xp)) * v;
  };
  const double h = 2e-4;  // ~16k steps for a contact lasting ~3.2: e to ~1e-9
  double x = 0.0, v = 1.0;
  for (int k = 0; k < 200000; ++k) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (k > 0 && xn <= 0.0) {
      // The velocity where x crosses zero, interpolated linearly within the step.
      const double s = x / (x - xn);
      return -(v + s * (vn - v));
    }
    if (vn >= 0.0 && xn < x) return 0.0;  // stopped inside the contact: no rebound
    x = xn;
    v = vn;
  }
  return 0.0;
}

/// Tsuji's alpha for restitution e in (0, 1] (bisection on tsujiRestitution, which falls with
/// alpha): 0 for e = 1.
inline double alphaFromRestitution(double e) {
  if (e >= 1.0) return 0.0;
  double lo = 0.0, hi = 1.0;
  while (tsujiRestitution(hi) > e && hi < 1e3) hi *= 2.0;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (tsujiRestitution(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Closed forms of an undamped Hertz impact at relative speed v (Johnson, Contact Mechanics,
/// 1985, Sec. 11.1): peak overlap, peak force and duration.
inline double hertzPeakOverlap(double eStar, double rStar, double mStar, double v) {
  return std::pow(15.0 * mStar * v * v / (16.0 * eStar * std::sqrt(rStar)), 0.4);
}
inline double hertzPeakForce(double eStar, double rStar, double mStar, double v) {
  const double d = hertzPeakOverlap(eStar, rStar, mStar, v);
  return 4.0 / 3.0 * eStar * std::sqrt(rStar) * d * std::sqrt(d);
}
/// The duration of an elastic Hertz impact in units of delta_max / v:
/// 2 int_0^1 dx / sqrt(1 - x^(5/2)).
inline constexpr double kHertzDuration = 2.9432;
/// kHertzDuration delta_max / v (about 2.87 (m*^2 / (R* E*^2 v))^(1/5)).
inline double hertzContactTime(double eStar, double rStar, double mStar, double v) {
  return kHertzDuration * hertzPeakOverlap(eStar, rStar, mStar, v) / v;
}
/// Largest stable velocity-Verlet step at the stiffest point of an impact at speed v: the
/// tangent stiffness dF/ddelta = 2 E* a at the peak overlap, 2 sqrt(m* / k).
inline double hertzStableStep(double eStar, double rStar, double mStar, double v) {
  const double k = 2.0 * eStar * std::sqrt(rStar * hertzPeakOverlap(eStar, rStar, mStar, v));
  return 2.0 * std::sqrt(mStar / k);
}

/// Per-pair terms of Hertz-Mindlin: the normal stiffness k_n = 4/3 E* a and sqrt(m* k_n).
template <class T>
struct HertzPair {
  T kn;    // N/m
  T root;  // sqrt(m* k_n), N s/m per unit alpha
};

/// The law as the kernels see it (see LinearLaw for the interface).
struct HertzMindlinLaw {
  static constexpr bool kReducedRadius = true;
  /// Stored energy over F_spring * overlap: 2/5 (F grows as overlap^(3/2)).
  static constexpr double kSpringEnergy = 0.4;
  template <class T>
  using Pair = HertzPair<T>;
  template <class T>
  static Pair<T> pair(const ContactCoefficients& k, T mEff, T overlap, T rStar) {
    using std::sqrt;
    const T a = sqrt(rStar * overlap);
    const T kn = T(k.hertzK) * a;
    return {kn, sqrt(mEff * kn)};
  }
  template <bool Damped, class T>
  static T normal(const ContactCoefficients& k, const Pair<T>& p, T, T overlap, T vn) {
    if constexpr (Damped)
      return p.kn * overlap - T(k.alpha) * p.root * vn;
    else
      return p.kn * overlap;
  }
  template <class T>
  static T tangentialStiffness(const ContactCoefficients& k, const Pair<T>& p) {
    // k_t = 8 G* a = k_n tangentRatio^2.
    const T r2 = T(k.tangentRatio * k.tangentRatio);
    return p.kn * r2;
  }
  template <class T>
  static T inverseTangential(const ContactCoefficients&, T kt) {
    return T(1.0f) / kt;
  }
  /// alpha sqrt(m* k_t) = alpha sqrt(m* k_n) sqrt(k_t / k_n).
  template <class T>
  static T tangentialDamping(const ContactCoefficients& k, const Pair<T>& p, T) {
    return T(k.alpha * k.tangentRatio) * p.root;
  }
};

}  // namespace dem
