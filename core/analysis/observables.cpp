#include "core/analysis/observables.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <variant>

#include <fmt/format.h>

#include "core/analysis/discharge.hpp"
#include "core/analysis/mixing.hpp"
#include "core/contact/laws.hpp"
#include "core/error.hpp"

namespace dem {

namespace {

/// Mean and population standard deviation of xs into s (count, mean, stddev).
void stats(const std::vector<double>& xs, ResidenceStats& s) {
  s.count = xs.size();
  if (xs.empty()) return;
  double sum = 0.0;
  for (double x : xs) sum += x;
  s.mean = sum / static_cast<double>(xs.size());
  double sq = 0.0;
  for (double x : xs) sq += (x - s.mean) * (x - s.mean);
  s.stddev = std::sqrt(sq / static_cast<double>(xs.size()));
}

/// Rate of change of the normal approach speed in free flight, m/s^2: gravity's component
/// towards wall `wall`, or 0 between two grains (gravity moves both alike).
double freeAcceleration(const World& w, int wall) {
  if (wall < 0) return 0.0;
  const Wall& wl = w.walls()[static_cast<std::size_t>(wall)];
  return -w.spec().simulation.gravity.dot(std::get<Plane>(wl.shape).normal.normalized());
}

}  // namespace

ProbeKind probeKindOf(const SceneSpec& s) {
  return s.emitters.empty() && (s.particles.size() == 1 || s.particles.size() == 2) ? ProbeKind::Impact
                                                                                    : ProbeKind::Flow;
}

const char* probeKindName(ProbeKind k) { return k == ProbeKind::Impact ? "impact" : "flow"; }

double fillTime(const std::vector<EmitterSpec>& emitters, int tag) {
  for (const EmitterSpec& e : emitters) {
    const long long batch = static_cast<long long>(tag) - e.firstTag;
    if (batch >= 0 && batch < e.batches) return e.start + static_cast<double>(batch) * e.interval;
  }
  return kNaN;
}

std::vector<std::size_t> dischargeCurve(const std::vector<ExitRecord>& exits, const std::vector<double>& times) {
  // Exit times sorted once; each count is an upper bound search.
  std::vector<double> t;
  t.reserve(exits.size());
  for (const ExitRecord& e : exits) t.push_back(e.time);
  std::sort(t.begin(), t.end());
  std::vector<std::size_t> n;
  n.reserve(times.size());
  for (double x : times) n.push_back(static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin()));
  return n;
}

Residence residenceTimes(const std::vector<ExitRecord>& exits, const std::vector<EmitterSpec>& emitters) {
  Residence r;
  // Residence times grouped by tag (a sorted list of tags: a scene has few batches).
  std::vector<int> tags;
  std::vector<std::vector<double>> byTag;
  std::vector<double> all;
  for (const ExitRecord& e : exits) {
    const double fill = fillTime(emitters, e.tag);
    if (std::isnan(fill)) {
      ++r.unmatched;
      continue;
    }
    const double t = e.time - fill;
    auto it = std::lower_bound(tags.begin(), tags.end(), e.tag);
    const std::size_t k = static_cast<std::size_t>(it - tags.begin());
    if (it == tags.end() || *it != e.tag) {
      tags.insert(it, e.tag);
      byTag.insert(byTag.begin() + static_cast<std::ptrdiff_t>(k), std::vector<double>{});
    }
    byTag[k].push_back(t);
    all.push_back(t);
  }
  for (std::size_t k = 0; k < tags.size(); ++k) {
    ResidenceStats s;
    s.tag = tags[k];
    stats(byTag[k], s);
    r.batches.push_back(s);
  }
  stats(all, r.all);
  return r;
}

double bedHeight(const World& w, double datum) {
  const Particles& p = w.particles();
  if (p.size() == 0) return 0.0;
  std::vector<double> y(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) y[i] = p.py(i);
  // Nearest rank: the smallest y with at least 95 % of the grains at or below it.
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(y.size())));
  const std::size_t k = rank > 0 ? rank - 1 : 0;
  std::nth_element(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(k), y.end());
  return y[k] - datum;
}

FlowProbe::FlowProbe(const SceneSpec& spec, double every) : emitters_(spec.emitters), output_(spec.output) {
  if (!(every > 0.0) || !std::isfinite(every))
    throw Error(fmt::format("flow probe: sample interval must be > 0 s, got {}", every));
  obs_.every = every;
  obs_.datum = spec.outlet.enabled ? spec.outlet.y : 0.0;
  // The nominal sample times up to the scene's end: the same for every run of the same until,
  // whatever its dt.
  const double until = spec.simulation.until;
  for (int k = 0;; ++k) {
    const double t = k * every;
    if (t >= until - 1e-9 * every) break;
    obs_.times.push_back(t);
  }
  obs_.times.push_back(until);
}

FlowProbe::~FlowProbe() = default;
FlowProbe::FlowProbe(FlowProbe&&) noexcept = default;

void FlowProbe::take(const World& w) { obs_.maxOverlap = std::max(obs_.maxOverlap, w.diagnostics().maxOverlap); }

void FlowProbe::sample(const World& w) {
  // The mixing probe's grid spans the grains: it starts with the first sample that has some. A
  // scene whose cells it cannot set up (dem run would refuse its measures) has no mixing index.
  if (!mixingTried_ && w.grainCount() > 0) {
    mixingTried_ = true;
    try {
      mixing_ = std::make_unique<MixingProbe>(w, output_.mixingEvery, output_.mixingCell, output_.mixingBy);
    } catch (const Error&) { mixing_.reset(); }
  }
  if (mixing_) mixing_->afterStep(w, StepStatus::Ok);
  // A sample is due once the time is within half a step of the next sample time.
  if (w.time() + 0.5 * w.timeStep().dt < next_) return;
  take(w);
  // The next nominal time after this one (a step longer than the interval skips some).
  next_ = (std::floor((w.time() + 0.5 * w.timeStep().dt) / obs_.every) + 1.0) * obs_.every;
}

FlowObservables FlowProbe::finish(const World& w) {
  take(w);
  const Diagnostics d = w.diagnostics();
  obs_.kineticEnergy = d.kineticEnergy;
  obs_.bedHeight = bedHeight(w, obs_.datum);
  obs_.discharged = dischargeCurve(w.exits(), obs_.times);
  obs_.residence = residenceTimes(w.exits(), emitters_);
  obs_.grains = w.particles().size();
  obs_.fifo = measureDischarge(w, output_.jamWindow).fifo.gamma;  // as dem run's measures
  if (mixing_) {
    mixing_->finish(w);
    if (mixing_->labelled() && !mixing_->samples().empty()) obs_.lacey = mixing_->samples().back().all.index;
  }
  return obs_;
}

ImpactProbe::ImpactProbe(const World& w) {
  const std::size_t n = w.particles().size();
  if (n != 1 && n != 2)
    throw Error(fmt::format("impact probe: the scene holds {} grains; an impact needs one or two", n));
  wallImpact_ = n == 1;
  if (!wallImpact_) return;
  bool anyPlane = false;
  for (const Wall& wall : w.walls()) {
    if (!std::holds_alternative<Plane>(wall.shape))
      throw Error(fmt::format(
          "impact probe: wall '{}' is not a plane (a one-grain impact is measured against plane walls only)",
          wall.name));
    anyPlane = true;
  }
  if (!anyPlane) throw Error("impact probe: a one-grain scene needs a plane wall to hit");
}

ImpactProbe::State ImpactProbe::measure(const World& w) const {
  const Particles& p = w.particles();
  State s;
  s.time = w.time();
  if (!wallImpact_) {
    // Grain a is the one of lower id, so the normal keeps its sense across sorts.
    const std::size_t a = p.id[0] < p.id[1] ? 0 : 1, b = 1 - a;
    const double d[3] = {p.px(b) - p.px(a), p.py(b) - p.py(a), p.pz(b) - p.pz(a)};
    const double dist = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double dv[3] = {p.vx[a] - p.vx[b], p.vy[a] - p.vy[b], p.vz[a] - p.vz[b]};
    s.overlap = static_cast<double>(p.rec[a].radius) + static_cast<double>(p.rec[b].radius) - dist;
    s.speed = dist > 0.0 ? (dv[0] * d[0] + dv[1] * d[1] + dv[2] * d[2]) / dist : 0.0;
    return s;
  }
  // One grain: the plane it overlaps most (or is closest to), at the plane's current place.
  const double x[3] = {p.px(0), p.py(0), p.pz(0)};
  const double v[3] = {p.vx[0], p.vy[0], p.vz[0]};
  const double r = static_cast<double>(p.rec[0].radius);
  s.overlap = -std::numeric_limits<double>::infinity();
  const std::vector<Wall>& walls = w.walls();
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const Wall& wall = walls[k];
    if (!wall.active) continue;
    const Plane& pl = std::get<Plane>(wall.shape);
    const Eigen::Vector3d n = pl.normal.normalized();
    const Eigen::Vector3d o = pl.point + wall.displacement;
    double dist = 0.0, vn = 0.0;
    for (int a = 0; a < 3; ++a) {
      dist += (x[a] - o[a]) * n[a];
      vn -= (v[a] - wall.velocity[a]) * n[a];
    }
    if (r - dist > s.overlap) {
      s.overlap = r - dist;
      s.speed = vn;
      s.wall = static_cast<int>(k);
    }
  }
  return s;
}

void ImpactProbe::sample(const World& w) {
  if (separated_ || w.particles().size() != (wallImpact_ ? 1u : 2u)) return;
  const State s = measure(w);
  if (!started_) {
    started_ = true;
    startedInContact_ = s.overlap > 0.0;
    prev_ = s;
    return;
  }
  if (startedInContact_) return;
  if (!touched_ && prev_.overlap <= 0.0 && s.overlap > 0.0) {
    // Onset: the zero crossing of the overlap, interpolated. The approach speed there is the
    // last free-flight one carried forward by gravity alone: the step that ends in contact
    // already holds half a kick of the contact force, which interpolating the speed would
    // count from before the grains touch (0.8 % of the speed at t_c / 25).
    const double f = -prev_.overlap / (s.overlap - prev_.overlap);
    tIn_ = prev_.time + f * (s.time - prev_.time);
    vIn_ = prev_.speed + freeAcceleration(w, s.wall) * (tIn_ - prev_.time);
    wall_ = s.wall;
    touched_ = true;
    peak_ = s.overlap;
  } else if (touched_) {
    peak_ = std::max(peak_, s.overlap);
    // The top of the overlap: a parabola through the three steps around it (equal spacing).
    if (prev2_.overlap > 0.0 && prev_.overlap >= prev2_.overlap && prev_.overlap > s.overlap) {
      const double curv = s.overlap - 2.0 * prev_.overlap + prev2_.overlap;
      if (curv < 0.0) {
        const double slope = s.overlap - prev2_.overlap;
        peak_ = std::max(peak_, prev_.overlap - slope * slope / (8.0 * curv));
      }
    }
    if (prev_.overlap > 0.0 && s.overlap <= 0.0) {
      // Separation: the first free-flight speed carried back by gravity to the crossing (the
      // contact force of the last step in contact is all in it).
      const double f = prev_.overlap / (prev_.overlap - s.overlap);
      tOut_ = prev_.time + f * (s.time - prev_.time);
      vOut_ = -(s.speed - freeAcceleration(w, wall_) * (s.time - tOut_));
      separated_ = true;
    }
  }
  prev2_ = prev_;
  prev_ = s;
}

ImpactObservables ImpactProbe::finish(const World& w) const {
  ImpactObservables o;
  o.wall = wallImpact_;
  if (startedInContact_) {
    o.note = "the grains start in contact: no onset to measure from";
    return o;
  }
  if (!touched_) {
    o.note = fmt::format("no contact by t = {:.6g} s", w.time());
    return o;
  }
  o.impactSpeed = vIn_;
  o.peakOverlap = peak_;
  if (separated_) {
    o.reboundSpeed = vOut_;
    o.restitution = vOut_ / vIn_;
    o.contactTime = tOut_ - tIn_;
  } else {
    o.note = fmt::format("the contact had not ended by t = {:.6g} s", w.time());
  }

  // The closed forms of the family that was hit, from the coefficients the kernels ran
  // (softening and clipping included), for this pair's own masses and radii.
  const SceneSpec& s = w.spec();
  const Particles& p = w.particles();
  double mStar = 0.0, rStar = 0.0;
  if (wallImpact_) {
    o.wallName = w.walls()[static_cast<std::size_t>(wall_)].name;
    mStar = 1.0 / static_cast<double>(p.rec[0].invMass);
    rStar = static_cast<double>(p.rec[0].radius);
  } else {
    const double m0 = 1.0 / static_cast<double>(p.rec[0].invMass), m1 = 1.0 / static_cast<double>(p.rec[1].invMass);
    const double r0 = static_cast<double>(p.rec[0].radius), r1 = static_cast<double>(p.rec[1].radius);
    mStar = m0 * m1 / (m0 + m1);
    rStar = r0 * r1 / (r0 + r1);
  }
  const std::size_t wi = static_cast<std::size_t>(wall_);
  const ContactCoefficients& k = wallImpact_ ? w.wallCoefficients(wi) : w.pairCoefficients();
  const double asked = wallImpact_ ? w.walls()[wi].material.restitution : s.grain.restitution;
  o.law = k.law;
  const double v = o.impactSpeed;
  if (k.law == LawKind::HertzMindlin) {
    o.askedRestitution = asked > 0.0 ? asked : 1.0;
    if (k.alpha > 0.0f) {
      if (!o.note.empty()) o.note += "; ";
      o.note += "damped Hertz: restitution against the asked value only (no closed form for the duration and peak)";
    } else {
      const double eStar = 0.75 * static_cast<double>(k.hertzK);
      o.closedContactTime = hertzContactTime(eStar, rStar, mStar, v);
      o.closedPeakOverlap = hertzPeakOverlap(eStar, rStar, mStar, v);
    }
  } else {
    // Eq. 3's mu_n per unit m*: the scene's, or for LinearPair the pair's own 2 zeta sqrt(k / m*).
    const double kn = static_cast<double>(k.kn);
    const double mu = k.law == LawKind::LinearPair ? static_cast<double>(k.pairDamping) / std::sqrt(mStar)
                                                   : static_cast<double>(k.muN);
    o.askedRestitution = asked > 0.0 ? asked : restitutionOf(kn, mu, mStar);
    o.closedContactTime = contactTime(kn, mu, mStar);
    o.closedPeakOverlap = linearPeakOverlap(kn, mu, mStar, v);
  }
  return o;
}

double relativeError(double v, double r) {
  if (std::isnan(v) || std::isnan(r)) return kNaN;
  if (r == 0.0) return v == 0.0 ? 0.0 : kNaN;
  return std::abs(v - r) / std::abs(r);
}

std::vector<ObservableError> flowErrors(const FlowObservables& v, const FlowObservables& ref) {
  double discharge = kNaN;
  if (!ref.discharged.empty() && v.discharged.size() == ref.discharged.size()) {
    const double scale = std::max<double>(1.0, static_cast<double>(ref.discharged.back()));
    discharge = 0.0;
    for (std::size_t k = 0; k < ref.discharged.size(); ++k)
      discharge = std::max(
          discharge, std::abs(static_cast<double>(v.discharged[k]) - static_cast<double>(ref.discharged[k])) / scale);
  }
  const bool residence = v.residence.all.count > 0 && ref.residence.all.count > 0;
  return {
      {"discharge", discharge},
      {"residence_mean", residence ? relativeError(v.residence.all.mean, ref.residence.all.mean) : kNaN},
      {"residence_spread", residence ? relativeError(v.residence.all.stddev, ref.residence.all.stddev) : kNaN},
      {"bed_height", relativeError(v.bedHeight, ref.bedHeight)},
      {"max_overlap", relativeError(v.maxOverlap, ref.maxOverlap)},
      {"kinetic_energy", relativeError(v.kineticEnergy, ref.kineticEnergy)},
      {"fifo", std::abs(v.fifo - ref.fifo)},
      {"mixing", std::abs(v.lacey - ref.lacey)},
  };
}

std::vector<ObservableError> impactErrors(const ImpactObservables& v, const ImpactObservables& ref) {
  return {
      {"restitution", relativeError(v.restitution, ref.restitution)},
      {"contact_time", relativeError(v.contactTime, ref.contactTime)},
      {"peak_overlap", relativeError(v.peakOverlap, ref.peakOverlap)},
  };
}

std::vector<ObservableError> closedFormErrors(const ImpactObservables& v) {
  return {
      {"restitution", relativeError(v.restitution, v.askedRestitution)},
      {"contact_time", relativeError(v.contactTime, v.closedContactTime)},
      {"peak_overlap", relativeError(v.peakOverlap, v.closedPeakOverlap)},
  };
}

}  // namespace dem
