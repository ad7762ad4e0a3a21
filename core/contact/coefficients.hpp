#pragma once
/// Coefficients of one contact family (particle-particle, or one wall against particles), for
/// every law: each law reads its own named fields (core/contact/laws.hpp).
#include <cstdint>

namespace dem {

/// The contact laws. Linear is the paper's Eq. 3 with a fixed mu_n (1/s); LinearPair is the
/// same spring with a dashpot set per pair from the asked restitution (polydisperse scenes);
/// HertzMindlin is Hertz's normal force and Mindlin's tangential stiffness with Tsuji's
/// damping. The kernels are instantiated per law (kernelFor).
enum class LawKind : std::uint8_t { Linear, LinearPair, HertzMindlin };
/// "linear", "linear_pair" or "hertz_mindlin".
inline const char* lawName(LawKind k) {
  return k == LawKind::Linear ? "linear" : k == LawKind::LinearPair ? "linear_pair" : "hertz_mindlin";
}

/// What the normal force may do at the end of a damped contact (a fidelity knob). None: the
/// dashpot may pull (the paper, LAMMPS gran/hooke), and the Coulomb cap uses |F_n|. Cap: the
/// force may pull, but the cap uses the pushing part max(F_n, 0) only. Force: F_n is clipped
/// at zero (no pull; then the restitution is higher than asked for strongly damped contacts).
enum class NormalClip : std::uint8_t { None, Cap, Force };

/// One family's coefficients.
struct ContactCoefficients {
  LawKind law = LawKind::Linear;
  // Linear (Eqs. 3-4).
  float kn = 5.5e5f;      // N/m
  float ks = 5.5e5f;      // N/m
  float muN = 0.0f;       // 1/s, normal viscous coefficient of Eq. 3
  float muS = 0.0f;       // 1/s, tangential viscous coefficient of Eq. 4
  float friction = 0.0f;  // Coulomb mu (every law)
  float rolling = 0.0f;   // rolling friction mu_r (every law; Effect::RollingResistance), dimensionless
  // LinearPair: the dashpot is pairDamping * sqrt(m_eff) = 2 zeta sqrt(k m_eff), N s/m.
  float pairDamping = 0.0f;  // 2 zeta sqrt(kn), sqrt(N/m)
  // HertzMindlin: F_n = hertzK a delta - alpha sqrt(m_eff hertzK a) v_n with the contact
  // radius a = sqrt(R* delta); tangential stiffness 8 G* a = tangentRatio^2 hertzK a, dashpot
  // alpha sqrt(m_eff k_t).
  float hertzK = 0.0f;        // 4/3 E*, Pa
  float alpha = 0.0f;         // Tsuji's damping coefficient from the restitution (dimensionless)
  float tangentRatio = 0.0f;  // sqrt(8 G* / (4/3 E*)): k_t and its dashpot from the normal ones
  // Clipping (NormalClip): where set, F_n = max(F_n, 0), and the cap's force is max(F_n, 0).
  bool clipNormal = false;
  bool clipCap = false;
};

/// Sets the clipping of `clip` in k.
inline void setClip(ContactCoefficients& k, NormalClip clip) {
  k.clipNormal = clip == NormalClip::Force;
  k.clipCap = clip != NormalClip::None;
}

}  // namespace dem
