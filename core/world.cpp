#include "core/world.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <tuple>

#include <fmt/format.h>

#include "core/contact/families.hpp"
#include "core/error.hpp"
#include "core/validate.hpp"
#include "core/integrate/stepper.hpp"

namespace dem {

namespace {

/// What the families give the step: the smallest limits over the families that can occur, and
/// which family set each.
struct StepLimits {
  std::string stableBy = "no family (no contact can occur)";
  double damped = std::numeric_limits<double>::infinity();
  std::string dampedBy;
  double zeta = 0.0;
  double packed = std::numeric_limits<double>::infinity();
  std::string packedBy;
};

// The farthest a grain's list build looks for walls, m: the largest radius plus the skin. Also
// what a mesh's grid is sized for, so the build's queries read one cell.
double listReach(float maxRadius, float skin) { return static_cast<double>(maxRadius) + static_cast<double>(skin); }

// Of `count` grains placed in order, the range [first, last) a process keeps: R equal ranges in
// rank order (all of them without a split).
std::pair<std::size_t, std::size_t> processShare(const Comm* comm, std::size_t count) {
  if (!comm || comm->size() <= 1) return {0, count};
  const auto R = static_cast<std::size_t>(comm->size()), me = static_cast<std::size_t>(comm->rank());
  return {me * count / R, (me + 1) * count / R};
}

}  // namespace

World::World(SceneSpec spec, const Comm* comm) : World(std::move(spec), RestoreTag{}, comm) {
  // A grain whose centre is inside a wall is pushed out at the wall's stiffness from one step
  // to the next: the run blew up with advice to reduce dt. Say where it is instead. (An overlap
  // with the centre outside is a deep insertion, which the contact resolves.)
  for (std::size_t k = 0; k < spec_.particles.size(); ++k) {
    const ParticleInit& q = spec_.particles[k];
    const WallWithin in = firstWallWithin(wallKernels_, q.x, q.y, q.z, depthMode(), 0.0);
    if (in.wall < walls_.size())
      throw Error(
          fmt::format("particle[{}] at ({}, {}, {}) m has its centre inside wall '{}' ({:.3g} m deep): "
                      "place it outside the solid",
                      k, q.x, q.y, q.z, walls_[in.wall].name, -in.dist));
  }
  // Split over processes: each keeps a share (the first build moves them to their slabs).
  const std::size_t listed = spec_.particles.size();
  const auto [first, last] = processShare(distributed() ? comm_ : nullptr, listed);
  for (std::size_t k = 0; k < listed; ++k) {
    ParticleInit q = spec_.particles[k];
    q.density = static_cast<float>(spec_.grain.density);
    if (k >= first && k < last)
      p_.add(q);
    else
      p_.skip(q);
  }
  // Place the batches due at t = 0, then the first neighbour list and forces.
  emitters_.emitDue(0.0, p_, wallKernels_, static_cast<double>(maxRadius_));
  for (std::size_t i = 0; i < p_.size(); ++i) inserted_.add(total(grainEnergy(i)));
  rebuild();
  computeForces(false);
  // Overlaps the grains were placed with hold energy from the start: placed with them.
  for (std::size_t i = ownRange().first; i < ownRange().second; ++i) placedElastic_.add(grainElastic(i));
  // The fixed-point frame spans every grain: its quantum (extent / 2^30) is every contact's
  // position resolution. Past 1e-4 of the smallest radius, say so (a grain placed 1000 m away).
  if (p_.size() > 0) {
    const double quantum = static_cast<double>(p_.frame().quantum);
    const double rMin = smallestRadius(spec_);
    double lo[3], hi[3];
    p_.bounds(lo, hi);
    const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    if (quantum > 1e-4 * rMin)
      warnings_.push_back(
          fmt::format("the grains span {:.3g} m: the position quantum {:.3g} m is {:.2g} of the smallest radius, "
                      "and every contact's overlap is resolved no finer (a grain far from the rest?)",
                      extent, quantum, quantum / rMin));
  }
  if (p_.size() == 0 && emitters_.planned(wallKernels_) == 0)
    warnings_.push_back("no grain can be placed: every emitter site lies inside a wall");
}

World::World(SceneSpec spec, RestoreTag, const Comm* comm) : spec_(std::move(spec)), comm_(comm) { setup(); }

void World::setup() {
  const SimulationSpec& sim = spec_.simulation;
  const GrainSpec& g = spec_.grain;
  requirePositive(g.density, "grain.density");
  if (!std::isfinite(sim.dt) || sim.dt < 0.0) throw Error(fmt::format("simulation.dt must be > 0, got {}", sim.dt));
  requirePositive(sim.dtSafety, "simulation.dt_safety");
  requirePositive(sim.until, "simulation.until");
  requirePositive(sim.thickness, "simulation.thickness");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(sim.gravity[a])) throw Error("simulation.gravity must be finite");
  if (spec_.emitters.empty() && spec_.particles.empty())
    throw Error("scene has no [[emitter]] and no [[particle]]: nothing to simulate");
  for (std::size_t k = 0; k < spec_.particles.size(); ++k) {
    const ParticleInit& q = spec_.particles[k];
    requirePositive(static_cast<double>(q.radius), fmt::format("particle[{}].radius", k));
    if (q.tag < kTagMin || q.tag > kTagMax)
      throw Error(fmt::format("particle[{}].tag must be in [{}, {}], got {}", k, kTagMin, kTagMax, q.tag));
    if (sim.dimension == Dimension::Two && (q.z != 0.0 || q.vz != 0.0))
      throw Error(fmt::format("particle[{}]: a 2D scene needs z = 0 and vz = 0", k));
    if (sim.dimension == Dimension::Two && (q.wx != 0.0 || q.wy != 0.0))
      throw Error(fmt::format("particle[{}].angular_velocity = ({}, {}, {}) rad/s: a 2D disk turns about z only", k,
                              q.wx, q.wy, q.wz));
    for (double x : {q.wx, q.wy, q.wz})
      if (!std::isfinite(x))
        throw Error(
            fmt::format("particle[{}].angular_velocity = ({}, {}, {}) rad/s must be finite", k, q.wx, q.wy, q.wz));
    // Far coordinates would hang the set-up (the fixed-point frame and the cell grid span every
    // grain) long before they resolve a contact.
    for (double x : {q.x, q.y, q.z})
      if (!(std::abs(x) <= kMaxCoordinate))
        throw Error(fmt::format("particle[{}].position = ({}, {}, {}) m is beyond {:g} m from the origin", k, q.x, q.y,
                                q.z, kMaxCoordinate));
  }

  double plannedBound = static_cast<double>(spec_.particles.size());  // grains the scene may place
  for (std::size_t e = 0; e < spec_.emitters.size(); ++e) {
    const EmitterSpec& em = spec_.emitters[e];
    std::string f = fmt::format("emitter[{}]", e);
    if (auto bad = sizeProblem(em)) throw Error(fmt::format("{}.{}: {}", f, bad->field, bad->what));
    if (em.batches < 1) throw Error(fmt::format("{}.batches must be >= 1, got {}", f, em.batches));
    if (em.firstTag < kTagMin || em.batches - 1 > kTagMax - em.firstTag)
      throw Error(fmt::format("{}.first_tag: the batches' tags {} .. {} must lie in [{}, {}]", f, em.firstTag,
                              static_cast<long long>(em.firstTag) + em.batches - 1, kTagMin, kTagMax));
    if (em.perBatch < 0) throw Error(fmt::format("{}.per_batch must be >= 0, got {}", f, em.perBatch));
    requireNonNegative(em.start, f + ".start");
    requireNonNegative(em.interval, f + ".interval");
    requireNonNegative(em.randomSpeed, f + ".random_speed");
    if (!(em.spacing >= 1.0)) throw Error(fmt::format("{}.spacing must be >= 1 diameter, got {}", f, em.spacing));
    if (!(em.jitter >= 0.0 && em.jitter <= em.spacing - 1.0 + 1e-12))
      throw Error(
          fmt::format("{}.jitter must be in [0, spacing - 1] = [0, {}], got {}", f, em.spacing - 1.0, em.jitter));
    for (int a = 0; a < 3; ++a)
      if (!(em.max[a] > em.min[a]) && !(a == 2 && sim.dimension == Dimension::Two))
        throw Error(fmt::format("{}.region: max[{}] = {} must exceed min[{}] = {}", f, a, em.max[a], a, em.min[a]));
    for (int a = 0; a < 3; ++a)
      if (!(std::abs(em.min[a]) <= kMaxCoordinate && std::abs(em.max[a]) <= kMaxCoordinate))
        throw Error(fmt::format("{}.region [{}, {}] on axis {} is beyond {:g} m from the origin", f, em.min[a],
                                em.max[a], a, kMaxCoordinate));
    // Counted before a site is visited: an emitter of 1e15 sites would run for days placing them.
    const double sites = Emitters::latticeSites(em, sim.dimension == Dimension::Two);
    const double grains = Emitters::grainBound(em, sim.dimension == Dimension::Two);
    plannedBound += grains;
    if (!(grains <= kMaxGrains) || !(plannedBound <= kMaxGrains))
      throw Error(
          fmt::format("{}: its region holds {:.3g} lattice sites a batch, {:.3g} grains in all ({:.3g} with the "
                      "scene's other grains), more than {:g}: enlarge radius or spacing, or set per_batch",
                      f, sites, grains, plannedBound, kMaxGrains));
    if (!(sites <= kMaxSites))
      throw Error(
          fmt::format("{}: its region holds {:.3g} lattice sites a batch, more than the {:g} that set-up "
                      "tests against the walls: is a bound of min/max mistyped? (else enlarge radius or "
                      "spacing)",
                      f, sites, kMaxSites));
  }
  // The smallest (lightest) grain gives the shortest contact (the families' reference).
  const double rMin = smallestRadius(spec_), rMax = largestRadius(spec_);
  maxRadius_ = static_cast<float>(rMax);
  // The kernels hold 1/m (and 1/I with friction) in fp32: a mass whose inverse is not a normal
  // fp32 number makes a grain inert or infinite (density 1e300 wrote NaN kinetic energy).
  const GrainBody body = grainBody(sim);
  for (double r : {rMin, rMax}) {
    const double m = body.mass(g.density, r), inertia = body.inertia(m, r);
    auto fits = [](double v) {
      const float f = static_cast<float>(1.0 / v);
      return std::isnormal(f);
    };
    if (!fits(m) || (g.friction > 0.0 && !fits(inertia)))
      throw Error(
          fmt::format("grain.density = {} kg/m^3 gives a grain of radius {} m a mass of {:.3g} kg (moment of inertia "
                      "{:.3g} kg m^2), whose inverse is outside the kernels' fp32 range{}",
                      g.density, r, m, inertia,
                      sim.dimension == Dimension::Two ? fmt::format(" (disks {} m thick)", sim.thickness) : ""));
  }
  if (!(sim.softening >= 1.0) || !std::isfinite(sim.softening))
    throw Error(fmt::format("simulation.softening must be >= 1, got {}", sim.softening));
  requirePositive(sim.impactSpeed, "simulation.impact_speed");

  // Contact families: particle-particle and one per wall (core/contact/families.hpp derives
  // every law's coefficients). A scene's explicit dt keeps its steps per contact when softened:
  // the families are derived twice, as written and softened, and dt follows the contact time.
  const FamilyReference ref = familyReference(spec_);
  const FamilyInput grainIn = grainFamilyInput(g);
  // Only families that can occur limit the step: a lone grain (one [[particle]], no emitter)
  // has no grain pair, and walls only limit it when there are any. The contact time, and with it
  // a derived dt, still counts every family, as it always has.
  const bool pairsOccur = spec_.particles.size() >= 2 || !spec_.emitters.empty();
  StepLimits limits;
  auto families = [&](double softening, double& tc, double& stable, bool keep) {
    Family pp = deriveFamily(grainIn, ref, softening, sim.clip, "grain.");
    tc = pp.contactTime;
    stable = std::numeric_limits<double>::infinity();
    auto bound = [&](const Family& f, const std::string& who) {
      if (f.stableStep < stable) {
        stable = f.stableStep;
        if (keep) limits.stableBy = who;
      }
      if (!keep) return;
      if (f.dampedStep < limits.damped) {
        limits.damped = f.dampedStep;
        limits.dampedBy = who;
        limits.zeta = f.dampingRatio;
      }
      if (f.packedStep < limits.packed) {
        limits.packed = f.packedStep;
        limits.packedBy = who;
      }
    };
    if (pairsOccur) bound(pp, "grain pairs");
    if (keep) pp_ = pp.k;
    FamilyReference wref = ref;
    wref.wall = true;
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      // A wall is infinitely heavy: m_eff is the grain's mass.
      Family f = deriveFamily(wallFamilyInput(g, walls_[w].material, spec_.wallDefaults), wref, softening, sim.clip,
                              fmt::format("wall '{}' ", walls_[w].name));
      tc = std::min(tc, f.contactTime);
      // A grain meets few walls at once: the packed-bed guideline is a grain bed's (below).
      f.packedStep = std::numeric_limits<double>::infinity();
      bound(f, fmt::format("wall '{}'", walls_[w].name));
      if (keep) wallCoeff_[w] = f.k;
    }
  };
  walls_ = spec_.walls;
  wallCoeff_.assign(walls_.size(), ContactCoefficients{});
  double tc = 0.0, stable = 0.0;
  families(sim.softening, tc, stable, true);
  double dtGiven = sim.dt;
  if (dtGiven > 0.0 && sim.softening != 1.0) {
    double tc1 = 0.0, stable1 = 0.0;
    families(1.0, tc1, stable1, false);
    dtGiven *= tc / tc1;
  }
  bool anyDamping = pp_.muN > 0.0f || pp_.alpha > 0.0f, anyMoving = false;
  const bool anyFriction = hasFriction(spec_);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    anyDamping = anyDamping || wallCoeff_[w].muN > 0.0f || wallCoeff_[w].alpha > 0.0f;
    anyMoving = anyMoving || walls_[w].velocity.norm() > 0.0 || walls_[w].angularVelocity.norm() > 0.0;
    // Disks turn about z only: a turn about another axis would take a wall out of their plane.
    const Eigen::Vector3d& om = walls_[w].angularVelocity;
    if (sim.dimension == Dimension::Two && (om.x() != 0.0 || om.y() != 0.0))
      throw Error(
          fmt::format("wall '{}': angular_velocity = [{}, {}, {}] rad/s: in 2D (dimension = 2) a wall may turn about z "
                      "only",
                      walls_[w].name, om.x(), om.y(), om.z()));
  }
  if (spec_.release.action == ReleaseSpec::Action::Move) anyMoving = true;
  // Rolling resistance brakes the spins, which exist only with friction: refused without it
  // (the first field that asks for it is named), not made to imply spin columns.
  std::string rollingBy = g.rollingFriction > 0.0 ? "grain.rolling_friction" : "";
  double rollingValue = g.rollingFriction;
  for (std::size_t w = 0; w < walls_.size() && rollingBy.empty(); ++w)
    if (walls_[w].material.rollingFriction > 0.0) {
      rollingBy = fmt::format("wall '{}' rolling_friction", walls_[w].name);
      rollingValue = walls_[w].material.rollingFriction;
    }
  if (!rollingBy.empty() && !anyFriction)
    throw Error(
        fmt::format("{} = {} needs friction: grain.friction and every wall's friction are 0, so grains do not "
                    "turn and there is no rolling to resist",
                    rollingBy, rollingValue));
  if (!sim.frictionHistory && !anyFriction)
    throw Error(
        "simulation.friction_history = \"none\" needs friction: grain.friction and every wall's friction are 0, "
        "so there is no tangential force to keep history for");
  for (std::size_t k = 0; k < spec_.particles.size() && !anyFriction; ++k) {
    const ParticleInit& q = spec_.particles[k];
    if (q.wx != 0.0 || q.wy != 0.0 || q.wz != 0.0)
      throw Error(
          fmt::format("particle[{}].angular_velocity = ({}, {}, {}) rad/s needs friction: without it grains "
                      "have no spin",
                      k, q.wx, q.wy, q.wz));
  }
  release_ = Release(spec_.release, walls_);
  if (walls_.size() > 65535)
    throw Error(fmt::format("scene has {} walls (each part of a mesh wall counts); at most 65535", walls_.size()));

  double dt = dtGiven > 0.0 ? dtGiven : sim.dtSafety * tc;
  if (sim.dtCeiling > 0.0) dt = std::min(dt, sim.dtCeiling);
  if (dt >= stable)
    throw Error(
        fmt::format("simulation.dt = {:.4g} s is at or above the stable limit {:.4g} s of {} "
                    "(contact time {:.4g} s)",
                    dt, stable, limits.stableBy, tc));
  timeStep_ = {tc, stable, dt, limits.damped, limits.packed, limits.stableBy};
  checkRunTo(sim.until, "simulation.until");
  // Warnings, not refusals: runs past these may still be wanted (a dilute flow), and scenes
  // valid before keep running as they did.
  warnings_.clear();
  if (limits.damped < stable && dt > limits.damped)
    warnings_.push_back(
        fmt::format("simulation.dt = {:.4g} s exceeds the limit {:.4g} s that damping (ratio {:.3g}) leaves "
                    "of the stable limit {:.4g} s of {} (2/omega0 (sqrt(1 + zeta^2) - zeta))",
                    dt, limits.damped, limits.zeta, stable, limits.dampedBy));
  // A bed needs something to hold it: without walls grains only pass each other (a gas, or a
  // cloud falling freely), so the multi-contact guideline is not theirs.
  if (dt > limits.packed && plannedBound > 2.0 && !walls_.empty())
    warnings_.push_back(
        fmt::format("simulation.dt = {:.4g} s exceeds the packed-bed guideline {:.4g} s of {} ({} sqrt(m/k), "
                    "O'Sullivan & Bray 2004): a bed with many contacts per grain may not settle",
                    dt, limits.packed, limits.packedBy, kPackedStepFactor));

  effects_ = {};
  if (sim.gravity.norm() > 0.0) effects_ = effects_.with(Effect::Gravity);
  if (anyDamping) effects_ = effects_.with(Effect::NormalDamping);
  if (anyFriction) effects_ = effects_.with(Effect::Friction);
  if (anyFriction && !sim.frictionHistory) effects_ = effects_.with(Effect::HistoryFree);
  if (!rollingBy.empty()) effects_ = effects_.with(Effect::RollingResistance);
  if (sim.dimension == Dimension::Two) effects_ = effects_.with(Effect::Planar2D);
  if (anyMoving) effects_ = effects_.with(Effect::MovingWalls);

  p_ = Particles(effects_.has(Effect::Friction) ? RotationColumns::Present : RotationColumns::Absent, body);
  skin_ = static_cast<float>(sim.skin > 0.0 ? sim.skin : 0.4 * rMax);
  requirePositive(static_cast<double>(skin_), "simulation.skin");
  cellSize_ = 2.0f * maxRadius_ + skin_;
  periodSlack_ = 0.0;
  for (int a = 0; a < 3; ++a) {
    const SimulationSpec::Period& per = sim.periodic[a];
    if (!per.on) continue;
    const std::string field = fmt::format("simulation.periodic_{}", "xyz"[a]);
    const double length = per.hi - per.lo, cutoff = static_cast<double>(cellSize_);
    if (!(std::abs(per.lo) <= kMaxCoordinate && std::abs(per.hi) <= kMaxCoordinate) || !(length > 0.0))
      throw Error(fmt::format("{} = [{}, {}] m must be an interval within {:g} m of the origin", field, per.lo, per.hi,
                              kMaxCoordinate));
    // One image of a partner within reach, not two: the period at least twice the cutoff.
    if (!(length >= 2.0 * cutoff))
      throw Error(
          fmt::format("{} = [{}, {}] m: the period {:.4g} m must be at least twice the neighbour cutoff "
                      "2 r_max + skin = {:.4g} m (two images of a grain would touch it)",
                      field, per.lo, per.hi, length, cutoff));
    p_.setPeriod(a, per.lo, per.hi);
    // The list's fp32 images are off by the period's rounding to fp32 (the subtraction is exact).
    periodSlack_ = std::max(periodSlack_, std::abs(static_cast<double>(static_cast<float>(length)) - length));
  }
  emitters_ = Emitters(spec_.emitters, g.density, sim.dimension == Dimension::Two, sim.seed);
  wallDisp0_.assign(walls_.size() * 3, 0.0);
  wallAngle0_.assign(walls_.size(), 0.0);
  setThreads(sim.threads);
  if (sim.fp64) kernel_ = KernelKind::ScalarFp64;
  refreshWallKernels();
  refuseSplitPeriodic();
  if (distributed()) shareHooks();
}

void World::shareHooks() {
  {
    // Every process visits the same batches and keeps its share: the sites any process's
    // grains occupy, and a new frame fitted to every process's grains. The hooks hold the
    // Comm, not the World.
    const Comm* comm = comm_;
    emitters_.shareOccupancy = [comm](std::vector<std::uint8_t>& taken) { comm->anyOf(taken.data(), taken.size()); };
    emitters_.shareOf = [comm](std::size_t placed) { return processShare(comm, placed); };
    p_.sharedBounds = [comm](double lo[3], double hi[3], bool any) {
      double v[6];
      for (int a = 0; a < 3; ++a) {
        v[a] = any ? -lo[a] : -std::numeric_limits<double>::infinity();
        v[3 + a] = any ? hi[a] : -std::numeric_limits<double>::infinity();
      }
      comm->max(v, 6);
      for (int a = 0; a < 3; ++a) {
        lo[a] = -v[a];
        hi[a] = v[3 + a];
      }
    };
  }
}

void World::checkRunTo(double until, const std::string& field) const {
  // A run that cannot end in reasonable time is refused before it starts (until = 1e300, or a
  // stiffness of 1e30 N/m whose derived dt asks for 1e16 steps).
  const double dt = timeStep_.dt;
  if (!(until > time_)) throw Error(fmt::format("{} = {} s is not after the current time {} s", field, until, time_));
  const double steps = (until - time_) / dt;
  if (!(steps <= kMaxSteps))
    throw Error(
        fmt::format("{} = {:.4g} s at dt = {:.4g} s (contact time {:.4g} s) is {:.3g} steps, more than {:g}: "
                    "shorten it or soften the contacts",
                    field, until, dt, timeStep_.contactTime, steps, kMaxSteps));
}

void World::setThreads(int n) {
  if (n < 0) throw Error(fmt::format("threads must be >= 0, got {}", n));
  threads_ = n == 0 ? omp_get_num_procs() : n;
}

void World::refreshWallKernels() {
  wallKernels_.clear();
  // The reach sizes a mesh's grid: the step asks within a radius, the list build within radius plus skin.
  const double reach = listReach(maxRadius_, skin_);
  for (std::size_t w = 0; w < walls_.size(); ++w)
    wallKernels_.push_back(makeWallKernel(walls_[w], wallCoeff_[w], reach));
}

int World::batchCount() const { return emitters_.batchCount(); }

std::size_t World::plannedParticles() const { return spec_.particles.size() + emitters_.planned(wallKernels_); }

double World::releaseTime() const { return release_.time(); }

bool World::applyOutlet() {
  if (!spec_.outlet.enabled) return false;
  std::size_t n = p_.size();
  removeFlags_.assign(n, 0);
  bool any = false;
  if (exited_.size() < p_.nextId()) exited_.resize(p_.nextId(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double y = p_.py(i);
    if (y < spec_.outlet.y && !exited_[p_.id[i]]) recordExit(i);
    if (y < spec_.outlet.removeBelow) {
      removeFlags_[i] = 1;
      removed_.add(leavingEnergy(i));
      any = true;
    }
  }
  if (any) p_.removeFlagged(removeFlags_);
  return any;
}

void World::recordExit(std::size_t i) {
  exited_[p_.id[i]] = 1;
  exits_.push_back({p_.id[i], p_.tag[i], time_, p_.px(i), 1.0 / static_cast<double>(p_.rec[i].invMass)});
}

void World::watchOutlet() {
  outletWatch_.clear();
  if (!spec_.outlet.enabled) return;
  if (exited_.size() < p_.nextId()) exited_.resize(p_.nextId(), 0);
  const double reach = spec_.outlet.y + static_cast<double>(skin_);
  for (std::size_t i = ownRange().first; i < ownRange().second; ++i)
    if (!exited_[p_.id[i]] && p_.py(i) < reach) outletWatch_.push_back(static_cast<std::uint32_t>(i));
}

void World::checkOutletWatch() {
  for (const std::uint32_t i : outletWatch_)
    if (p_.py(i) < spec_.outlet.y && !exited_[p_.id[i]]) recordExit(i);
}

namespace {
/// One tangential history entry kept through a sort: the partner (a grain's index at the
/// collect, or a wall's index) and the slip.
struct KeptSlip {
  std::uint32_t partner;
  float sx, sy, sz;
};
/// The non-zero history of particles [0, n) as runs per particle (start has n + 1 entries).
struct KeptHistory {
  std::vector<std::uint32_t> start;
  std::vector<KeptSlip> entries;
  /// Fills from each(emit), which calls emit(kept, i, partner, sx, sy, sz) for every candidate
  /// entry, each particle's in order but particles interleaved (the list's slot-major walk), and
  /// keeps those with `kept`. Two passes (exact sizes): the first counts without a branch, the
  /// second uses start[i + 1] as particle i's cursor, which leaves it at the run's end, i.e.
  /// the next run's start.
  template <class Each>
  void collect(std::size_t n, Each&& each) {
    start.assign(n + 2, 0);
    each([&](bool kept, std::size_t i, std::uint32_t, float, float, float) { start[i + 2] += kept; });
    for (std::size_t i = 0; i < n; ++i) start[i + 2] += start[i + 1];
    entries.resize(start[n + 1]);
    each([&](bool kept, std::size_t i, std::uint32_t partner, float sx, float sy, float sz) {
      if (kept) entries[start[i + 1]++] = {partner, sx, sy, sz};
    });
    start.pop_back();
  }
};
}  // namespace

void World::rebuild() {
  if (distributed()) {
    rebuildDistributed();
    return;
  }
  const bool history = keepsHistory(effects_);
  // History is keyed by storage index, not by id: each entry is kept under its grain's index
  // before the outlet and the sort, with the partner's index there (a wall: its wall index);
  // the carry-over maps both through the outlet's survivors and the sort's permutation to
  // their indices after, so it survives removal and reordering. It is kept as flat runs per
  // old index (16 bytes per non-zero entry) and the old columns are freed before the sort, so
  // a rebuild needs little more memory than the state it rebuilds (a hash map of vectors per
  // grain had cost ~300 bytes a grain on top).
  KeptHistory pairKept, wallKept;
  std::size_t nKept = 0;
  if (history) {
    nKept = std::min(list_.size(), p_.size());
    // In the list's own order (forEachEntry): each particle's entries in k order, as collect
    // needs; past a row's end the offset is 0.
    pairKept.collect(nKept, [&](auto&& emit) {
      list_.forEachEntry(nKept, [&](std::size_t i, std::size_t h, std::ptrdiff_t off) {
        // One branch, not one per test: which entries hold slip is unpredictable.
        const bool kept = (off != 0) & (int(list_.sx[h] != 0.0f) | int(list_.sy[h] != 0.0f) | int(list_.sz[h] != 0.0f));
        emit(kept, i, static_cast<std::uint32_t>(static_cast<std::ptrdiff_t>(i) + off), list_.sx[h], list_.sy[h],
             list_.sz[h]);
      });
    });
    wallKept.collect(nKept, [&](auto&& emit) {
      for (std::size_t g = 0; g < wallGrain_.size() && wallGrain_[g] < nKept; ++g)
        for (std::uint32_t s = wallStart_[g]; s < wallStart_[g + 1]; ++s)
          emit(wsx_[s] != 0.0f || wsy_[s] != 0.0f || wsz_[s] != 0.0f, wallGrain_[g], wallIndex_[s], wsx_[s], wsy_[s],
               wsz_[s]);
    });
    releaseMemory(list_.sx);
    releaseMemory(list_.sy);
    releaseMemory(list_.sz);
    releaseMemory(wsx_);
    releaseMemory(wsy_);
    releaseMemory(wsz_);
  }
  // Storage index after the sort -> index the kept history was collected at.
  std::vector<ParticleIndex> order;
  std::vector<std::uint32_t> survivors;  // index after the outlet's removal -> before (if any removed)
  const std::size_t before = p_.size();
  if (applyOutlet() && history) {
    survivors.reserve(p_.size());
    for (std::size_t i = 0; i < before; ++i)
      if (!removeFlags_[i]) survivors.push_back(static_cast<std::uint32_t>(i));
  }
  grid_.sortParticles(p_, cellSize_, spec_.simulation.dimension, order);
  markWallsBuilt();
  grid_.buildNeighbors(p_, cellSize_, skin_, spec_.simulation.dimension, list_);
  // The positions in the tightest frame over them (the finer the quantum, the finer the
  // records' neighbour differences).
  p_.reframe(grid_.buildFrame());
  ++rebuilds_;

  // Wall candidates: walls within r + skin of the build positions, with the walls where they
  // stood at the rebuild. The list and the candidates were measured on the fp32 build
  // positions, so the displacement bound starts at the farthest any grain is from its own: a
  // pair may close that much before it has moved at all.
  std::size_t n = p_.size();
  const double rounding2 = findWallCandidates(0, n);
  moved_ = std::sqrt(rounding2) + periodSlack_;

  if (history) {
    std::size_t slots = list_.historySlots(), wslots = wallIndex_.size();
    list_.sx.assign(slots, 0.0f);
    list_.sy.assign(slots, 0.0f);
    list_.sz.assign(slots, 0.0f);
    wsx_.assign(wslots, 0.0f);
    wsy_.assign(wslots, 0.0f);
    wsz_.assign(wslots, 0.0f);
    // The new index of each index the history was collected at (kGone: left through the
    // outlet). Keyed by index, a pair's slip goes to the slot of the partner's new index: the
    // row is ascending, so the scan stops at the first offset past it (matching ids over the
    // whole row was 0.27 ms a rebuild on the softened dryer with friction 0.5; 0.21 ms now,
    // 0.05 of it zeroing the new history).
    constexpr std::uint32_t kGone = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> newIndex(before, kGone);
    for (std::size_t i = 0; i < n; ++i)
      newIndex[survivors.empty() ? order[i] : survivors[order[i]]] = static_cast<std::uint32_t>(i);
    releaseMemory(order);
    releaseMemory(survivors);
    for (std::size_t old = 0; old < nKept; ++old) {
      const std::uint32_t i = newIndex[old];
      if (i == kGone) continue;
      if (pairKept.start[old] < pairKept.start[old + 1]) {
        // The entries come in old index order, which the sort mostly keeps: each search goes
        // on from the last match and starts over only where the new order turned back.
        const std::size_t d = list_.depth(i);
        list_.withOffsets([&](const auto* offsets) {
          std::size_t m = 0;
          std::ptrdiff_t last = std::numeric_limits<std::ptrdiff_t>::min();
          for (std::uint32_t e = pairKept.start[old]; e < pairKept.start[old + 1]; ++e) {
            const KeptSlip& k = pairKept.entries[e];
            const std::uint32_t j = newIndex[k.partner];
            if (j == kGone) continue;
            const std::ptrdiff_t want = static_cast<std::ptrdiff_t>(j) - static_cast<std::ptrdiff_t>(i);
            if (want < last) m = 0;
            last = want;
            for (; m < d; ++m) {
              const std::size_t h = list_.historySlot(i, m);
              const std::ptrdiff_t off = offsets[h];
              if (off == want) {
                list_.sx[h] = k.sx;
                list_.sy[h] = k.sy;
                list_.sz[h] = k.sz;
                break;
              }
              if (off == 0 || off > want) break;  // the row's end (offset 0), or past j
            }
          }
        });
      }
      if (wallKept.start[old] < wallKept.start[old + 1]) {
        const auto [s0, s1] = wallSlots(i);
        for (std::uint32_t e = wallKept.start[old]; e < wallKept.start[old + 1]; ++e) {
          const KeptSlip& k = wallKept.entries[e];
          for (std::uint32_t s = s0; s < s1; ++s)
            if (wallIndex_[s] == k.partner) {
              wsx_[s] = k.sx;
              wsy_[s] = k.sy;
              wsz_[s] = k.sz;
              break;
            }
        }
      }
    }
  }
  watchOutlet();
  needRebuild_ = false;
  DEM_VALIDATE(layoutSound());
}

void World::markWallsBuilt() {
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    for (int a = 0; a < 3; ++a) wallDisp0_[3 * w + a] = walls_[w].displacement[a];
    wallAngle0_[w] = walls_[w].angle;
  }
}

double World::findWallCandidates(std::size_t begin, std::size_t end) {
  const DepthMode depth = depthMode();
  wallGrain_.clear();
  wallStart_.assign(1, 0);
  wallIndex_.clear();
  // The kernels hold the current displacement; shifting the point by (disp - disp0) measures
  // against the wall at its rebuild position without copying the kernels (no allocation).
  double rounding2 = 0.0;
  // A grain tests only the walls its bin lists (every wall whose widened box meets the bin,
  // ascending, and the planes): the same candidates in the same order as testing every wall.
  // Bins of at least a cell, about 8 grains a bin at most: on the softened dryer (4500 grains,
  // 19 walls; kn / 1000) the search took 0.35 of a 1.22 ms rebuild testing every wall, and
  // 0.13 ms binned (finer bins, 1 or 2 grains a bin, were slower: 0.21 and 0.17 ms).
  double lo[3], hi[3];
  grid_.buildBounds(lo, hi);
  wallBins_.build(wallKernels_, wallDisp0_.data(), lo, hi, listReach(maxRadius_, skin_), static_cast<double>(cellSize_),
                  (end - begin) / 8 + 64, depth);
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t had = wallIndex_.size();
    double reach = static_cast<double>(p_.rec[i].radius) + static_cast<double>(skin_);
    const double px = p_.px(i), py = p_.py(i), pz = p_.pz(i);
    const double bx = static_cast<double>(buildPosition(px)), by = static_cast<double>(buildPosition(py)),
                 bz = static_cast<double>(buildPosition(pz));
    rounding2 = std::max(rounding2, (px - bx) * (px - bx) + (py - by) * (py - by) + (pz - bz) * (pz - bz));
    for (const std::uint16_t w : wallBins_.walls(wallBins_.binOf(bx, by, bz))) {
      const WallKernel& k = wallKernels_[w];
      const double* d0 = &wallDisp0_[3 * w];
      const double x = bx + (k.disp[0] - d0[0]);
      const double y = by + (k.disp[1] - d0[1]);
      const double z = bz + (k.disp[2] - d0[2]);
      // The box first: most grains are far from most obstacles (the dryer's pipes), and the
      // box is a lower bound of the distance, so the cull changes no candidate (the margin
      // covers the exact distance's rounding, which grows with the coordinates). A plane's box
      // bounds nothing (boxless): the cull would keep it anyway.
      if (!wallBins_.boxless(w) &&
          boxGap(k, x, y, z, depth) > reach * (1.0 + 1e-9) + 1e-12 * (1.0 + std::abs(x) + std::abs(y) + std::abs(z)))
        continue;
      // The cutoff changes no candidate: where the distance is reach or more, so is the bound.
      if (surfaceDistance(k, x, y, z, depth, reach).dist < reach) wallIndex_.push_back(static_cast<std::uint16_t>(w));
    }
    if (wallIndex_.size() > had) {
      wallGrain_.push_back(static_cast<std::uint32_t>(i));
      wallStart_.push_back(static_cast<std::uint32_t>(wallIndex_.size()));
    }
  }
  return rounding2;
}

std::pair<std::uint32_t, std::uint32_t> World::wallSlots(std::size_t i) const {
  auto g = static_cast<std::size_t>(
      std::lower_bound(wallGrain_.begin(), wallGrain_.end(), static_cast<std::uint32_t>(i)) - wallGrain_.begin());
  return wallSlotsAscending(i, g);
}

StepContext World::stepContext(bool kick) {
  StepContext c;
  c.kick = kick;
  for (int a = 0; a < 3; ++a) c.gravity[a] = spec_.simulation.gravity[a];
  c.p = &p_;
  c.list = &list_;
  c.wallGrain = wallGrain_.data();
  c.wallGrains = wallGrain_.size();
  c.wallStart = wallStart_.data();
  c.wallIndex = wallIndex_.data();
  c.wsx = wsx_.data();
  c.wsy = wsy_.data();
  c.wsz = wsz_.data();
  c.walls = wallKernels_.data();
  c.pp = pp_;
  c.dt = timeStep_.dt;
  c.threads = threads_;
  c.partials = &partials_;
  return c;
}

void World::computeForces(bool kick) {
  StepContext c = stepContext(kick);
  ForceTotals t = kernelFor(effects_, kernel_, pp_.law).forces(c);
  lastMaxOverlap_ = t.maxOverlap;
  lastPairSlots_ = t.pairSlots;
  lastContacts_ = t.pairSlots / 2 + t.wallContacts;
  lastWallContacts_ = t.wallContacts;
  for (int a = 0; a < 3; ++a) {
    lastWallSum_[a] = t.wallForce[a];
    lastWallForce_[a] = t.wallForce[a].value();
  }
  // A step's pass: the walls' power at its end, times dt in energies() (the rectangle rule).
  if (kick) wallPowerSum_.add(t.wallPower);
}

StepStatus World::step() {
  StepStatus status = StepStatus::Ok;
  const double dt = timeStep_.dt;
  // Events due at this time: emitter batches and the release.
  const std::size_t held = p_.size();
  if (emitters_.emitDue(time_ + 0.5 * dt, p_, wallKernels_, static_cast<double>(maxRadius_))) {
    for (std::size_t i = held; i < p_.size(); ++i) inserted_.add(total(grainEnergy(i)));
    needRebuild_ = true;
    status = status | StepStatus::ParticlesAdded;
  }
  if (release_.due(time_ + 0.5 * dt)) {
    release_.apply(walls_);
    refreshWallKernels();
    needRebuild_ = true;
    status = status | StepStatus::Released;
  }

  // The views are taken before a rebuild may reallocate the wall candidates; only the drift uses them.
  StepContext c = stepContext(false);
  const KernelEntry& k = kernelFor(effects_, kernel_, pp_.law);
  // No grain can have moved further since the last build than the sum of every drift's
  // largest step (no reference positions kept: 12 bytes a grain less). Split over processes,
  // the largest of every process's own grains (and the last pass's overlap, in the same call).
  std::tie(c.stepFrom, c.stepTo) = ownRange();
  double stepMax = k.kickDrift(c);
  if (distributed()) {
    double v[2] = {stepMax, lastMaxOverlap_};
    comm_->max(v, 2);
    stepMax = v[0];
    globalOverlap_ = v[1];
  }
  moved_ += stepMax;

  // Moving walls: translation, and the turn as |omega| t from the step count (no sum of
  // increments). How far a wall's surface can have gone since the build: its translation plus,
  // where the shape turns, the arc (angle since the build) x (its farthest point from the axis).
  double maxWallDisp = 0.0;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    WallKernel& kernel = wallKernels_[w];
    if (wall.velocity.squaredNorm() > 0.0) {
      wall.displacement += dt * wall.velocity;
      for (int a = 0; a < 3; ++a) kernel.disp[a] = wall.displacement[a];
    }
    Eigen::Vector3d moved(wall.displacement[0] - wallDisp0_[3 * w], wall.displacement[1] - wallDisp0_[3 * w + 1],
                          wall.displacement[2] - wallDisp0_[3 * w + 2]);
    double reach = moved.norm();
    if (kernel.rotating) {
      wall.angle = wall.angularVelocity.norm() * (static_cast<double>(steps_ + 1) * dt);
      if (kernel.turns) {
        setWallAngle(kernel, wall.angle);
        reach += (wall.angle - wallAngle0_[w]) * kernel.sweep;
      }
    }
    maxWallDisp = std::max(maxWallDisp, reach);
  }
  time_ += dt;
  ++steps_;
  // Past twice the skin a grain may have left the fixed-point frame, which only has that much
  // room beyond the build's positions (a step of > 1.5 skins: ~600 m/s for the paper's grains).
  if (!std::isfinite(moved_) || moved_ > 2.0 * static_cast<double>(skin_)) return status | StepStatus::NonFinite;
  // Exits to the step: the watched grains (a rebuild below checks every grain anyway).
  checkOutletWatch();

  // Rebuild when a pair could have closed the skin: 2 * the displacement bound, or a particle
  // and a wall moving towards each other.
  const double skin = static_cast<double>(skin_);
  if (needRebuild_ || 2.0 * moved_ > skin || moved_ + maxWallDisp > skin) {
    std::size_t before = grainCount();
    midStep_ = true;
    rebuild();
    midStep_ = false;
    status = status | StepStatus::Rebuilt;
    if (grainCount() < before) status = status | StepStatus::ParticlesRemoved;
  } else if (distributed()) {
    refreshGhosts();
  }
  computeForces(true);
  // Split over processes, the overlap is every process's as of the step before (reduced with
  // the drift's step: one collective a step).
  const double overlap = distributed() ? globalOverlap_ : lastMaxOverlap_;
  if (overlap > 0.1 * static_cast<double>(maxRadius_)) status = status | StepStatus::LargeOverlap;
  for (Probe* probe : probes_) probe->afterStep(*this, status);
  return status;
}

void World::advanceTo(double t) {
  while (time_ + 0.5 * timeStep_.dt < t) {
    if (any(step(), StepStatus::NonFinite)) throw Error(nonFiniteReport());
  }
}

std::string World::nonFiniteReport() const {
  // The grain to name: the first with a non-finite velocity, else the fastest (the one that
  // jumped over two skins).
  std::size_t worst = 0;
  double worstV2 = -1.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const double v2 = p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i];
    if (!std::isfinite(v2)) {
      worst = i;
      break;
    }
    if (v2 > worstV2) {
      worstV2 = v2;
      worst = i;
    }
  }
  std::string grain = "no grain";
  std::string cause =
      fmt::format("reduce simulation.dt (now {:.4g} s, stable limit {:.4g} s of {}) or stiffen the contacts",
                  timeStep_.dt, timeStep_.dtStable, timeStep_.stableBy);
  if (p_.size() > 0) {
    const std::size_t i = worst;
    const double step = std::sqrt(worstV2) * timeStep_.dt;
    if (std::isfinite(step) && step > 2.0 * static_cast<double>(skin_))
      cause = fmt::format(
          "its step of {:.3g} m is more than twice the skin {:.3g} m (too fast: an initial velocity, or a "
          "contact that blew up: {})",
          step, static_cast<double>(skin_), cause);
    grain = fmt::format("grain id {} at ({:.6g}, {:.6g}, {:.6g}) m, velocity ({:.4g}, {:.4g}, {:.4g}) m/s", p_.id[i],
                        p_.px(i), p_.py(i), p_.pz(i), p_.vx[i], p_.vy[i], p_.vz[i]);
    // A grain inside a wall is its own cause, whatever the step.
    for (std::size_t k = 0; k < p_.size(); ++k) {
      if (!std::isfinite(p_.px(k))) continue;
      const WallWithin in = firstWallWithin(wallKernels_, p_.px(k), p_.py(k), p_.pz(k), depthMode(), 0.0);
      if (in.wall < walls_.size())
        return fmt::format(
            "state became non-finite (or a grain jumped over two skins in a step) at t = {:.6g} s (step {}): "
            "{}; grain id {} has its centre inside wall '{}' ({:.3g} m deep): it went through the wall's surface",
            time_, steps_, grain, p_.id[k], walls_[in.wall].name, -in.dist);
    }
  }
  return fmt::format(
      "state became non-finite (or a grain jumped over two skins in a step) at t = {:.6g} s (step {}): {}; {}", time_,
      steps_, grain, cause);
}

StateBytes World::stateParts() const {
  StateBytes b;
  b.particles = p_.bytes() - p_.recordBytes();
  b.records = p_.recordBytes();
  b.list = list_.blockStart.capacity() * sizeof(list_.blockStart[0]) + list_.offsetBytes();
  b.history = (list_.sx.capacity() + list_.sy.capacity() + list_.sz.capacity() + wsx_.capacity() + wsy_.capacity() +
               wsz_.capacity()) *
              sizeof(float);
  b.walls = (wallGrain_.capacity() + wallStart_.capacity()) * sizeof(std::uint32_t) +
            wallIndex_.capacity() * sizeof(wallIndex_[0]);
  return b;
}

Eigen::AlignedBox3d World::bounds() const {
  Eigen::AlignedBox3d box;
  for (const EmitterSpec& e : spec_.emitters) {
    box.extend(e.min);
    box.extend(e.max);
  }
  for (const Wall& w : walls_) extendBounds(w, box);
  if (spec_.outlet.enabled) box.extend(Eigen::Vector3d(box.min().x(), spec_.outlet.y, box.min().z()));
  // Where a metering wall will have gone by the end of the run, so a camera framed on these
  // bounds keeps the bed in view all the way (fixed over the run: no jittering camera).
  const ReleaseSpec& r = spec_.release;
  if (r.action == ReleaseSpec::Action::Move) {
    double travel = std::max(0.0, spec_.simulation.until - r.time);
    for (const Wall& w : walls_)
      if (w.name == r.wall)
        if (const auto* pl = std::get_if<Plane>(&w.shape))
          box.extend(Eigen::Vector3d(box.min().x(), (pl->point + travel * r.velocity).y(), box.min().z()));
  }
  return box;
}

Diagnostics World::diagnostics() const {
  Diagnostics d;
  // Each grain's translational and rotational energy, summed in storage order.
  auto energy = [&](std::size_t i, double& translation, double& rotation) { grainKinetic(i, translation, rotation); };
  if (!distributed()) {
    for (std::size_t i = 0; i < p_.size(); ++i) {
      double t, r;
      energy(i, t, r);
      d.kineticEnergy += t;
      if (p_.hasRotation()) d.kineticEnergy += r;
    }
    d.maxOverlap = lastMaxOverlap_;
    d.contacts = lastContacts_;
    d.wallContacts = lastWallContacts_;
    d.discharged = exits_.size();
    for (int a = 0; a < 3; ++a) d.wallForce[a] = lastWallForce_[a];
    return d;
  }
  // Split: rank 0 sums the gathered energies in one process's storage order (the same bits);
  // the wall force is an exact sum (ExactSum), the same in any grouping.
  const std::optional<PassTotals> gathered = gatherOwn<2>(
      [&](std::size_t i) {
        std::array<double, 2> v;
        energy(i, v[0], v[1]);
        return v;
      },
      [&](const std::array<double, 2>& v) {
        d.kineticEnergy += v[0];
        if (p_.hasRotation()) d.kineticEnergy += v[1];
      });
  Bytes out;
  if (gathered) {
    const PassTotals& total = *gathered;
    // A pair across slabs is a slot on each side: halved once, here.
    d.maxOverlap = total.maxOverlap;
    d.contacts = total.pairSlots / 2 + total.wallContacts;
    d.wallContacts = total.wallContacts;
    d.discharged = total.exits;
    for (int a = 0; a < 3; ++a) d.wallForce[a] = total.wallForce[a].value();
    putBytes(out, d);
  }
  comm_->broadcast(out);
  std::size_t at = 0;
  return takeBytes<Diagnostics>(out, at);
}

template <std::size_t K, class PerGrain, class Each>
std::optional<World::PassTotals> World::gatherOwn(PerGrain&& perGrain, Each&& each) const {
  const auto [i0, i1] = ownRange();
  Bytes mine;
  putBytes(mine, passTotals());
  putBytes(mine, static_cast<std::uint64_t>(i1 - i0));
  for (std::size_t i = i0; i < i1; ++i)
    for (const double v : perGrain(i)) putBytes(mine, v);
  const Bytes all = comm_->gather(mine);
  if (comm_->rank() != 0) return std::nullopt;
  std::size_t at = 0;
  PassTotals total;
  for (int k = 0; k < comm_->size(); ++k) {
    total.add(takeBytes<PassTotals>(all, at));
    const auto grains = takeBytes<std::uint64_t>(all, at);
    for (std::uint64_t g = 0; g < grains; ++g) {
      std::array<double, K> v;
      for (double& x : v) x = takeBytes<double>(all, at);
      each(v);
    }
  }
  return total;
}

World::PassTotals World::passTotals() const {
  PassTotals t;
  t.maxOverlap = lastMaxOverlap_;
  t.pairSlots = lastPairSlots_;
  t.wallContacts = lastWallContacts_;
  t.exits = exits_.size();
  for (int a = 0; a < 3; ++a) t.wallForce[a] = lastWallSum_[a];
  t.wallPowerSum = wallPowerSum_;
  t.placedElastic = placedElastic_;
  t.removed = removed_;
  t.inserted = inserted_;
  return t;
}

void World::grainKinetic(std::size_t i, double& translation, double& rotation, double h) const {
  const double im = static_cast<double>(p_.rec[i].invMass), m = 1.0 / im;
  double vx = p_.vx[i], vy = p_.vy[i], vz = p_.vz[i];
  if (h != 0.0) {  // kicked on by the last forces, as the drift's predicted u
    const Eigen::Vector3d& g = spec_.simulation.gravity;
    vx += h * (static_cast<double>(p_.fx[i]) * im + g.x());
    vy += h * (static_cast<double>(p_.fy[i]) * im + g.y());
    if (spec_.simulation.dimension != Dimension::Two) vz += h * (static_cast<double>(p_.fz[i]) * im + g.z());
  }
  translation = 0.5 * m * (vx * vx + vy * vy + vz * vz);
  rotation = 0.0;
  if (p_.hasRotation()) {
    const SpinRecord& s = p_.spin[i];
    const double ii = static_cast<double>(s.invInertia);
    double wx = s.wx, wy = s.wy, wz = s.wz;
    if (h != 0.0) {
      wx += h * static_cast<double>(p_.tx[i]) * ii;
      wy += h * static_cast<double>(p_.ty[i]) * ii;
      wz += h * static_cast<double>(p_.tz[i]) * ii;
    }
    rotation = 0.5 * (wx * wx + wy * wy + wz * wz) / ii;
  }
}

std::pair<double, double> World::grainEnergy(std::size_t i, double h) const {
  double translation, rotation;
  grainKinetic(i, translation, rotation, h);
  const double m = 1.0 / static_cast<double>(p_.rec[i].invMass);
  const Eigen::Vector3d& g = spec_.simulation.gravity;
  return {translation + rotation, -m * (g.x() * p_.px(i) + g.y() * p_.py(i) + g.z() * p_.pz(i))};
}

double World::leavingEnergy(std::size_t i) const { return total(grainEnergy(i, midStep_ ? 0.5 * timeStep_.dt : 0.0)); }

std::pair<std::uint32_t, std::uint32_t> World::wallSlotsAscending(std::size_t i, std::size_t& g) const {
  while (g < wallGrain_.size() && wallGrain_[g] < i) ++g;
  if (g == wallGrain_.size() || wallGrain_[g] != i) return {0, 0};
  return {wallStart_[g], wallStart_[g + 1]};
}

double World::grainElastic(std::size_t i) const {
  const auto [s0, s1] = wallSlots(i);
  return grainElastic(i, s0, s1);
}

double World::grainElastic(std::size_t i, std::uint32_t s0, std::uint32_t s1) const {
  const bool history = keepsHistory(effects_);
  const double xi = p_.px(i), yi = p_.py(i), zi = p_.pz(i);
  const double ri = p_.rec[i].radius, mi = 1.0 / static_cast<double>(p_.rec[i].invMass);
  double e = 0.0;
  // The spring's energy at this overlap and slip under law L with coefficients k: kSpringEnergy
  // F_spring overlap + |F_t spring|^2 / (2 k_t) = 1/2 k_t |s|^2.
  const auto spring = [&](const ContactCoefficients& k, double mEff, double overlap, double rStar, const float* s) {
    return withLaw(k.law, [&](auto law) {
      using L = decltype(law);
      const auto pr = L::template pair<double>(k, mEff, overlap, rStar);
      double v = L::kSpringEnergy * L::template normal<false, double>(k, pr, mEff, overlap, 0.0) * overlap;
      if (s) {
        const double sx = s[0], sy = s[1], sz = s[2];
        v += 0.5 * L::template tangentialStiffness<double>(k, pr) * (sx * sx + sy * sy + sz * sz);
      }
      return v;
    });
  };
  if (i < list_.size() && !list_.blockStart.empty()) {
    const PositionFrame& f = p_.frame();
    const PairRecord& me = p_.rec[i];
    const double quantum2[3] = {f.quantumOn(0) * f.quantumOn(0), f.quantumOn(1) * f.quantumOn(1),
                                f.quantumOn(2) * f.quantumOn(2)};
    // Quanta apart by d (the wrapping int32 difference: a periodic axis's nearest image), a pair
    // lies at least |d| - 1 quanta apart on that axis, the residuals being under half a quantum.
    const auto gap2 = [&](std::int32_t qi, std::int32_t qj, int axis) {
      const auto d = static_cast<std::int32_t>(static_cast<std::uint32_t>(qj) - static_cast<std::uint32_t>(qi));
      const double g = std::max(0.0, std::abs(static_cast<double>(d)) - 1.0);
      return g * g * quantum2[axis];
    };
    for (std::size_t m = 0, d = list_.depth(i); m < d; ++m) {
      const std::size_t h = list_.historySlot(i, m);
      const std::ptrdiff_t off = list_.offset(h);
      if (off == 0) break;
      const auto j = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + off);
      const PairRecord& o = p_.rec[j];
      const double rj = o.radius;
      // Most slots are a skin's neighbours, not touching: their bound from the whole quanta
      // alone skips the exact distance (the residual columns, a square root and a branch that
      // mispredicts), with a margin over the bound's rounding: the same pairs count.
      const double reach = ri + rj;
      if (gap2(me.qx, o.qx, 0) + gap2(me.qy, o.qy, 1) + gap2(me.qz, o.qz, 2) > reach * reach * (1.0 + 1e-9)) continue;
      const double mj = 1.0 / static_cast<double>(o.invMass);
      const double dx = f.nearestImage(p_.px(j) - xi, 0), dy = f.nearestImage(p_.py(j) - yi, 1),
                   dz = f.nearestImage(p_.pz(j) - zi, 2);
      const double overlap = ri + rj - std::sqrt(dx * dx + dy * dy + dz * dz);
      if (overlap <= 0.0) continue;
      const float s[3] = {history ? list_.sx[h] : 0.0f, history ? list_.sy[h] : 0.0f, history ? list_.sz[h] : 0.0f};
      e += 0.5 * spring(pp_, mi * mj / (mi + mj), overlap, ri * rj / (ri + rj), history ? s : nullptr);
    }
  }
  for (std::uint32_t sl = s0; sl < s1; ++sl) {
    const WallKernel& w = wallKernels_[wallIndex_[sl]];
    if (!w.active) continue;
    const SurfaceDistance sd = surfaceDistance(w, xi, yi, zi, depthMode(), ri);
    const double overlap = ri - sd.dist;
    if (overlap <= 0.0) continue;
    const float s[3] = {history ? wsx_[sl] : 0.0f, history ? wsy_[sl] : 0.0f, history ? wsz_[sl] : 0.0f};
    e += spring(w.coeff, mi, overlap, ri, history ? s : nullptr);
  }
  return e;
}

EnergyBudget World::energies() const {
  const auto [i0, i1] = ownRange();
  const double dt = timeStep_.dt;
  EnergyBudget b;
  if (!distributed()) {
    std::size_t g = 0;  // the walk's place among the wall grains
    for (std::size_t i = i0; i < i1; ++i) {
      const auto [kinetic, potential] = grainEnergy(i);
      b.kinetic += kinetic;
      b.potential += potential;
      const auto [s0, s1] = wallSlotsAscending(i, g);
      b.elastic += grainElastic(i, s0, s1);
    }
    b.wallWork = dt * wallPowerSum_.value();
    b.inserted = inserted_.value() + placedElastic_.value();
    b.removed = removed_.value();
    return b;
  }
  // Split: the own grains' figures gathered in one process's storage order, the exact sums
  // added up.
  const std::optional<PassTotals> gathered = gatherOwn<3>(
      [&](std::size_t i) {
        const auto [kinetic, potential] = grainEnergy(i);
        return std::array<double, 3>{kinetic, potential, grainElastic(i)};
      },
      [&](const std::array<double, 3>& v) {
        b.kinetic += v[0];
        b.potential += v[1];
        b.elastic += v[2];
      });
  Bytes out;
  if (gathered) {
    const PassTotals& total = *gathered;
    b.wallWork = dt * total.wallPowerSum.value();
    b.inserted = total.inserted.value() + total.placedElastic.value();
    b.removed = total.removed.value();
    putBytes(out, b);
  }
  comm_->broadcast(out);
  std::size_t at = 0;
  return takeBytes<EnergyBudget>(out, at);
}

std::uint64_t World::stateHash() const {
  // The own grains' ids, positions and velocities, gathered at rank 0 where the grains are
  // split (every process's own grains: the whole world once), hashed there in id order.
  struct Grain {
    std::uint32_t id = 0;
    double x[6] = {};
  };
  Bytes mine;
  const auto [i0, i1] = ownRange();
  mine.reserve((i1 - i0) * sizeof(Grain));
  for (std::size_t i = i0; i < i1; ++i)
    putBytes(mine, Grain{p_.id[i], {p_.px(i), p_.py(i), p_.pz(i), p_.vx[i], p_.vy[i], p_.vz[i]}});
  const Bytes all = distributed() ? comm_->gather(mine) : std::move(mine);
  Bytes out;
  if (!distributed() || comm_->rank() == 0) {
    std::vector<Grain> grains(all.size() / sizeof(Grain));
    if (!grains.empty())  // a world of no grains: memcpy must not see the empty vector's null
      std::memcpy(static_cast<void*>(grains.data()), all.data(), grains.size() * sizeof(Grain));
    std::sort(grains.begin(), grains.end(), [](const Grain& a, const Grain& b) { return a.id < b.id; });
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&](const void* data, std::size_t bytes) {
      const auto* b = static_cast<const unsigned char*>(data);
      for (std::size_t k = 0; k < bytes; ++k) {
        h ^= b[k];
        h *= 1099511628211ull;
      }
    };
    for (const Grain& g : grains) {
      mix(&g.id, 4);
      for (const double& v : g.x) mix(&v, 8);
    }
    if (!distributed()) return h;
    putBytes(out, h);
  }
  comm_->broadcast(out);
  std::size_t at = 0;
  return takeBytes<std::uint64_t>(out, at);
}

}  // namespace dem
