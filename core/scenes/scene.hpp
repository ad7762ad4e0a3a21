#pragma once
/// A scene: everything a run needs, in SI units. Parsed from TOML (scene_file.hpp) or built
/// in code (packing.hpp); World validates and derives the rest.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/contact/coefficients.hpp"
#include "core/geometry/shapes.hpp"
#include "core/spatial/cell_grid.hpp"
#include "core/state/particles.hpp"

namespace dem {

/// The contact model a scene asks for (the kernels' LawKind follows from it: a linear scene
/// whose grains differ in mass and that gives a restitution runs LinearPair).
enum class ContactModel : std::uint8_t { Linear, HertzMindlin };

/// Named settings of the accuracy knobs (core/scenes/fidelity.hpp): AsWritten keeps the scene's
/// own values; the others set dt, softening, skin and clipping.
enum class Fidelity : std::uint8_t { AsWritten, Reference, Paper, Fast, Interactive };

/// Time stepping and global parameters.
struct SimulationSpec {
  Dimension dimension = Dimension::Three;
  /// m, the disks' thickness in 2D (their mass is rho pi r^2 thickness). 1 m is PFC2D's
  /// unit-thickness convention, which the paper's 2D study (and most 2D DEM) used: per metre of
  /// depth, so its Table 1 stiffnesses meet the masses they were chosen for. 3D ignores it.
  double thickness = 1.0;
  double dt = 0.0;                           // s; 0 derives dt = dtSafety * contact time
  double dtSafety = 0.1;                     // fraction of the shortest contact time when dt is derived
  double dtCeiling = 0.0;                    // s; a derived dt no larger than this (0: none; the reference preset)
  double until = 1.0;                        // s, end time of `dem run`
  Eigen::Vector3d gravity{0.0, -9.81, 0.0};  // m/s^2
  double skin = 0.0;                         // m, Verlet skin; 0 means 0.2 * the largest grain diameter
  int threads = 0;                           // 0: all hardware threads
  /// Split over processes: a build chooses the slabs again when the last build's bounds would
  /// leave the largest process more than this share over the mean (0: at every build).
  double rebalanceAbove = 0.05;
  /// Every stiffness (k_n, k_s, Young's modulus) divided by this at the same restitution; an
  /// explicit dt grows with the contact time (same steps per contact). 1: as written.
  double softening = 1.0;
  NormalClip clip = NormalClip::None;  ///< what the normal force may do at the end of a contact
  /// Friction keeps each contact's tangential slip (Eq. 4's spring, "full") or keeps none
  /// ("none": a viscous stick capped by Coulomb, docs/MODEL.md, History-free friction).
  bool frictionHistory = true;
  /// m/s: the impact speed at which the Hertz law's contact time and stable step are quoted
  /// (its stiffness grows with the speed).
  double impactSpeed = 1.0;
  Fidelity fidelity = Fidelity::AsWritten;  ///< the preset applied (informational once applied)
  /// Kernel arithmetic: fp32 (the SIMD kernel) or fp64 (the scalar kernel in double, to measure
  /// fp32's error; several times slower).
  bool fp64 = false;
  /// What the emitters' random draws (site jitter, grain sizes) hash with their batch and site:
  /// another seed gives another valid fill of the same scene; 0 gives the fill of the scenes
  /// written before the seed existed.
  std::uint64_t seed = 0;
  /// Periodic boundaries ([simulation] periodic_x / _y / _z = [lo, hi], m): along such an axis a
  /// grain leaving at hi comes back at lo and grains near the two ends touch across the seam
  /// (docs/MODEL.md, Periodic boundaries). Walls are not repeated across it.
  struct Period {
    bool on = false;
    double lo = 0.0, hi = 0.0;
  };
  Period periodic[3];
};

/// Grain material and the particle-particle contact family (paper Table 1: k_np, k_sp, mu_p).
struct GrainSpec {
  ContactModel model = ContactModel::Linear;
  double youngModulus = 0.0;     // Pa (hertz_mindlin)
  double poissonRatio = 0.3;     // (hertz_mindlin)
  double density = 1000.0;       // kg/m^3
  double kn = 5.5e5;             // N/m
  double ks = 5.5e5;             // N/m
  double muN = 0.0;              // 1/s, Eq. 3 damping; ignored when restitution is set
  double restitution = -1.0;     // (0, 1]; < 0: use muN
  double muS = 0.0;              // 1/s, Eq. 4 viscous tangential coefficient
  double friction = 0.0;         // Coulomb mu
  double rollingFriction = 0.0;  // rolling friction mu_r (dimensionless; docs/MODEL.md)
};

/// Default particle-wall contact family (Table 1: k_nw, k_sw, mu_w); walls may override.
struct WallDefaults {
  ContactModel model = ContactModel::Linear;
  double youngModulus = 0.0;  // Pa; 0: a rigid wall (hertz_mindlin)
  double poissonRatio = 0.3;
  double kn = 3e6;
  double ks = 3e6;
  double muN = 0.0;
  double restitution = -1.0;
  double muS = 0.0;
  double friction = 0.0;
  double rollingFriction = 0.0;
};

/// Fills a box with grains in batches, each batch its own tag (colour layer).
struct EmitterSpec {
  Eigen::Vector3d min{0, 0, 0}, max{0, 0, 0};  // m, region
  /// How a site's radius is drawn. One: `radius`. Uniform: uniform in [radiusMin, radiusMax]
  /// by number. UniformVolume: by volume (mass), each radius interval of equal width carrying
  /// equal mass: number density ~ r^-3 (spheres) or r^-2 (disks). Discrete: `radii` with
  /// `fractions`, by number or by volume (`by`).
  enum class Sizes : std::uint8_t { One, Uniform, UniformVolume, Discrete };
  /// What Discrete's fractions count: grains, or their volume (mass).
  enum class FractionsBy : std::uint8_t { Number, Volume };
  Sizes sizes = Sizes::One;
  double radius = 0.005;                    // m (One)
  double radiusMin = 0.0, radiusMax = 0.0;  // m (Uniform, UniformVolume)
  std::vector<double> radii;                // m (Discrete)
  std::vector<double> fractions;            // one per radius, > 0, summing to 1 (Discrete)
  FractionsBy by = FractionsBy::Number;
  int batches = 1;
  double start = 0.0;     // s, time of the first batch
  double interval = 0.1;  // s, between batches
  int perBatch = 0;       // most grains per batch; 0 = as many as fit
  /// Cubic: sites on a cube grid (loose, 0.45 at spacing 1.05). Fcc: square layers stacked
  /// into each other's hollows (3D; a hexagonal lattice for 2D disks): 12 (6) neighbours at the
  /// spacing, so a bed settles at once under gravity. (Tried bcc first: frictionless grains
  /// wedge its gapped square layers apart and the bed collapsed for 0.1 s.)
  enum class Lattice { Cubic, Fcc };
  Lattice lattice = Lattice::Cubic;
  double spacing = 1.05;              // nearest-site distance in largest diameters (> 1: no initial overlap)
  double jitter = 0.02;               // random offset in largest diameters (keeps the pack from being a crystal)
  Eigen::Vector3d velocity{0, 0, 0};  // m/s, initial
  double randomSpeed = 0.0;           // m/s added to velocity in a direction drawn per grain (a gas)
  int firstTag = 0;                   // tag of the first batch
};

/// The discharge: at `time` the named wall is removed or starts moving.
struct ReleaseSpec {
  enum class Action { None, Remove, Move };
  Action action = Action::None;
  double time = 0.0;  // s
  std::string wall;
  Eigen::Vector3d velocity{0, 0, 0};  // m/s (Move)
};

/// The discharge plane: a grain whose centre first goes below y has left the dryer (its exit
/// time is recorded). Grains below removeBelow are deleted. They are two planes because a
/// metering bottom wall carries the column: deleting grains at the exit plane would take the
/// support away and let the column fall freely instead of at the wall's speed.
struct OutletSpec {
  bool enabled = false;
  double y = 0.0;                                                 // m
  double removeBelow = -std::numeric_limits<double>::infinity();  // m
};

/// What `dem run` writes and how often.
struct OutputSpec {
  double seriesEvery = 0.01;   // s, series.csv rows
  double vtkEvery = 0.1;       // s, VTK snapshots (0: none)
  double checkpointEvery = 0;  // s, 0: only at the end
  /// The dryer study's measures (core/io/measures.hpp): exits.csv, residence.csv, mixing.csv,
  /// measures.json. Off: nothing is sampled or written.
  bool measures = false;
  double mixingEvery = 0.05;  // s, Lacey's index from the release on
  double mixingCell = 0.0;    // m, mixing cells' side; 0: 4 of the largest grain diameters
  /// What labels a grain for Lacey's index: the half of the bed it was in at the release (the
  /// paper's Fig. 4), or its size (small or large: a rotating drum's segregation).
  enum class MixingLabel { Halves, Size };
  MixingLabel mixingBy = MixingLabel::Halves;
  double jamWindow = 0.25;  // s, a discharge with no exit this long while grains remain has stalled
  /// The Galton board's bins (core/analysis/profile.hpp): with the measures, the grains are
  /// counted at the end by x in histogramBins equal bins over [histogramX0, histogramX1)
  /// (histogram.csv, measures.json). 0 bins: no histogram.
  double histogramX0 = 0.0, histogramX1 = 0.0;  // m
  int histogramBins = 0;
  /// The free surface's angle seen along z (core/analysis/surface.hpp), with the measures:
  /// sampled every surfaceEvery s (0: not sampled) from surfaceFrom on, in columns surfaceColumn
  /// wide (0: two of the largest grain diameters); surface.csv, measures.json.
  double surfaceEvery = 0.0, surfaceFrom = 0.0, surfaceColumn = 0.0;
};

/// The body the scene's grains are: disks of simulation.thickness in 2D, else solid spheres.
GrainBody grainBody(const SimulationSpec& s);

/// The largest and smallest radius an emitter can draw, m (its lattice is spaced for the largest).
double largestRadius(const EmitterSpec& e);
double smallestRadius(const EmitterSpec& e);

/// A bad field of a spec: its name (relative to the spec's table) and what is wrong with it.
struct FieldProblem {
  std::string field;
  std::string what;
};
/// What is wrong with an emitter's sizes, if anything: radii > 0 and finite, radius_max >=
/// radius_min, one fraction > 0 per radius, fractions summing to 1 within 1e-6.
std::optional<FieldProblem> sizeProblem(const EmitterSpec& e);

struct SceneSpec;
/// The largest and smallest grain radius a scene places (emitters and [[particle]]s), m; 0 and
/// +inf when it places none.
double largestRadius(const SceneSpec& s);
double smallestRadius(const SceneSpec& s);
/// Whether a scene has friction anywhere (grain.friction or a wall's friction > 0): the
/// Friction effect, its spins and (unless friction_history = "none") its slip.
bool hasFriction(const SceneSpec& s);

/// A whole scene.
struct SceneSpec {
  std::string name = "scene";
  SimulationSpec simulation;
  GrainSpec grain;
  WallDefaults wallDefaults;
  std::vector<Wall> walls;
  std::vector<EmitterSpec> emitters;
  std::vector<ParticleInit> particles;  ///< grains placed one by one at t = 0 ([[particle]])
  ReleaseSpec release;
  OutletSpec outlet;
  OutputSpec output;
  std::string source;  ///< TOML text the scene came from (kept in checkpoints)
};

}  // namespace dem
