#include "core/geometry/wall_bins.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace dem {

void WallBins::build(const std::vector<WallKernel>& walls, const double* shift, const double lo[3], const double hi[3],
                     double reach, double minBin, std::size_t maxBins, DepthMode depth) {
  DEM_ASSERT(minBin > 0.0 && reach >= 0.0);
  // The bin edge: the smallest from minBin up (x 1.5) that keeps the grid within maxBins. A
  // box that is not finite gets one bin, which lists every wall (no binning).
  bool finite = true;
  for (int a = 0; a < 3; ++a) finite = finite && std::isfinite(lo[a]) && std::isfinite(hi[a]) && hi[a] >= lo[a];
  double h = minBin;
  for (; finite;) {
    double bins = 1.0;
    for (int a = 0; a < 3; ++a) bins *= std::floor((hi[a] - lo[a]) / h) + 1.0;
    if (bins <= static_cast<double>(std::max<std::size_t>(maxBins, 1))) break;
    h *= 1.5;
  }
  inv_ = finite ? 1.0 / h : 0.0;
  double mag = 0.0;
  for (int a = 0; a < 3; ++a) {
    origin_[a] = finite ? lo[a] : 0.0;
    dims_[a] = finite ? static_cast<std::uint32_t>(std::floor((hi[a] - lo[a]) * inv_)) + 1 : 1;
    maxCell_[a] = static_cast<double>(dims_[a] - 1);
    if (finite) mag = std::max({mag, std::abs(lo[a]), std::abs(hi[a])});
  }
  const double hBin = finite ? h : std::numeric_limits<double>::infinity();

  // Each wall's bins per axis: those its shifted box, widened by the reach, meets. The search
  // culls a wall whose box gap exceeds r + skin (times 1 + 1e-9, plus 1e-12 of the coordinates);
  // the widening is a little more than that (1e-6 relative, 1e-9 of the coordinates absolute), so
  // every point the cull keeps lies between the widened bounds on each axis, hence in a covered
  // bin: cell() is monotone over all reals, clamping included, so this holds for points outside
  // [lo, hi] too. Unbounded boxes cover their axis whole.
  const std::size_t nw = walls.size();
  range_.assign(6 * nw, 0);
  boxless_.assign(nw, 0);
  for (std::size_t w = 0; w < nw; ++w) {
    std::uint32_t* r = &range_[6 * w];
    const WallKernel& k = walls[w];
    if (!k.active) {
      r[0] = 1;
      r[1] = 0;
      continue;
    }  // nothing covered: the search skips it
    // The axes boxGap measures; on the others (2D: z, or every axis) the wall spans the grid.
    const int axes = boxAxes(k, depth);
    bool bounded = false;
    for (int a = 0; a < 3; ++a) {
      std::uint32_t first = 0, last = dims_[a] - 1;
      if (a < axes) {
        const double s = shift[3 * w + a];
        const double wl = k.lo[a] + s, wh = k.hi[a] + s;
        const double slack = 1e-9 * (1.0 + mag + std::abs(s) + (std::isfinite(k.lo[a]) ? std::abs(k.lo[a]) : 0.0) +
                                     (std::isfinite(k.hi[a]) ? std::abs(k.hi[a]) : 0.0));
        const double m = reach * (1.0 + 1e-6) + slack;
        bounded = bounded || std::isfinite(k.lo[a]) || std::isfinite(k.hi[a]);
        first = cell(wl - m, a);
        last = cell(wh + m, a);
      }
      r[2 * a] = first;
      r[2 * a + 1] = last;
    }
    boxless_[w] = !bounded;
  }
  auto covered = [&](std::size_t w) { return range_[6 * w + 1] >= range_[6 * w]; };
  // Counts (at b + 2), offsets, then the walls in ascending order with start_[b + 1] as bin b's
  // cursor, which leaves it at the bin's end: each list ascending, no cursor array.
  const std::size_t bins = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  start_.assign(bins + 2, 0);
  // An unbounded plane covers every bin except those wholly beyond its reach on its open side
  // (its distance is signed: behind it is inside). The bin's box is where cell() may put a
  // point, so the edge bins reach to infinity; the plane's distance is linear, so its least
  // value over the box is at a corner. The same widening as for boxes covers the rounding of
  // the distance the search computes. (The dryer's five planes were most of its binned wall
  // tests: leaving them out where out of reach took the search from 0.18 to 0.14 ms a build.)
  auto reaches = [&](std::size_t w, const std::uint32_t c[3]) {
    const WallKernel& k = walls[w];
    if (!(k.kind == WallKernel::Kind::Plane && k.unbounded)) return true;
    double least = 0.0, size = 1.0 + mag + hBin;
    for (int a = 0; a < 3; ++a) {
      const double o = shift[3 * w + a] + k.p[a];
      size += std::abs(shift[3 * w + a]) + std::abs(k.p[a]) + std::abs(k.disp[a]);
      if (k.n[a] > 0.0) {
        const double low = c[a] == 0 ? -std::numeric_limits<double>::infinity() : origin_[a] + c[a] * hBin;
        least += k.n[a] * (low - o);
      } else if (k.n[a] < 0.0) {
        const double high =
            c[a] == dims_[a] - 1 ? std::numeric_limits<double>::infinity() : origin_[a] + (c[a] + 1.0) * hBin;
        least += k.n[a] * (high - o);
      }
    }
    return !(least > reach * (1.0 + 1e-6) + 1e-9 * size);
  };
  auto forEachBin = [&](std::size_t w, auto&& f) {
    const std::uint32_t* r = &range_[6 * w];
    std::uint32_t c[3];
    for (c[2] = r[4]; c[2] <= r[5]; ++c[2])
      for (c[1] = r[2]; c[1] <= r[3]; ++c[1])
        for (c[0] = r[0]; c[0] <= r[1]; ++c[0])
          if (reaches(w, c)) f((static_cast<std::size_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0]);
  };
  for (std::size_t w = 0; w < nw; ++w)
    if (covered(w)) forEachBin(w, [&](std::size_t b) { ++start_[b + 2]; });
  for (std::size_t b = 0; b < bins; ++b) start_[b + 2] += start_[b + 1];
  entries_.resize(start_[bins + 1]);
  for (std::size_t w = 0; w < nw; ++w)
    if (covered(w)) forEachBin(w, [&](std::size_t b) { entries_[start_[b + 1]++] = static_cast<std::uint16_t>(w); });
}

}  // namespace dem
