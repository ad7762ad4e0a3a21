#include "core/analysis/discharge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <variant>

#include "core/geometry/wall_kernel.hpp"

namespace dem {

namespace {

/// Ranks of xs from 1, ties given the mean of the ranks they span.
std::vector<double> ranks(const std::vector<double>& xs) {
  std::vector<std::size_t> order(xs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return xs[a] < xs[b]; });
  std::vector<double> r(xs.size());
  for (std::size_t k = 0; k < order.size();) {
    std::size_t e = k;
    while (e + 1 < order.size() && xs[order[e + 1]] == xs[order[k]]) ++e;
    const double mean = 0.5 * static_cast<double>(k + e) + 1.0;
    for (std::size_t m = k; m <= e; ++m) r[order[m]] = mean;
    k = e + 1;
  }
  return r;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0.0, mb = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ma += a[k];
    mb += b[k];
  }
  ma /= n;
  mb /= n;
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    sab += (a[k] - ma) * (b[k] - mb);
    saa += (a[k] - ma) * (a[k] - ma);
    sbb += (b[k] - mb) * (b[k] - mb);
  }
  return saa > 0.0 && sbb > 0.0 ? sab / std::sqrt(saa * sbb) : kNaN;
}

}  // namespace

FifoIndex fifoIndex(const std::vector<double>& fill, const std::vector<double>& exit) {
  FifoIndex f;
  f.grains = fill.size();
  // Batches: the distinct fill times, ascending.
  std::vector<double> batches(fill);
  std::sort(batches.begin(), batches.end());
  batches.erase(std::unique(batches.begin(), batches.end()), batches.end());
  if (batches.size() < 2) return f;
  f.rankCorrelation = pearson(ranks(fill), ranks(exit));
  // In exit order, each grain pairs out of order with every grain of a later batch that left
  // before it (strictly before: a tie in exit time is no order at all). Counts per batch in a
  // Fenwick tree: O(n log B).
  std::vector<std::size_t> order(exit.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return exit[a] < exit[b]; });
  const std::size_t nb = batches.size();
  std::vector<double> tree(nb + 1, 0.0), perBatch(nb, 0.0);
  auto add = [&](std::size_t b) {
    for (std::size_t k = b + 1; k <= nb; k += k & (~k + 1)) tree[k] += 1.0;
  };
  auto upTo = [&](std::size_t b) {  // grains counted in batches [0, b]
    double s = 0.0;
    for (std::size_t k = b + 1; k > 0; k -= k & (~k + 1)) s += tree[k];
    return s;
  };
  auto batchOf = [&](std::size_t i) {
    return static_cast<std::size_t>(std::lower_bound(batches.begin(), batches.end(), fill[i]) - batches.begin());
  };
  double outOfOrder = 0.0, tied = 0.0, counted = 0.0;
  std::vector<double> inGroup(nb, 0.0);
  for (std::size_t k = 0; k < order.size();) {
    // A group of equal exit times is counted before any of it is added; its cross-batch
    // pairs are ties.
    std::size_t e = k;
    while (e < order.size() && exit[order[e]] == exit[order[k]]) ++e;
    double same = 0.0;
    for (std::size_t m = k; m < e; ++m) {
      const std::size_t b = batchOf(order[m]);
      outOfOrder += counted - upTo(b);
      same += inGroup[b]++;
    }
    const double g = static_cast<double>(e - k);
    tied += 0.5 * g * (g - 1.0) - same;
    for (std::size_t m = k; m < e; ++m) {
      const std::size_t b = batchOf(order[m]);
      add(b);
      perBatch[b] += 1.0;
      inGroup[b] = 0.0;
    }
    counted += g;
    k = e;
  }
  double pairs = 0.0, seen = 0.0;
  for (double c : perBatch) {
    pairs += c * seen;
    seen += c;
  }
  const double inOrder = pairs - outOfOrder - tied;
  f.outOfOrder = outOfOrder / pairs;
  f.gamma = inOrder + outOfOrder > 0.0 ? (inOrder - outOfOrder) / (inOrder + outOfOrder) : kNaN;
  return f;
}

double steadyFlowRate(std::vector<double> t) {
  if (t.size() < 10) return kNaN;
  std::sort(t.begin(), t.end());
  const std::size_t a = t.size() / 10, b = (9 * t.size() + 9) / 10 - 1;
  const double span = t[b] - t[a];
  return span > 0.0 ? static_cast<double>(b - a) / span : kNaN;
}

DischargeMeasures measureDischarge(const World& w, double jamWindow) {
  DischargeMeasures m;
  const SceneSpec& spec = w.spec();
  const std::vector<ExitRecord>& exits = w.exits();
  m.placed = w.particles().nextId();
  m.exited = exits.size();
  m.jamWindow = jamWindow;
  const Particles& p = w.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!spec.outlet.enabled || p.py(i) >= spec.outlet.y) ++m.above;

  // Per exit with a known fill (an emitter's batch): its fill time, exit time and tag.
  std::vector<double> times, fills, fillExits;
  std::vector<int> fillTags;
  double mass = 0.0;
  for (const ExitRecord& e : exits) {
    times.push_back(e.time);
    mass += e.mass;
    const double f = fillTime(spec.emitters, e.tag);
    if (!std::isnan(f)) {
      fills.push_back(f);
      fillExits.push_back(e.time);
      fillTags.push_back(e.tag);
    }
  }
  m.flowRate = steadyFlowRate(times);
  if (!exits.empty()) m.massFlowRate = m.flowRate * mass / static_cast<double>(exits.size());
  m.residence = residenceTimes(exits, spec.emitters);
  m.fifo = fifoIndex(fills, fillExits);

  // Histogram: about 30 bins over the longest residence time, of a round width.
  double longest = 0.0;
  for (std::size_t k = 0; k < fills.size(); ++k) longest = std::max(longest, fillExits[k] - fills[k]);
  if (longest > 0.0) {
    const double raw = longest / 30.0, decade = std::pow(10.0, std::floor(std::log10(raw)));
    m.histogram.binWidth = raw <= decade       ? decade
                           : raw <= 2 * decade ? 2 * decade
                           : raw <= 5 * decade ? 5 * decade
                                               : 10 * decade;
    const auto bins = static_cast<std::size_t>(std::floor(longest / m.histogram.binWidth)) + 1;
    for (const ResidenceStats& b : m.residence.batches) m.histogram.tags.push_back(b.tag);
    m.histogram.counts.assign(m.histogram.tags.size(), std::vector<std::size_t>(bins, 0));
    for (std::size_t e = 0; e < fills.size(); ++e) {
      const auto b = static_cast<std::size_t>(
          std::lower_bound(m.histogram.tags.begin(), m.histogram.tags.end(), fillTags[e]) - m.histogram.tags.begin());
      const auto k =
          std::min(bins - 1, static_cast<std::size_t>(std::floor((fillExits[e] - fills[e]) / m.histogram.binWidth)));
      ++m.histogram.counts[b][k];
    }
  }

  // Stalls: gaps of at least the window between exits after the watch starts (the release,
  // else the last batch's fill), the last one running to the end of the run. Only a scene
  // with an outlet discharges: without one (a Galton board, a heap) nothing can stall.
  double start = w.releaseTime();
  if (!std::isfinite(start)) {
    start = 0.0;
    for (const EmitterSpec& e : spec.emitters) start = std::max(start, e.start + (e.batches - 1) * e.interval);
  }
  m.watchStart = start;
  std::sort(times.begin(), times.end());
  double last = start;
  for (double t : times) {
    if (t <= start || !spec.outlet.enabled) continue;
    if (t - last >= jamWindow) m.stalls.push_back({last, t});
    last = t;
  }
  m.blockedGrains = std::max<std::size_t>(10, m.placed / 20);
  if (spec.outlet.enabled && w.time() - last >= jamWindow && w.time() > start && m.above > 0) {
    m.stalls.push_back({last, kNaN});
    m.blocked = m.above >= m.blockedGrains;
  }
  if (m.blocked) {
    // The lowest grain above the outlet and the wall nearest to it: where the arch stands.
    std::size_t lowest = 0;
    double y = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.py(i) >= spec.outlet.y && p.py(i) < y) {
        y = p.py(i);
        lowest = i;
      }
    m.heldX = p.px(lowest);
    m.heldY = y;
    const DepthMode depth = w.depthMode();
    // An obstacle (a pipe, a plate) within two diameters names the gap; a plane (a side or
    // the front wall, which a 3D slice's grains all touch) only where no obstacle is near.
    double nearestObstacle = std::numeric_limits<double>::infinity(), nearestPlane = nearestObstacle;
    std::string obstacle, plane;
    for (std::size_t k = 0; k < w.walls().size(); ++k) {
      const Wall& wall = w.walls()[k];
      if (!wall.active) continue;
      const double d =
          surfaceDistance(makeWallKernel(wall, w.wallCoefficients(k)), p.px(lowest), p.py(lowest), p.pz(lowest), depth)
              .dist;
      const bool isPlane = std::holds_alternative<Plane>(wall.shape);
      double& nearest = isPlane ? nearestPlane : nearestObstacle;
      if (d < nearest) {
        nearest = d;
        (isPlane ? plane : obstacle) = wall.name;
      }
    }
    const double radius = static_cast<double>(p.rec[lowest].radius);
    m.heldWall = nearestObstacle < 4.0 * radius || plane.empty() ? obstacle : plane;
  }
  return m;
}

}  // namespace dem
