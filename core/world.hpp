#pragma once
/// The engine's API: a World built from a scene, advanced one step at a time.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "core/contact/effects.hpp"
#include "core/contact/laws.hpp"
#include "core/geometry/wall_bins.hpp"
#include "core/geometry/wall_kernel.hpp"
#include "core/integrate/stepper.hpp"
#include "core/parallel/comm.hpp"
#include "core/scenario/emitters.hpp"
#include "core/scenario/probe.hpp"
#include "core/scenario/release.hpp"
#include "core/scenes/scene.hpp"
#include "core/spatial/cell_grid.hpp"
#include "core/state/particles.hpp"

namespace dem {

/// What happened in a step; flags to act on, not errors thrown from the hot path.
enum class StepStatus : std::uint32_t {
  Ok = 0,
  Rebuilt = 1u << 0,           ///< sorted and rebuilt the neighbour list (informational)
  ParticlesAdded = 1u << 1,    ///< an emitter batch came in (informational)
  ParticlesRemoved = 1u << 2,  ///< the outlet removed grains (informational)
  Released = 1u << 3,          ///< the release event fired (informational)
  LargeOverlap = 1u << 4,      ///< some overlap exceeds 10 % of a radius: dt or stiffness too loose; warn
  NonFinite = 1u << 5,         ///< a velocity is NaN/inf or a grain jumped > 2 skins: stop the run and report
};
constexpr StepStatus operator|(StepStatus a, StepStatus b) {
  return static_cast<StepStatus>(static_cast<std::uint32_t>(a) | static_cast<std::uint32_t>(b));
}
constexpr bool any(StepStatus s, StepStatus f) {
  return (static_cast<std::uint32_t>(s) & static_cast<std::uint32_t>(f)) != 0;
}

/// A grain that crossed the outlet plane: the end of the step in which its centre first went
/// below it (every step is checked; only grains near the plane are looked at).
struct ExitRecord {
  std::uint32_t id;
  std::int32_t tag;
  double time;  // s
  double x;     // m, the centre's x at that step (which gap it came through)
  double mass;  // kg
};

/// Summary quantities of the current state.
struct Diagnostics {
  double kineticEnergy = 0.0;  // J (translational + rotational)
  double maxOverlap = 0.0;     // m, in the last force evaluation
  std::size_t contacts = 0;    // touching pairs (particle-particle + particle-wall)
  std::size_t wallContacts = 0;
  double wallForce[3] = {0, 0, 0};  // N, sum of forces the walls exert on grains
  std::size_t discharged = 0;       // grains that crossed the outlet plane (exits)
};

/// The energy account of a run (World::energies), J. Potential is -m g.x (zero at the origin);
/// elastic, what the springs of the touching contacts hold (normal and tangential, grains and
/// walls); wallWork, what moving walls did on the grains; inserted, what placed grains brought
/// (their kinetic and potential energy, and the springs of overlaps they were placed with);
/// removed, what the outlet took away. What is left is dissipated: by the dashpots, friction,
/// rolling resistance, the clip, and by the integrator's error, which can make it fall
/// (energy created: EnergyWatch).
struct EnergyBudget {
  double kinetic = 0.0, potential = 0.0, elastic = 0.0, wallWork = 0.0, inserted = 0.0, removed = 0.0;
  double dissipated() const { return inserted + wallWork - removed - (kinetic + potential + elastic); }
};

/// Time-step figures derived from the scene.
struct TimeStepInfo {
  double contactTime;    // s, shortest binary contact duration (Eq. 3, both families)
  double dtStable;       // s, 2 sqrt(m_eff / k) of the stiffest family that can occur (inf: none); refused at
  double dt;             // s, the step used
  double dtDamped;       // s, dtStable lowered by the dashpot: (sqrt(1 + zeta^2) - zeta) of it; warned above
  double dtPacked;       // s, the packed-bed guideline 0.17 sqrt(m / k) of grain pairs (inf: none); warned above
  std::string stableBy;  // the family that sets dtStable ("grain pairs", "wall 'floor'")
};

/// Bounds beyond which a scene is refused before it runs (set-up would hang or the run never end).
inline constexpr double kMaxCoordinate = 1e6;  ///< m, |x| of a grain or an emitter region
inline constexpr double kMaxGrains = 1e9;      ///< grains the emitters and [[particle]] list may place
/// Lattice sites of one emitter batch: each is tested against the walls even where per_batch
/// caps the grains, so a region mistyped a million times too large (with per_batch) would set
/// up for minutes placing nothing beyond the walls.
inline constexpr double kMaxSites = 1e8;
inline constexpr double kMaxSteps = 1e12;  ///< until / dt

/// Bytes of a world's state by part (World::stateParts).
struct StateBytes {
  std::size_t particles = 0;  ///< particle columns: position residuals, velocity, force, tag, id, spin, torque
  std::size_t records = 0;    ///< the packed records: position quanta, radius, 1/m, u (what the kernels read)
  std::size_t list = 0;       ///< neighbour list: offsets, block starts
  std::size_t history = 0;    ///< tangential slip per list entry and per wall candidate (friction)
  std::size_t walls = 0;      ///< wall candidates: grains, CSR, wall indices
  std::size_t total() const { return particles + records + list + history + walls; }
};

/// A simulation.
class World {
 public:
  /// Validates the scene (throws dem::Error naming the field) and places the first batches (split
  /// over processes: each keeps its share, and the first build moves them to their slabs).
  /// With `comm` of more than one process, the grains are split over them (domain
  /// decomposition: docs/SCALING.md); every process constructs and steps its World together,
  /// and the state is the same bits as one process's.
  explicit World(SceneSpec spec, const Comm* comm = nullptr);

  /// Throws dem::Error naming `field` unless `until` is after time() and reachable in at most
  /// kMaxSteps steps.
  void checkRunTo(double until, const std::string& field) const;
  /// Advances one velocity-Verlet step.
  StepStatus step();
  /// Steps until time() >= t (within half a step).
  void advanceTo(double t);

  double time() const { return time_; }
  std::uint64_t steps() const { return steps_; }
  const TimeStepInfo& timeStep() const { return timeStep_; }
  /// What the set-up found doubtful but ran (dt past the damped limit or the packed-bed
  /// guideline, grains far apart), one line each, naming the numbers; the caller prints them.
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// After a step reported NonFinite: which grain went wrong (id, position, velocity) and the
  /// likely cause (a grain inside a wall, or the step too large), in one line.
  std::string nonFiniteReport() const;
  EffectSet effects() const { return effects_; }
  /// How wall distances treat depth: ignored for 2D disks (Planar2D), used in 3D.
  DepthMode depthMode() const { return effects_.has(Effect::Planar2D) ? DepthMode::Ignore : DepthMode::Use; }
  /// The particle-particle law the kernels run (LinearPair where grains differ in mass).
  LawKind pairLaw() const { return pp_.law; }
  /// The coefficients the kernels run (softening and clipping included): grain pairs, and
  /// against wall k.
  const ContactCoefficients& pairCoefficients() const { return pp_; }
  const ContactCoefficients& wallCoefficients(std::size_t k) const { return wallCoeff_[k]; }
  const SceneSpec& spec() const { return spec_; }
  const Particles& particles() const { return p_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const std::vector<ExitRecord>& exits() const { return exits_; }
  /// Neighbour list slots and rebuild count (bench and info figures).
  std::size_t neighborSlots() const { return list_.slots(); }
  std::uint64_t rebuilds() const { return rebuilds_; }
  /// Bytes held by tangential history (0 unless friction is an effect).
  std::size_t historyBytes() const { return stateParts().history; }
  /// Bytes held by the state: every part of StateBytes.
  std::size_t stateBytes() const { return stateParts().total(); }
  /// The same by part (capacities), so a user can see where a grain's bytes go.
  StateBytes stateParts() const;
  /// Box around emitter regions, obstacles, the outlet and the metering wall's end position.
  Eigen::AlignedBox3d bounds() const;
  /// Current diagnostics (kinetic energy summed in storage order, which is cell then id:
  /// independent of threads and processes). Split over processes, every process calls it
  /// together and gets the whole world's figures.
  Diagnostics diagnostics() const;
  /// The energy account (EnergyBudget); a walk over the contacts, so for series rows, not
  /// every step. Split over processes, a collective with the same bits as one process.
  EnergyBudget energies() const;
  /// FNV-1a hash of positions and velocities in id order: equal states give equal hashes.
  /// Split over processes, a collective like diagnostics().
  std::uint64_t stateHash() const;
  /// Whether the grains are split over more than one process.
  bool distributed() const { return comm_ != nullptr && comm_->size() > 1; }
  /// Processes the grains are split over (1: this one holds them all).
  int ranks() const { return distributed() ? comm_->size() : 1; }
  /// Whether the storage is one a step can run on (layoutError: O(n)); prints the reason to
  /// stderr when it is not. Checked after every list build in DEM_VALIDATE builds.
  bool layoutSound();
  /// This process's rank among them (0 when not split).
  int rank() const { return distributed() ? comm_->rank() : 0; }
  /// Split over processes, a collective: v[k] becomes the bitwise or of every process's v[k]
  /// (what output written by each process agrees on); alone, nothing to do.
  void anyOf(std::uint8_t* v, std::size_t n) const {
    if (distributed()) comm_->anyOf(v, n);
  }
  /// Grains in the whole world (particles().size() holds this process's, ghosts included).
  std::size_t grainCount() const { return distributed() ? globalGrains_ : p_.size(); }
  /// This process's own grains: storage indices [first, second) (the rest are ghosts, copies of
  /// other processes' grains near its domain).
  std::pair<std::size_t, std::size_t> ownRange() const {
    return distributed() ? std::pair{ownBegin_, ownEnd_} : std::pair<std::size_t, std::size_t>{0, p_.size()};
  }
  /// Split over processes: the whole world as one process holds it (the same grains in the
  /// same storage order, neighbour list, history and exits: its checkpoint is one process's,
  /// byte for byte), at rank 0; nothing elsewhere. A collective.
  std::optional<World> gathered() const;
  /// Splits a world that every process restored from one checkpoint (readCheckpoint): each
  /// keeps a range of the storage order, about equal counts, and as ghosts the partners its
  /// rows name; the next build lays out the slabs. The run goes on as one process's, bit for
  /// bit. A collective; nothing happens with one process.
  void distribute(const Comm* comm);
  /// Ghosts held here: copies of other processes' grains beside this one's slab (0: one process).
  std::size_t ghostCount() const { return distributed() ? p_.size() - (ownEnd_ - ownBegin_) : 0; }
  /// The largest over the mean of the processes' own grains at the last build (1: balanced).
  double imbalance() const { return imbalance_; }
  /// Builds split over processes.
  std::uint64_t slabBuilds() const { return slabBuilds_; }
  /// Those of them that chose the slabs again; the rest kept the bounds chosen last
  /// (simulation.rebalance_above).
  std::uint64_t slabSplits() const { return slabSplits_; }
  /// Grains the emitters will place in all, counting sites free of walls (an upper bound:
  /// later batches also skip sites still occupied by earlier grains).
  std::size_t plannedParticles() const;
  /// Total number of fill batches (for colour legends).
  int batchCount() const;
  /// Time of the release event (infinite when the scene has none).
  double releaseTime() const;
  /// Feeds `probe` after every step from now on; it must outlive its registration (removeProbe).
  void addProbe(Probe& probe);
  void removeProbe(const Probe& probe) { std::erase(probes_, &probe); }
  /// Threads the step loop may use (setThreads).
  int threads() const { return threads_; }
  /// Threads it uses at the current size: fewer for a small scene (threadsFor).
  int threadsUsed() const { return threadsFor(p_.size(), threads_); }
  void setThreads(int n);
  /// Force kernel: SIMD (default) or the scalar reference; both give the same state.
  KernelKind kernel() const { return kernel_; }
  void setKernel(KernelKind k) { kernel_ = k; }

  /// Writes the whole state so that restarting continues bit for bit.
  /// With `probes`, their states too (Probe::stateName; split over processes, rank 0's).
  void writeCheckpoint(const std::string& path, const std::vector<const Probe*>& probes = {}) const;
  /// Restores a world from writeCheckpoint's file.
  static World readCheckpoint(const std::string& path);
  /// After readCheckpoint: gives `probe` the state the checkpoint kept under its name; false
  /// where it kept none (the probe starts afresh). Throws dem::Error where the state is damaged.
  bool restoreProbe(Probe& probe) const;

 private:
  struct RestoreTag {};
  World(SceneSpec spec, RestoreTag, const Comm* comm = nullptr);
  void setup();
  /// rebuild() where the grains are split: the ghosts go, the outlet, the box and the planes
  /// of cells agreed, grains moved to the process that owns their plane with their history,
  /// new ghosts, then the same sort, list and wall candidates as one process.
  void rebuildDistributed();
  /// The emitters' and the frame's collectives (distributed()).
  /// Throws dem::Error naming the field where a scene periodic along every axis is split over
  /// processes (the slabs cut a free axis; rebuildDistributed refuses a periodic cut).
  void refuseSplitPeriodic() const;
  void shareHooks();
  /// Sizes the ghost refresh's buffers for ghostSend_ and ghostRecv_.
  void sizeGhostBuffers();
  /// The last force pass's totals and the exits recorded here, as processes add them up.
  struct PassTotals {
    double maxOverlap = 0.0;
    std::uint64_t pairSlots = 0, wallContacts = 0, exits = 0;
    ExactSum wallForce[3];
    ExactSum wallPowerSum, placedElastic, removed, inserted;  // the energy account's own-grain sums
    void add(const PassTotals& o) {
      maxOverlap = std::max(maxOverlap, o.maxOverlap);
      pairSlots += o.pairSlots;
      wallContacts += o.wallContacts;
      exits += o.exits;
      for (int a = 0; a < 3; ++a) wallForce[a].add(o.wallForce[a]);
      wallPowerSum.add(o.wallPowerSum);
      placedElastic.add(o.placedElastic);
      removed.add(o.removed);
      inserted.add(o.inserted);
    }
  };
  PassTotals passTotals() const;
  /// Split over processes: every process's PassTotals and, for each own grain, the K values
  /// perGrain(i) returns, gathered at rank 0 and handed to each(values) in one process's
  /// storage order (the slabs come in key order by rank, the own grains in key order within
  /// each). Returns the processes' totals added up at rank 0 (nothing elsewhere). A collective.
  template <std::size_t K, class PerGrain, class Each>
  std::optional<PassTotals> gatherOwn(PerGrain&& perGrain, Each&& each) const;
  /// Copies the own grains that are ghosts elsewhere to those processes (after every drift).
  void refreshGhosts();
  /// Applies the outlet, sorts, builds the neighbour list and wall candidates, carries the
  /// tangential history over, and resets the displacement bound.
  void rebuild();
  /// Records outlet exits and removes grains below remove_below; true when any were removed
  /// (their flags stay in removeFlags_).
  bool applyOutlet();
  /// Records an exit of grain i at the current time.
  void recordExit(std::size_t i);
  /// The grains that can reach the outlet plane before the next rebuild: those not yet exited
  /// within a skin of it (a grain moves at most half a skin between builds).
  void watchOutlet();
  /// Records the watched grains that went below the outlet plane in this step.
  void checkOutletWatch();
  /// Throws unless the restored neighbour list and wall candidates index only live grains and
  /// walls (readCheckpoint); sets the list's total.
  void checkRestoredLayout(const std::string& path);
  /// Why the storage is not one a step can run on (ids handed out and unique, padding inert,
  /// the neighbour list's blocks and offsets, the wall candidates; with `history` the slip
  /// columns' sizes too), or "" (O(n)).
  std::string layoutError(bool history);
  /// Whether all six slip columns have one entry per list slot and per wall candidate.
  bool historySized() const;
  /// Records where the walls stand at this build (the candidates are measured against it).
  void markWallsBuilt();
  /// Finds the wall candidates of grains [begin, end) at their build positions (the rest get
  /// none); returns the largest squared distance of a grain from its fp32 build position.
  double findWallCandidates(std::size_t begin, std::size_t end);
  /// Wall candidate slots [first, second) of particle i (empty without candidates).
  std::pair<std::uint32_t, std::uint32_t> wallSlots(std::size_t i) const;
  /// wallSlots(i) for a walk over grains in ascending order, without its search: g is the
  /// walk's place in the wall grains (0 at its start), moved on to i.
  std::pair<std::uint32_t, std::uint32_t> wallSlotsAscending(std::size_t i, std::size_t& g) const;
  /// Views of the state for the step kernels (kick: the force pass ends with the second half kick).
  StepContext stepContext(bool kick);
  void computeForces(bool kick);
  void refreshWallKernels();

  SceneSpec spec_;
  EffectSet effects_;
  TimeStepInfo timeStep_{};
  std::vector<std::string> warnings_;
  ContactCoefficients pp_;
  std::vector<ContactCoefficients> wallCoeff_;
  std::vector<Wall> walls_;
  std::vector<WallKernel> wallKernels_;
  WallBins wallBins_;  // the walls each region's grains test at a rebuild
  Particles p_;
  CellGrid grid_;
  NeighborList list_;
  // Wall candidates: the grains that have any (ascending), a CSR over them, and their
  // tangential history (friction only).
  std::vector<std::uint32_t> wallGrain_;
  std::vector<std::uint32_t> wallStart_;
  std::vector<std::uint16_t> wallIndex_;
  Column<float> wsx_, wsy_, wsz_;
  std::vector<double> wallDisp0_;   // wall displacement at the last rebuild, 3 per wall
  std::vector<double> wallAngle0_;  // rad, wall angle at the last rebuild
  std::vector<std::uint8_t> removeFlags_;
  std::vector<ForceTotals> partials_;

  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint64_t rebuilds_ = 0;
  Emitters emitters_;           // the fill (scenario)
  std::vector<Probe*> probes_;  // measurements fed after every step (not owned)
  // Probe states a checkpoint kept (readCheckpoint), by name, for restoreProbe.
  std::vector<std::pair<std::string, std::vector<std::byte>>> probeStates_;
  Release release_;  // the discharge event (scenario)
  std::vector<ExitRecord> exits_;
  std::vector<std::uint8_t> exited_;        // by id: crossed the outlet plane already
  std::vector<std::uint32_t> outletWatch_;  // indices checked every step (watchOutlet)
  float cellSize_ = 0.0f;
  float skin_ = 0.0f;
  double periodSlack_ = 0.0;  // m, the periods' rounding to fp32 (the list's images; 0: none periodic)
  float maxRadius_ = 0.0f;
  // Bound on any grain's displacement since the last build: the sum of each drift's largest
  // step, m (what the rebuild trigger compares with the skin).
  double moved_ = 0.0;
  double lastMaxOverlap_ = 0.0;
  std::size_t lastContacts_ = 0, lastWallContacts_ = 0, lastPairSlots_ = 0;
  double lastWallForce_[3] = {0, 0, 0};
  ExactSum lastWallSum_[3];  // the same, exact (what processes add up: diagnostics())
  // The energy account's running sums, exact so that processes add them up to one process's
  // bits: the walls' power summed over the steps' force passes (times dt: their work), the
  // springs of the grains placed at the start (this process's own grains), the energy of the
  // grains placed (this process's share of each batch) and of those the outlet removed.
  ExactSum wallPowerSum_, placedElastic_, inserted_, removed_;
  /// Grain i's translational and rotational kinetic energy, J (rotation 0 without spins); with
  /// h != 0, of its velocities kicked on by h seconds of the last forces (leavingEnergy).
  void grainKinetic(std::size_t i, double& translation, double& rotation, double h = 0.0) const;
  /// Grain i's kinetic (translation + rotation) and potential energy, J.
  std::pair<double, double> grainEnergy(std::size_t i, double h = 0.0) const;
  static double total(std::pair<double, double> e) { return e.first + e.second; }
  /// The energy grain i takes with it when the outlet removes it at a rebuild, J. A step's
  /// rebuild falls between its drift and its force pass (midStep_), where v and w are
  /// half-kicked: the kinetic part uses them kicked on by the last forces (the step's end, as
  /// the dashpot's predicted u), so that a free grain leaves with the energy it holds there.
  double leavingEnergy(std::size_t i) const;
  bool midStep_ = false;  // inside step(), between the drift and the force pass
  /// Grain i's share of its contacts' springs: half of each pair's, all of each wall's, J.
  double grainElastic(std::size_t i) const;
  /// The same with its wall slots [s0, s1) known (a walk over the grains in order).
  double grainElastic(std::size_t i, std::uint32_t s0, std::uint32_t s1) const;
  int threads_ = 1;
  KernelKind kernel_ = KernelKind::Simd;
  bool needRebuild_ = true;

  // Domain decomposition (distributed()): slabs of cell planes along slabAxis.
  const Comm* comm_ = nullptr;
  std::size_t ownBegin_ = 0, ownEnd_ = 0;  // this process's own grains, storage indices
  std::size_t builtCount_ = 0;             // grains here at the last build (later ones: a new batch)
  std::size_t globalGrains_ = 0;
  double imbalance_ = 1.0;
  // The slab bounds chosen last, as build coordinates along slabCutAxis_ (m; ranks - 1 of them,
  // none before the first split build): what later builds keep while they stay balanced.
  std::vector<float> slabCuts_;
  int slabCutAxis_ = -1;
  std::uint64_t slabBuilds_ = 0, slabSplits_ = 0;
  double globalOverlap_ = 0.0;  // largest overlap over every process, one step behind
  SharedLayout layout_;
  std::vector<std::int32_t> planes_;  // rank r owns planes [planes_[r], planes_[r + 1])
  // Ghost refresh: to rank r the own grains ghostSend_[r], into the ghosts ghostRecv_[r]
  // (both ascending: sorted by cell then id, both sides list the same grains in one order).
  std::vector<std::vector<std::uint32_t>> ghostSend_, ghostRecv_;
  std::vector<Bytes> ghostOut_, ghostIn_;
};

}  // namespace dem
