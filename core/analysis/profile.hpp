#pragma once
/// Measures of where the grains lie at the end of a run, for scenes whose answer is a shape
/// rather than a discharge: the Galton board's bins (a histogram of x) and a collapsed column's
/// runout (the front of the spread bed). Computed once from the final state: nothing is sampled.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/state/particles.hpp"

namespace dem {

/// Grains counted by the x of their centre in equal bins over [x0, x1).
struct PositionHistogram {
  double x0 = 0.0, x1 = 0.0;         ///< m
  std::vector<std::size_t> counts;   ///< one per bin, left to right
  std::size_t below = 0, above = 0;  ///< grains left of x0 and at or right of x1
  /// m, the edges of bin k.
  double binLow(std::size_t k) const;
  double binHigh(std::size_t k) const;
};

/// The bin of x among `bins` equal bins over [x0, x1): its index, or bins when x lies outside
/// (the one rule histogramX and the renderer's histogram panel both count by).
inline std::size_t binOfX(double x, double x0, double x1, std::size_t bins) {
  if (!(x >= x0 && x < x1)) return bins;
  // Rounding may put x just below x1 into bin `bins`: clamp to the last.
  return std::min(static_cast<std::size_t>((x - x0) * static_cast<double>(bins) / (x1 - x0)), bins - 1);
}

/// The histogram of p's grains over `bins` (>= 1) bins from x0 to x1 (> x0).
PositionHistogram histogramX(const Particles& p, double x0, double x1, int bins);

/// Binomial probabilities C(n, k) / 2^n for k = 0 .. n: where a grain that goes left or right
/// with equal odds at each of n rows of pegs ends (the Galton board's answer).
std::vector<double> binomialHalf(int n);

/// The front of a bed spreading towards +x: the x (m) of the grain that only a fraction
/// `beyond` of the grains lie past (centre plus radius), so that the few grains that bounce or
/// roll away (spheres without rolling resistance: about 1 % of a collapsed column) do not set
/// the runout. NaN without grains.
double frontX(const Particles& p, double beyond = 0.02);

}  // namespace dem
