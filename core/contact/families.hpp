#pragma once
/// The one place that turns a scene's contact inputs into a family's kernel coefficients, its
/// contact time and its stable step, for every law (World::setup calls it per family).
#include <string>

#include "core/contact/coefficients.hpp"
#include "core/scenes/scene.hpp"

namespace dem {

/// The inputs of one contact family: particle-particle, or particle-wall.
struct FamilyInput {
  bool hertzMindlin = false;  // the Hertz-Mindlin law, else linear
  // Linear inputs.
  double kn = 0.0, ks = 0.0;  // N/m
  double muN = 0.0;           // 1/s, Eq. 3 coefficient when no restitution is given
  double muS = 0.0;           // 1/s, Eq. 4 viscous coefficient
  // Both laws.
  double restitution = -1.0;  // (0, 1]; < 0: not given
  double friction = 0.0;
  double rolling = 0.0;  // rolling friction mu_r (dimensionless)
  // Hertz-Mindlin inputs: the grain's material and the partner's (a grain, or a wall; a wall
  // of modulus 0 is rigid).
  double young = 0.0, poisson = 0.3;
  double otherYoung = 0.0, otherPoisson = 0.3;
};

/// What the family's reference pair looks like: the lightest grain (and its radius), against
/// an equal grain or a wall, and whether grains differ in mass (then a linear law's damping is
/// set per pair).
struct FamilyReference {
  double mass = 0.0;    // kg, the lightest grain
  double radius = 0.0;  // m, its radius
  bool wall = false;    // against a wall (m* = m, R* = r) or an equal grain (m* = m/2, R* = r/2)
  bool polydisperse = false;
  double impactSpeed = 1.0;    // m/s (Hertz: contact time and stable step are quoted there)
  double inertiaFactor = 0.4;  // I / (m r^2) of the grains: 2/5 solid spheres, 1/2 disks
};

/// The grain-pair family's inputs (the grains' own material on both sides).
FamilyInput grainFamilyInput(const GrainSpec& g);
/// A wall's family inputs: the grain's material against the wall's (the scene's wall defaults
/// merged into m by the parser; the tangential dashpot is the defaults').
FamilyInput wallFamilyInput(const GrainSpec& g, const WallMaterial& m, const WallDefaults& d);
/// The grain-pair reference of a scene: its smallest grain (radii already validated; a disk's
/// mass in 2D, a sphere's in 3D), and whether grains differ in size; against walls, the same
/// with wall = true.
FamilyReference familyReference(const SceneSpec& s);

/// A family ready for the kernels.
struct Family {
  ContactCoefficients k;
  double contactTime = 0.0;  // s, of the reference pair
  double stableStep = 0.0;   // s, velocity-Verlet limit of the reference pair (undamped, one contact)
  /// Normal damping ratio zeta of the reference pair (0 undamped; < 1: the derivation refuses
  /// an overdamped contact).
  double dampingRatio = 0.0;
  /// s, the limit lowered by the dashpot: stableStep (sqrt(1 + zeta^2) - zeta), the central
  /// difference bound of a damped oscillator (2 / omega0 (sqrt(1 + zeta^2) - zeta)).
  double dampedStep = 0.0;
  /// s, the multi-contact guideline kPackedStepFactor sqrt(m / k) of a packed bed (m the
  /// reference grain's mass, k the family's stiffness: O'Sullivan & Bray 2004, 3D with rotation).
  double packedStep = 0.0;
};

/// O'Sullivan & Bray (2004), Eng. Comput. 21: the critical step of a 3D assembly with rotation
/// and many contacts per grain is about 0.17 sqrt(m / k_max) (Otsubo, O'Sullivan & Shire 2017
/// measure it falling with the coordination number). Used for 2D too, where it is conservative.
inline constexpr double kPackedStepFactor = 0.17;

/// Derives a family; every stiffness divided by `softening` at the same restitution. Throws
/// dem::Error naming the field (`field` is its prefix: "grain." or "wall 'floor' ") and the
/// value on bad input.
Family deriveFamily(const FamilyInput& in, const FamilyReference& ref, double softening, NormalClip clip,
                    const std::string& field);

/// Young's modulus of a Hertz contact as long as a linear one of stiffness kn at impact speed v
/// (same reference pair): E* from t_c = kHertzDuration delta_max / v, then E = 2 (1 - nu^2) E* for a
/// grain pair, (1 - nu^2) E* against a rigid wall.
double hertzYoungForLinear(double kn, const FamilyReference& ref, double poisson);

}  // namespace dem
