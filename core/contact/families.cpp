#include "core/contact/families.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "core/contact/laws.hpp"
#include "core/error.hpp"
#include "core/validate.hpp"

namespace dem {

namespace {

double reducedMass(const FamilyReference& r) { return r.wall ? r.mass : 0.5 * r.mass; }
double reducedRadius(const FamilyReference& r) { return r.wall ? r.radius : 0.5 * r.radius; }

}  // namespace

FamilyInput grainFamilyInput(const GrainSpec& g) {
  FamilyInput in;
  in.hertzMindlin = g.model == ContactModel::HertzMindlin;
  in.kn = g.kn;
  in.ks = g.ks;
  in.muN = g.muN;
  in.muS = g.muS;
  in.restitution = g.restitution;
  in.friction = g.friction;
  in.rolling = g.rollingFriction;
  in.young = g.youngModulus;
  in.poisson = g.poissonRatio;
  in.otherYoung = g.youngModulus;
  in.otherPoisson = g.poissonRatio;
  return in;
}

FamilyInput wallFamilyInput(const GrainSpec& g, const WallMaterial& m, const WallDefaults& d) {
  FamilyInput in;
  in.hertzMindlin = m.hertzMindlin;
  in.kn = m.kn;
  in.ks = m.ks;
  in.muN = m.damping;
  in.muS = d.muS;
  in.restitution = m.restitution;
  in.friction = m.friction;
  in.rolling = m.rollingFriction;
  in.young = g.youngModulus;
  in.poisson = g.poissonRatio;
  in.otherYoung = m.youngModulus;
  in.otherPoisson = m.poissonRatio;
  return in;
}

FamilyReference familyReference(const SceneSpec& s) {
  const double rMin = smallestRadius(s);
  const GrainBody body = grainBody(s.simulation);
  return {body.mass(s.grain.density, rMin),
          rMin,
          false,
          rMin != largestRadius(s),
          s.simulation.impactSpeed,
          body.inertiaFactor()};
}

double hertzYoungForLinear(double kn, const FamilyReference& ref, double poisson) {
  const double m = reducedMass(ref), rs = reducedRadius(ref), v = ref.impactSpeed;
  const double tc = std::numbers::pi * std::sqrt(m / kn);
  const double d = tc * v / kHertzDuration;  // the peak overlap of a Hertz contact that long
  const double eStar = 15.0 * m * v * v / (16.0 * std::sqrt(rs) * std::pow(d, 2.5));
  return (ref.wall ? 1.0 : 2.0) * (1.0 - poisson * poisson) * eStar;
}

Family deriveFamily(const FamilyInput& in, const FamilyReference& ref, double softening, NormalClip clip,
                    const std::string& field) {
  const double e = in.restitution;
  if (e >= 0.0 && !(e > 0.0 && e <= 1.0)) throw Error(fmt::format("{}restitution must be in (0, 1], got {}", field, e));
  requireNonNegative(in.friction, field + "friction");
  requireNonNegative(in.rolling, field + "rolling_friction");
  const double m = reducedMass(ref);
  Family f;
  f.k.friction = static_cast<float>(in.friction);
  f.k.rolling = static_cast<float>(in.rolling);
  if (!in.hertzMindlin) {
    requirePositive(in.kn, field + "kn");
    requireNonNegative(in.ks, field + "ks");
    requireNonNegative(in.muN, field + "damping");
    requireNonNegative(in.muS, field + "tangential_damping");
    // Softening keeps the damping ratio: mu_n = 2 zeta sqrt(k / m) scales with sqrt(k).
    const double kn = in.kn / softening, ks = in.ks / softening;
    const double muN = e < 0.0 ? in.muN / std::sqrt(softening) : e == 1.0 ? 0.0 : muNFromRestitution(e, kn, m);
    f.k.law = e > 0.0 && e < 1.0 && ref.polydisperse ? LawKind::LinearPair : LawKind::Linear;
    f.k.kn = static_cast<float>(kn);
    f.k.ks = static_cast<float>(ks);
    f.k.muN = static_cast<float>(muN);
    f.k.muS = static_cast<float>(in.muS);
    f.k.pairDamping = static_cast<float>(2.0 * (e > 0.0 && e < 1.0 ? dampingRatio(e) : 0.0) * std::sqrt(kn));
    // From the coefficient as the kernels hold it (fp32), so a derived dt is that of the kernels.
    // Eq. 3 is an underdamped spring only while zeta = mu_n m / (2 sqrt(k m)) < 1: past it the
    // contact time sqrt(k/m - mu_n^2/4) is imaginary (dem info printed "-nan") and the dashpot's
    // explicit step is unstable. The restitution form always gives zeta < 1.
    const double zeta = 0.5 * static_cast<double>(f.k.muN) * std::sqrt(m / kn);
    if (!(zeta < 1.0))
      throw Error(
          fmt::format("{}damping = {} 1/s overdamps the normal contact (damping ratio {:.3g} >= 1 for the "
                      "lightest grain, kn = {} N/m): the linear law needs damping < {:.4g} 1/s (or give a restitution)",
                      field, in.muN, zeta, in.kn, 2.0 * std::sqrt(in.kn / m)));
    // The tangential spring-dashpot acts only with friction; with rotation the relative sliding
    // motion has effective mass f/(1 + f) m_eff, f = I/(m r^2) (1/m_t = 1/m_eff + r^2/I per
    // grain): 2/7 m_eff for solid spheres, 1/3 m_eff for disks, so zeta_t = mu_s m / (2 sqrt(k_s m_t)).
    if (in.friction > 0.0 && in.muS > 0.0 && ks > 0.0) {
      const double slide = ref.inertiaFactor / (1.0 + ref.inertiaFactor);
      const double zetaT = 0.5 * in.muS * m / std::sqrt(ks * slide * m);
      if (!(zetaT < 1.0))
        throw Error(
            fmt::format("{}tangential_damping = {} 1/s overdamps the tangential contact (damping ratio {:.3g} >= 1 "
                        "for the lightest grain, ks = {} N/m): the linear law needs tangential_damping < {:.4g} 1/s",
                        field, in.muS, zetaT, in.ks, 2.0 * std::sqrt(in.ks * slide / m)));
    }
    // The kernels hold fp32 coefficients: a stiffness past fp32's range would be infinite there.
    for (auto [v, name] :
         {std::pair{kn, "kn"}, std::pair{ks, "ks"}, std::pair{muN, "damping"}, std::pair{in.muS, "tangential_damping"}})
      if (!std::isfinite(static_cast<float>(v)))
        throw Error(fmt::format("{}{} = {} is beyond the kernels' fp32 range (3.4e38)", field, name, v));
    f.contactTime = contactTime(kn, static_cast<double>(f.k.muN), m);
    f.stableStep = stableStep(kn, m);
    f.dampingRatio = zeta;
    f.packedStep = kPackedStepFactor * std::sqrt(ref.mass / kn);
  } else {
    requirePositive(in.young, field + "young_modulus");
    if (!(in.poisson > -1.0 && in.poisson < 0.5))
      throw Error(fmt::format("{}poisson_ratio must be in (-1, 0.5), got {}", field, in.poisson));
    requireNonNegative(in.otherYoung, field + "partner young_modulus");
    if (in.muN > 0.0)
      throw Error(
          fmt::format("{}damping = {}: hertz_mindlin takes a restitution, not the linear law's mu_n", field, in.muN));
    const double young = in.young / softening, other = in.otherYoung / softening;
    // A rigid partner (modulus 0) contributes nothing to the compliances.
    const double eStar = other > 0.0 ? effectiveYoung(young, in.poisson, other, in.otherPoisson)
                                     : young / (1.0 - in.poisson * in.poisson);
    const double gShear = young / (2.0 * (1.0 + in.poisson));
    const double gStar =
        other > 0.0 ? effectiveShear(young, in.poisson, other, in.otherPoisson) : gShear / (2.0 - in.poisson);
    f.k.law = LawKind::HertzMindlin;
    f.k.hertzK = static_cast<float>(4.0 / 3.0 * eStar);
    f.k.tangentRatio = static_cast<float>(std::sqrt(8.0 * gStar / (4.0 / 3.0 * eStar)));
    f.k.alpha = static_cast<float>(e > 0.0 ? alphaFromRestitution(e) : 0.0);
    const double rs = reducedRadius(ref);
    f.contactTime = hertzContactTime(eStar, rs, m, ref.impactSpeed);
    f.stableStep = hertzStableStep(eStar, rs, m, ref.impactSpeed);
    // Tsuji's dashpot alpha sqrt(m k_n) is a damping ratio of alpha / 2 at every overlap.
    f.dampingRatio = 0.5 * static_cast<double>(f.k.alpha);
    // The stiffness at the impact's peak, from the stable step 2 sqrt(m / k).
    const double kPeak = 4.0 * m / (f.stableStep * f.stableStep);
    f.packedStep = kPackedStepFactor * std::sqrt(ref.mass / kPeak);
  }
  f.dampedStep = f.stableStep * (std::sqrt(1.0 + f.dampingRatio * f.dampingRatio) - f.dampingRatio);
  setClip(f.k, clip);
  return f;
}

}  // namespace dem
