#pragma once
/// What `dem accuracy` measures of a run and compares between runs. A flow's observables (the
/// discharge curve, residence times per batch, bed height, largest overlap, final kinetic
/// energy, the first-in-first-out and mixing indices) come from a FlowProbe; a binary impact's (restitution, contact time, peak overlap,
/// and their closed forms) from an ImpactProbe. Both are Probes: registered with
/// World::addProbe, the world feeds them after each step; a probe only reads the World, and
/// nothing here prints.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/scenes/scene.hpp"
#include "core/world.hpp"

namespace dem {

/// "Not measured" in the observables and their errors.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Which observables fit a scene.
enum class ProbeKind : std::uint8_t { Flow, Impact };
/// Impact for a scene that places exactly one or two grains and has no emitters (one grain hits
/// a plane wall, two grains hit each other); Flow for every other scene.
ProbeKind probeKindOf(const SceneSpec& s);
/// "flow" or "impact".
const char* probeKindName(ProbeKind k);

/// Residence times of a group of discharged grains: exit time minus the fill time of the
/// grain's batch.
struct ResidenceStats {
  int tag = 0;            ///< the batch's tag (per-batch statistics; 0 for the pooled ones)
  std::size_t count = 0;  ///< grains of the group that left
  double mean = 0.0;      ///< s (0 when count is 0)
  double stddev = 0.0;    ///< s, population standard deviation (0 when count < 2)
};

/// Residence times per batch (ascending tag, only batches that discharged) and over all of them.
struct Residence {
  std::vector<ResidenceStats> batches;
  ResidenceStats all;
  std::size_t unmatched = 0;  ///< exits whose tag no emitter made ([[particle]] grains): left out
};

/// Fill time of the batch that made tag: start + batch * interval of the emitter whose tags
/// [first_tag, first_tag + batches) hold it, s; NaN when no emitter made it.
double fillTime(const std::vector<EmitterSpec>& emitters, int tag);

/// Grains discharged by each of `times` (ascending, s): the exits whose time is <= t.
std::vector<std::size_t> dischargeCurve(const std::vector<ExitRecord>& exits, const std::vector<double>& times);

/// Residence times of the exits, per batch and pooled, with fill times from `emitters`.
Residence residenceTimes(const std::vector<ExitRecord>& exits, const std::vector<EmitterSpec>& emitters);

/// The 95th percentile of the grain centres' y minus `datum`, m (nearest rank; 0 without grains).
double bedHeight(const World& w, double datum);

/// What a FlowProbe measured over a run.
struct FlowObservables {
  double every = 0.0;                   ///< s, the sample interval
  std::vector<double> times;            ///< s, the nominal sample times 0, every, 2 every, ... and the end
  std::vector<std::size_t> discharged;  ///< grains discharged by each of times (dischargeCurve)
  Residence residence;                  ///< from the exits at the end
  double datum = 0.0;                   ///< m, bed heights are measured above it: the outlet plane, else y = 0
  double bedHeight = 0.0;               ///< m, at the end (bedHeight above the datum)
  double maxOverlap = 0.0;              ///< m, largest diagnostics().maxOverlap at the samples
  double kineticEnergy = 0.0;           ///< J, at the end
  std::size_t grains = 0;               ///< grains in the world at the end
  /// First-in-first-out: Goodman and Kruskal's gamma of fill against exit order (FifoIndex,
  /// core/analysis/discharge.hpp); NaN with fewer than two batches among the exits.
  double fifo = kNaN;
  /// Lacey's mixing index at the end (MixingProbe with the scene's output.mixing_* settings);
  /// NaN where it was not measured (the release not reached, too few grains in the cells).
  double lacey = kNaN;
};

class MixingProbe;

/// Samples a flow every `every` seconds of simulated time. The discharge curve is counted from
/// World::exits() at the end on the nominal sample times, so it does not depend on where the
/// steps fall; exit times are those World records (to the step). Lacey's index is sampled by a
/// MixingProbe of its own, at the scene's output.mixing_every.
class FlowProbe : public Probe {
 public:
  /// every: sample interval, s (> 0; throws dem::Error otherwise). Bed heights are measured
  /// above the scene's outlet plane when it has one, else above y = 0.
  FlowProbe(const SceneSpec& spec, double every);
  ~FlowProbe() override;
  FlowProbe(FlowProbe&&) noexcept;
  /// Call once before the first step and after every step: takes a sample (bed height, largest
  /// overlap) whenever the world's time has reached the next sample time.
  void sample(const World& w);
  /// The same, fed by the world (World::addProbe).
  void afterStep(const World& w, StepStatus) override { sample(w); }
  /// The last sample, the final kinetic energy, the discharge curve and the residence times.
  FlowObservables finish(const World& w);

 private:
  void take(const World& w);

  std::vector<EmitterSpec> emitters_;
  OutputSpec output_;
  std::unique_ptr<MixingProbe> mixing_;  // from the first sample with grains
  bool mixingTried_ = false;
  FlowObservables obs_;
  double next_ = 0.0;  // s, the next sample time
};

/// What an ImpactProbe measured of the first contact, and the closed forms of the same impact.
/// Unmeasured or unknown values are NaN (`note` says why).
struct ImpactObservables {
  bool wall = false;                ///< a grain against a plane wall (else two grains)
  std::string wallName;             ///< the wall hit (wall impacts)
  LawKind law = LawKind::Linear;    ///< the law the contact family runs
  double impactSpeed = kNaN;        ///< m/s, normal approach speed where the overlap becomes > 0
  double reboundSpeed = kNaN;       ///< m/s, normal separation speed where it returns to 0
  double restitution = kNaN;        ///< reboundSpeed / impactSpeed
  double contactTime = kNaN;        ///< s, between the two zero crossings of the overlap (interpolated)
  double peakOverlap = kNaN;        ///< m, largest overlap (parabola through the top three steps)
  double askedRestitution = kNaN;   ///< the scene's restitution (or what its Eq. 3 mu_n gives)
  double closedContactTime = kNaN;  ///< s, closed form at the measured impact speed; NaN: none (damped Hertz)
  double closedPeakOverlap = kNaN;  ///< m, the same
  std::string note;                 ///< why something is NaN, or what the closed forms leave out
};

/// Follows the first contact of a binary impact: the overlap at every step, its zero crossings
/// interpolated linearly (O(dt^2) times and speeds), and compares it with the closed forms:
/// linear law t_c = pi / sqrt(k/m* - mu_n^2/4), e = exp(-mu_n t_c / 2) and the damped
/// oscillator's peak; Hertz's undamped peak overlap and duration (Johnson 1985) when the
/// contact is undamped, the asked restitution alone when it is damped (Tsuji's damping gives e
/// exactly; duration and peak have no closed form). Closed forms leave out gravity and clipping.
class ImpactProbe : public Probe {
 public:
  /// Throws dem::Error unless w holds two grains, or one grain and only plane walls.
  explicit ImpactProbe(const World& w);
  /// Call once before the first step and after every step.
  void sample(const World& w);
  /// The same, fed by the world (World::addProbe).
  void afterStep(const World& w, StepStatus) override { sample(w); }
  /// The measurements and the closed forms of the contact family that was hit.
  ImpactObservables finish(const World& w) const;

 private:
  struct State {
    double time = 0.0;     // s
    double overlap = 0.0;  // m, signed: < 0 apart
    double speed = 0.0;    // m/s, normal approach speed (> 0 closing)
    int wall = -1;         // the closest wall (wall impacts)
  };
  State measure(const World& w) const;

  bool wallImpact_ = false;
  bool started_ = false, startedInContact_ = false, separated_ = false, touched_ = false;
  State prev_, prev2_;
  double tIn_ = 0.0, tOut_ = 0.0, vIn_ = 0.0, vOut_ = 0.0, peak_ = 0.0;
  int wall_ = -1;
};

/// One error of a variant: a relative difference; NaN where it cannot be formed (the reference
/// value is 0, or a run did not measure it).
struct ObservableError {
  std::string name;
  double value;
};

/// |v - r| / |r|; 0 when both are 0, NaN when only r is 0 or either is NaN.
double relativeError(double v, double r);

/// A flow's errors against the reference, in this order:
/// - discharge: max over the sample times of |N(t) - N_ref(t)| / N_ref(end) (N_ref(end) at
///   least 1, so a reference that discharged nothing gives the largest count difference);
/// - residence_mean, residence_spread: the pooled mean and standard deviation of the residence
///   time (over all batches), relative;
/// - bed_height (at the end), max_overlap (largest at the samples), kinetic_energy (at the
///   end): relative;
/// - fifo, mixing: the difference of the FIFO index (gamma, -1 .. 1) and of Lacey's index at the
///   end (0 .. about 1), absolute (both are already fractions; NaN where either is unmeasured).
std::vector<ObservableError> flowErrors(const FlowObservables& v, const FlowObservables& ref);
/// An impact's errors against the reference run: restitution, contact_time, peak_overlap, relative.
std::vector<ObservableError> impactErrors(const ImpactObservables& v, const ImpactObservables& ref);
/// An impact's errors against its closed forms: restitution (against the asked value),
/// contact_time and peak_overlap (NaN for a damped Hertz contact), relative.
std::vector<ObservableError> closedFormErrors(const ImpactObservables& v);

}  // namespace dem
