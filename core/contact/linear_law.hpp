#pragma once
/// The paper's linear spring-dashpot contact law (Eqs. 3-5), as stateless evaluators that
/// are templates over the lane type T (float is the reference, Wide<float> the SIMD form).
///
///   Eq. 3  F_n = k_n * delta - mu_n * m * (v_rel . n)
///   Eq. 4  F_s = -mu_s * m * v_t - sign(ds) * min(k_s |ds|, mu |F_n|)
///   Eq. 5  m   = m_i m_j / (m_i + m_j)
///
/// No clamp of F_n at zero by default: as in the paper (and LAMMPS gran/hooke) the dashpot may
/// pull briefly at the end of a contact, which is what makes the analytic restitution exact
/// (NormalClip chooses otherwise).
#include <cmath>
#include <limits>
#include <numbers>

#include "core/contact/coefficients.hpp"

namespace dem {

/// Normal force magnitude of Eq. 3 (positive pushes apart); vn = v_rel . n (negative approaching).
template <class T>
inline T normalForce(T kn, T muN, T mEff, T overlap, T vn) {
  return kn * overlap - muN * mEff * vn;
}

/// Damping ratio zeta of a linear spring-dashpot with restitution e:
/// e = exp(-zeta pi / sqrt(1 - zeta^2))  =>  zeta = -ln e / sqrt(pi^2 + ln^2 e).
inline double dampingRatio(double restitution) {
  double l = std::log(restitution);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

/// mu_n of Eq. 3 that gives restitution e for a pair of effective mass mEff: the dashpot is
/// c = 2 zeta sqrt(k m_eff) and Eq. 3 writes it c = mu_n m_eff, so mu_n = 2 zeta sqrt(k / m_eff).
inline double muNFromRestitution(double restitution, double kn, double mEff) {
  return 2.0 * dampingRatio(restitution) * std::sqrt(kn / mEff);
}

/// Duration of a binary contact under Eq. 3: pi / sqrt(k/m_eff - mu_n^2/4), s.
inline double contactTime(double kn, double muN, double mEff) {
  return std::numbers::pi / std::sqrt(kn / mEff - 0.25 * muN * muN);
}

/// Restitution that Eq. 3 gives: exp(-mu_n t_c / 2).
inline double restitutionOf(double kn, double muN, double mEff) {
  return std::exp(-0.5 * muN * contactTime(kn, muN, mEff));
}

/// Peak overlap of a binary contact under Eq. 3 met at normal speed v, m: the damped oscillator
/// x(t) = v / w_d e^(-mu_n t / 2) sin(w_d t), w_d = sqrt(k/m_eff - mu_n^2/4), is largest where
/// tan(w_d t) = 2 w_d / mu_n. NaN when overdamped.
inline double linearPeakOverlap(double kn, double muN, double mEff, double v) {
  const double wd2 = kn / mEff - 0.25 * muN * muN;
  if (!(wd2 > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double wd = std::sqrt(wd2), t = std::atan2(wd, 0.5 * muN) / wd;
  return v / wd * std::exp(-0.5 * muN * t) * std::sin(wd * t);
}

/// Largest stable velocity-Verlet step for the undamped oscillator: 2 sqrt(m_eff / k), s.
inline double stableStep(double kn, double mEff) { return 2.0 * std::sqrt(mEff / kn); }

/// Per-pair quantities a law derives once per contact (none for the linear laws).
struct NoPairTerms {};

/// Eq. 3-4 with the scene's mu_n: the paper's law, and the one the bench hashes pin.
struct LinearLaw {
  /// Whether the kernels must form the reduced radius R* = r_i r_j / (r_i + r_j).
  static constexpr bool kReducedRadius = false;
  /// The normal spring's stored energy over F_spring * overlap: 1/2 (F grows as the overlap).
  static constexpr double kSpringEnergy = 0.5;
  template <class T>
  using Pair = NoPairTerms;
  template <class T>
  static Pair<T> pair(const ContactCoefficients&, T, T, T) {
    return {};
  }
  /// Eq. 3; without damping the spring alone.
  template <bool Damped, class T>
  static T normal(const ContactCoefficients& k, const Pair<T>&, T mEff, T overlap, T vn) {
    const T kn = T(k.kn);
    if constexpr (Damped)
      return normalForce<T>(kn, T(k.muN), mEff, overlap, vn);
    else
      return kn * overlap;
  }
  template <class T>
  static T tangentialStiffness(const ContactCoefficients& k, const Pair<T>&) {
    return T(k.ks);
  }
  /// 1 / k_t for the slip of a capped force: a per-call constant here.
  template <class T>
  static T inverseTangential(const ContactCoefficients& k, T) {
    return T(1.0f / k.ks);
  }
  /// The tangential dashpot of Eq. 4, mu_s m_eff (N s/m).
  template <class T>
  static T tangentialDamping(const ContactCoefficients& k, const Pair<T>&, T mEff) {
    return T(k.muS) * mEff;
  }
};

/// The same spring with the dashpot set per pair: c = 2 zeta sqrt(k m_eff), so every pair has
/// the asked restitution whatever its masses (the paper's fixed mu_n fits one mass only).
struct LinearPairLaw : LinearLaw {
  template <bool Damped, class T>
  static T normal(const ContactCoefficients& k, const Pair<T>&, T mEff, T overlap, T vn) {
    using std::sqrt;
    const T kn = T(k.kn);
    if constexpr (Damped)
      return kn * overlap - T(k.pairDamping) * sqrt(mEff) * vn;
    else
      return kn * overlap;
  }
};

}  // namespace dem
