#include "core/analysis/profile.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/analysis/observables.hpp"
#include "core/error.hpp"

namespace dem {

double PositionHistogram::binLow(std::size_t k) const {
  return x0 + (x1 - x0) * static_cast<double>(k) / static_cast<double>(counts.size());
}

double PositionHistogram::binHigh(std::size_t k) const { return binLow(k + 1); }

PositionHistogram histogramX(const Particles& p, double x0, double x1, int bins) {
  if (bins < 1) throw Error(fmt::format("histogram: bins must be >= 1, got {}", bins));
  if (!(x1 > x0)) throw Error(fmt::format("histogram: x1 = {} must exceed x0 = {}", x1, x0));
  PositionHistogram h;
  h.x0 = x0;
  h.x1 = x1;
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double x = p.px(i);
    const std::size_t k = binOfX(x, x0, x1, h.counts.size());
    if (k < h.counts.size())
      ++h.counts[k];
    else if (x < x0)
      ++h.below;
    else
      ++h.above;
  }
  return h;
}

std::vector<double> binomialHalf(int n) {
  if (n < 0) throw Error(fmt::format("binomial: rows must be >= 0, got {}", n));
  // Pascal's triangle row by row, halved each time: exact sums, no factorials to overflow.
  std::vector<double> row{1.0};
  for (int r = 0; r < n; ++r) {
    std::vector<double> next(row.size() + 1, 0.0);
    for (std::size_t k = 0; k < row.size(); ++k) {
      next[k] += 0.5 * row[k];
      next[k + 1] += 0.5 * row[k];
    }
    row.swap(next);
  }
  return row;
}

double frontX(const Particles& p, double beyond) {
  if (p.size() == 0) return kNaN;
  std::vector<double> edge(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) edge[i] = p.px(i) + static_cast<double>(p.rec[i].radius);
  // Leave out the floor(beyond n) grains furthest ahead: none of a small bed (the front is its
  // furthest grain), 8 of 400.
  const double clamped = std::clamp(beyond, 0.0, 1.0);
  const auto ahead = static_cast<std::size_t>(std::floor(clamped * static_cast<double>(edge.size())));
  const std::size_t k = edge.size() - 1 - std::min(ahead, edge.size() - 1);
  std::nth_element(edge.begin(), edge.begin() + static_cast<std::ptrdiff_t>(k), edge.end());
  return edge[k];
}

}  // namespace dem
