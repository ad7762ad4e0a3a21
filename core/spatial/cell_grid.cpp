#include "core/spatial/cell_grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/simd/records.hpp"

namespace dem {

namespace {
// Keeps the dense grid bounded when a stray particle stretches the box: past this many cells
// per particle the cell size grows (fewer, larger cells; the cutoff test stays exact).
constexpr double kMaxCellsPerParticle = 8.0;
}  // namespace

std::string NeighborList::layoutError(std::size_t n) {
  const std::size_t np = padded(n), blocks = np / kBlock;
  if (blockStart.size() != blocks + 1 || blockStart[0] != 0) return "neighbour blocks";
  for (std::size_t b = 0; b < blocks; ++b)
    if (blockStart[b + 1] < blockStart[b] || (blockStart[b + 1] - blockStart[b]) % kBlock != 0)
      return "neighbour blocks";
  const std::size_t entries = blockStart.back();
  if ((narrow() ? near.size() : far.size()) != entries || (narrow() ? far.size() : near.size()) != 0)
    return "neighbour offsets";
  total = 0;
  for (std::size_t i = 0; i < np; ++i) {
    const std::size_t d = depth(i);
    bool ended = i >= n;  // padding lanes have no neighbours
    for (std::size_t k = 0; k < d; ++k) {
      const std::ptrdiff_t off = offset(historySlot(i, k));
      const std::ptrdiff_t j = static_cast<std::ptrdiff_t>(i) + off;
      if (off == 0) {
        ended = true;
        continue;
      }
      if (ended || j < 0 || j >= static_cast<std::ptrdiff_t>(n)) return "neighbour offsets";
      ++total;
    }
  }
  built = n;
  return "";
}

void spanPeriods(const PositionFrame& frame, float lo[3], float hi[3], float period[3]) {
  for (int a = 0; a < 3; ++a) {
    period[a] = frame.periodic(a) ? static_cast<float>(frame.period[a]) : 0.0f;
    if (frame.periodic(a)) {
      lo[a] = static_cast<float>(frame.periodCentre[a] - 0.5 * frame.period[a]);
      hi[a] = static_cast<float>(frame.periodCentre[a] + 0.5 * frame.period[a]);
    }
  }
}

GridGeometry GridGeometry::fit(const float lo[3], const float hi[3], std::size_t n, float cellSize, Dimension dim,
                               const float period[3]) {
  DEM_ASSERT(cellSize > 0.0f);
  GridGeometry g;
  int axes = dim == Dimension::Three ? 3 : 2;
  const auto periodic = [&](int a) { return period && period[a] > 0.0f; };
  // Cells along axis a at size h: a periodic axis's tile the period (the last one wider).
  const auto along = [&](int a, double h) {
    return periodic(a) ? std::max(1.0, std::floor(static_cast<double>(period[a]) / h))
                       : std::floor(static_cast<double>(hi[a] - lo[a]) / h) + 1.0;
  };
  double h = static_cast<double>(cellSize);
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < axes; ++a) cells *= along(a, h);
    if (cells <= kMaxCellsPerParticle * static_cast<double>(n) + 64.0) break;
    h *= 1.5;
  }
  g.inv = static_cast<float>(1.0 / h);
  for (int a = 0; a < 3; ++a) {
    g.origin[a] = lo[a];
    if (a >= axes)
      g.dims[a] = 1;
    else if (periodic(a))
      g.dims[a] = std::max(1, static_cast<std::int32_t>(std::floor(period[a] * g.inv)));
    else
      g.dims[a] = static_cast<std::int32_t>(std::floor((hi[a] - lo[a]) * g.inv)) + 1;
  }
  int slow = axes - 1;
  for (int a = axes - 2; a >= 0; --a)
    if (g.dims[a] > g.dims[slow]) slow = a;
  // The other two in index order (in 2D, z, one cell deep, is the middle one).
  int k = 0;
  for (int a = 0; a < 3; ++a)
    if (a != slow) g.keyAxis[k++] = a;
  g.keyAxis[2] = slow;
  return g;
}

void CellGrid::layout(const Particles& p, float cellSize, Dimension dim) {
  DEM_ASSERT(cellSize > 0.0f);
  std::size_t n = p.size();
  // kPadding more: the neighbour scan loads kLanes from any index below n (the extra lanes masked).
  bx_.resize(n + kPadding);
  by_.resize(n + kPadding);
  bz_.resize(n + kPadding);
  br_.resize(n + kPadding);
  for (std::size_t i = 0; i < n; ++i) {
    br_[i] = p.rec[i].radius;
    bx_[i] = buildPosition(p.px(i));
    by_[i] = buildPosition(p.py(i));
    bz_[i] = buildPosition(p.pz(i));
  }
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  if (n > 0) {
    lo[0] = hi[0] = bx_[0];
    lo[1] = hi[1] = by_[0];
    lo[2] = hi[2] = bz_[0];
    for (std::size_t i = 1; i < n; ++i) {
      lo[0] = std::min(lo[0], bx_[i]);
      hi[0] = std::max(hi[0], bx_[i]);
      lo[1] = std::min(lo[1], by_[i]);
      hi[1] = std::max(hi[1], by_[i]);
      lo[2] = std::min(lo[2], bz_[i]);
      hi[2] = std::max(hi[2], bz_[i]);
    }
  }
  spanPeriods(p.frame(), lo, hi, period_);
  std::size_t count = n;
  if (shared_) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = shared_->lo[a];
      hi[a] = shared_->hi[a];
    }
    count = shared_->particles;
  }
  for (int a = 0; a < 3; ++a) {
    lo_[a] = static_cast<double>(lo[a]);
    hi_[a] = static_cast<double>(hi[a]);
  }
  geom_ = GridGeometry::fit(lo, hi, count, cellSize, dim, period_);
  for (int a = 0; a < 3; ++a) dims_[a] = geom_.dims[geom_.keyAxis[a]];
  firstPlane_ = 0;
  if (shared_) {
    // The planes held here; every grain here lies in them (its own and its ghosts').
    const int slab = geom_.slabAxis();
    firstPlane_ = std::max(0, shared_->first);
    dims_[2] = std::max(1, std::min(geom_.dims[slab], shared_->last) - firstPlane_);
  }
  keys_.resize(n);
  for (std::size_t i = 0; i < n; ++i) keys_[i] = keyOf(bx_[i], by_[i], bz_[i]);
}

void CellGrid::releaseBuildPositions() {
  releaseMemory(bx_);
  releaseMemory(by_);
  releaseMemory(bz_);
  releaseMemory(br_);
}

std::uint32_t CellGrid::keyOf(float x, float y, float z) const {
  const float v[3] = {x, y, z};
  const std::int32_t fast = geom_.cell(v[geom_.keyAxis[0]], geom_.keyAxis[0]);
  const std::int32_t mid = geom_.cell(v[geom_.keyAxis[1]], geom_.keyAxis[1]);
  const std::int32_t slow =
      std::clamp(geom_.cell(v[geom_.keyAxis[2]], geom_.keyAxis[2]) - firstPlane_, 0, dims_[2] - 1);
  return static_cast<std::uint32_t>((slow * dims_[1] + mid) * dims_[0] + fast);
}

void CellGrid::sortParticles(Particles& p, float cellSize, Dimension dim, std::vector<ParticleIndex>& order) {
  std::size_t n = p.size();
  layout(p, cellSize, dim);
  // Counting sort by cell key (cells in rows along keyAxis[0]), O(n + cells). Tried and dropped
  // (1M-grain bench bed, 1 thread, best of 4 alternating runs): cells along a Morton
  // curve, and Morton-ordered runs of 8 cells along x. Both put most neighbours closer in memory,
  // yet both were slower (-20 to -32 %, and -17 %): in row order a block's partners come as
  // nine sequential streams (3 x 3 rows of cells) that the hardware prefetcher follows, however far
  // apart the rows are; along a curve they jump.
  std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  std::vector<std::uint32_t> count(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++count[keys_[i] + 1];
  for (std::size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[count[keys_[i]]++] = static_cast<ParticleIndex>(i);
  // A cell's grains by id (insertion sort: a few grains a cell), not in the order they came in:
  // the order a row sums its partners in is then the same on every process that holds them.
  for (std::size_t c = 0, begin = 0; c < cells; begin = count[c], ++c)
    for (std::size_t k = begin + 1; k < count[c]; ++k) {
      const ParticleIndex moving = order[k];
      const std::uint32_t id = p.id[moving];
      std::size_t m = k;
      for (; m > begin && p.id[order[m - 1]] > id; --m) order[m] = order[m - 1];
      order[m] = moving;
    }
  // Recomputed by every layout: not kept between builds (nor through the permutation).
  releaseMemory(keys_);
  releaseBuildPositions();
  p.permute(order);
}

void CellGrid::buildNeighbors(const Particles& p, float cellSize, float skin, Dimension dim, NeighborList& list,
                              std::size_t rowsBegin, std::size_t rowsEnd) {
  layout(p, cellSize, dim);
  std::size_t n = p.size();
  std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  // Cell start table. The particles are sorted by key (sortParticles, just before), so cell c
  // holds indices [cellStart[c], cellStart[c+1]) and no member table is needed (4 bytes a grain
  // less).
  cellStart_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    DEM_ASSERT(i == 0 || keys_[i - 1] <= keys_[i]);
    ++cellStart_[keys_[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cellStart_[c + 1] += cellStart_[c];
  // Positions move at most skin/2 and a step from here before the next build (the world stops
  // past two skins); the frame has room for 2 skins and 5 % of the extent more.
  double extent = std::max({hi_[0] - lo_[0], hi_[1] - lo_[1], hi_[2] - lo_[2]});
  frame_ = PositionFrame::covering(lo_, hi_, 2.0 * static_cast<double>(skin) + 0.05 * extent);

  // Offset width: a neighbour of a particle in cell c lies in cells c - w .. c + w (keys
  // in rows, w one plane, one row and one cell), so the index span of that key window bounds
  // |j - i| before any pair is searched.
  // In key order (c below: the cell along keyAxis[0]; y, z: keyAxis[1], keyAxis[2]); an axis
  // one cell deep (z in 2D) adds no plane or row.
  // Round a periodic seam the window spans that axis's every cell (c - 1 is the last one).
  bool wraps[3];  // in key order
  for (int k = 0; k < 3; ++k) wraps[k] = period_[geom_.keyAxis[k]] > 0.0f && dims_[k] > 1;
  const std::size_t plane = static_cast<std::size_t>(dims_[0]) * dims_[1];
  const std::size_t w = (dims_[2] > 1 ? plane * (wraps[2] ? dims_[2] - 1 : 1) : 0) +
                        (dims_[1] > 1 ? static_cast<std::size_t>(dims_[0]) * (wraps[1] ? dims_[1] - 1 : 1) : 0) +
                        (wraps[0] ? dims_[0] - 1 : 1);
  // The window is clamped to the planes beside the cell's (where keyAxis[2] does not wrap, its
  // stencil's reach): w's row and cell would reach a plane further (a periodic keyAxis[1]'s
  // row term, most of one), which a split process does not hold. Split over processes, the
  // span of the own cells (their clamped windows lie in the own and ghost planes held here),
  // the widest over every process: the width one process chooses.
  const bool clampPlanes = !wraps[2] && dims_[2] > 1;
  std::size_t span = 0, c0 = 0, c1 = cells;
  if (shared_) {
    c0 = static_cast<std::size_t>(std::clamp(shared_->ownFirst - firstPlane_, 0, dims_[2])) * plane;
    c1 = static_cast<std::size_t>(std::clamp(shared_->ownLast - firstPlane_, 0, dims_[2])) * plane;
  }
  for (std::size_t c = c0; c < c1; ++c) {
    if (cellStart_[c] == cellStart_[c + 1]) continue;
    std::size_t a = c >= w ? c - w : 0, b = std::min(cells, c + w + 1);
    if (clampPlanes) {
      const std::size_t pc = c / plane;
      a = std::max(a, pc > 0 ? (pc - 1) * plane : 0);
      b = std::min(b, (pc + 2) * plane);
    }
    const std::size_t lo = cellStart_[a], hi = cellStart_[b];
    span = std::max(span, hi - 1 - lo);
  }
  if (shared_ && shared_->widest) span = shared_->widest(span);
  const bool narrow = span <= static_cast<std::size_t>(std::min(narrowSpan_, NeighborList::kNarrowSpan));

  const std::size_t blocks = padded(n) / kBlock;
  list.built = n;
  list.total = 0;
  list.blockStart.assign(blocks + 1, 0);
  // The width in use keeps its capacity (a rebuild reuses it); the other is freed.
  list.narrowOffsets = narrow;
  Column<std::int16_t>& near = list.near;
  Column<std::int32_t>& far = list.far;
  if (narrow) {
    releaseMemory(far);
    near.clear();
    near.reserve(padded(n) * 14);
  } else {
    releaseMemory(near);
    far.clear();
    far.reserve(padded(n) * 14);
  }
  std::size_t entries = 0;
  const float* x0 = bx_.data();
  const float* y0 = by_.data();
  const float* z0 = bz_.data();
  const float* rad = br_.data();
  // The rows' candidates kLanes at a time: the same fp32 operations as one at a time, lanes
  // past the row or on i itself masked off, the hits kept in index order. On the softened
  // dryer (kn / 1000; ~150k candidates, 25k rows and 28k neighbours a build) one at a time
  // took 0.64 ms a build (~4 ns a candidate), kLanes at a time 0.21 ms.
  using V = Wide<float>;
  constexpr std::size_t kL = kLanes;
  static_assert(kL <= 32, "lane bits are a uint32");
  constexpr std::uint32_t kAll = kL == 32 ? ~0u : (1u << kL) - 1u;
  std::size_t counts[kBlock];
  // The index ranges of the rows around the last key (cells x-1 .. x+1 of a row are
  // consecutive keys, so their grains are one range, in the same order as cell by cell): the
  // grains of a cell share them, and sorted by key they come one after another.
  // The rows of cells c - 1 .. c + 1 along the two slower key axes, each a range of the cells
  // x - 1 .. x + 1 (consecutive keys). Round a periodic seam a row may be two ranges (x - 1 is
  // the last cell), and the rows no longer come in index order: they are sorted, so the hits
  // still ascend in j.
  const bool periodic = wraps[0] || wraps[1] || wraps[2];
  std::uint32_t rowBegin[18], rowEnd[18], rows = 0, rowsKey = std::numeric_limits<std::uint32_t>::max();
  // The cells c - 1, c, c + 1 along key axis k: clipped to the grid, or round the seam (each
  // once, however few cells the axis has).
  const auto around = [&](int k, std::int32_t c, std::int32_t out[3]) {
    int m = 0;
    for (int d = -1; d <= 1; ++d) {
      std::int32_t v = c + d;
      if (wraps[k]) v = (v + dims_[k]) % dims_[k];
      if (v < 0 || v >= dims_[k]) continue;
      bool seen = false;
      for (int e = 0; e < m; ++e) seen = seen || out[e] == v;
      if (!seen) out[m++] = v;
    }
    return m;
  };
  // The minimum image of fp32 differences on the periodic axes (x, y, z order, 0: free).
  const float px = period_[0], py = period_[1], pz = period_[2];
  const auto image = [](V d, float period) {
    if (period == 0.0f) return d;
    const V half(0.5f * period), full(period);
    d = selectLanes(d > half, d - full, d);
    return selectLanes(d < V(0.0f) - half, d + full, d);
  };
  for (std::size_t b = 0; b < blocks; ++b) {
    // The block's neighbours per particle, then laid out slot-major (padding: offset 0).
    std::size_t depth = 0;
    for (std::size_t l = 0; l < kBlock; ++l) {
      std::vector<std::uint32_t>& out = scratch_[l];
      counts[l] = 0;
      std::size_t i = b * kBlock + l;
      if (i >= n || i < rowsBegin || i >= rowsEnd) continue;
      const std::uint32_t key = keys_[i];
      if (key != rowsKey) {
        rowsKey = key;
        rows = 0;
        const std::int32_t cx = static_cast<std::int32_t>(key % dims_[0]);
        const std::int32_t cy = static_cast<std::int32_t>((key / dims_[0]) % dims_[1]);
        const std::int32_t cz = static_cast<std::int32_t>(key / dims_[0] / dims_[1]);
        std::int32_t zs[3], ys[3], xs[3];
        const int nz = around(2, cz, zs), ny = around(1, cy, ys), nx = around(0, cx, xs);
        // The x cells as runs of consecutive cells (one range each).
        std::int32_t runFirst[3], runLast[3];
        int runs = 0;
        for (int e = 1; e < nx; ++e)  // at most three: an insertion sort
          for (int m = e; m > 0 && xs[m - 1] > xs[m]; --m) std::swap(xs[m - 1], xs[m]);
        for (int e = 0; e < nx; ++e) {
          if (runs > 0 && xs[e] == runLast[runs - 1] + 1)
            runLast[runs - 1] = xs[e];
          else {
            runFirst[runs] = runLast[runs] = xs[e];
            ++runs;
          }
        }
        for (int a = 0; a < nz; ++a)
          for (int b2 = 0; b2 < ny; ++b2) {
            const std::size_t row = (static_cast<std::size_t>(zs[a]) * dims_[1] + ys[b2]) * dims_[0];
            for (int r = 0; r < runs; ++r) {
              rowBegin[rows] = cellStart_[row + static_cast<std::size_t>(runFirst[r])];
              rowEnd[rows] = cellStart_[row + static_cast<std::size_t>(runLast[r]) + 1];
              ++rows;
            }
          }
        // In index order (the ranges are disjoint: distinct cells). Without a seam they come
        // in it already: planes, then rows, ascending.
        if (periodic)
          for (std::uint32_t a = 1; a < rows; ++a)
            for (std::uint32_t m = a; m > 0 && rowBegin[m - 1] > rowBegin[m]; --m) {
              std::swap(rowBegin[m - 1], rowBegin[m]);
              std::swap(rowEnd[m - 1], rowEnd[m]);
            }
      }
      float xi = x0[i], yi = y0[i], zi = z0[i], ri = rad[i] + skin;
      const V xv(xi), yv(yi), zv(zi), rv(ri);
      std::size_t cnt = 0;
      for (std::uint32_t rw = 0; rw < rows; ++rw) {
        const std::uint32_t jb = rowBegin[rw], je = rowEnd[rw];
        // Room for the row and a register more (appendLaneIndices).
        if (out.size() < cnt + (je - jb) + kL) out.resize(2 * (cnt + (je - jb) + kL));
        std::uint32_t* o = out.data();
        for (std::uint32_t j = jb; j < je; j += static_cast<std::uint32_t>(kL)) {
          V ddx = xv - loadLanesUnaligned<V>(x0 + j), ddy = yv - loadLanesUnaligned<V>(y0 + j),
            ddz = zv - loadLanesUnaligned<V>(z0 + j);
          if (periodic) {
            ddx = image(ddx, px);
            ddy = image(ddy, py);
            ddz = image(ddz, pz);
          }
          const V cut = rv + loadLanesUnaligned<V>(rad + j);
          const V d2 = ddx * ddx + ddy * ddy + ddz * ddz;
          std::uint32_t live = je - j >= kL ? kAll : (1u << (je - j)) - 1u;
          if (i - j < kL) live &= ~(1u << (i - j));  // i itself (i - j wraps when j > i)
          std::uint32_t hits = laneBits(d2 < cut * cut) & live;
          // The kernels skip d^2 = 0 (the padding's self-pairs): two grains at one point
          // would pass through each other unnoticed, so they are refused here.
          if (const std::uint32_t same = laneBits(d2 == V(0.0f)) & live) {
            const std::uint32_t k = j + static_cast<std::uint32_t>(std::countr_zero(same));
            throw Error(
                fmt::format("grains {} and {} are at the same position ({}, {}, {}) m: two grains cannot coincide",
                            p.id[i], p.id[k], xi, yi, zi));
          }
          cnt += appendLaneIndices(o + cnt, hits, j);
        }
      }
      counts[l] = cnt;
      if (cnt > std::numeric_limits<std::uint16_t>::max())
        throw Error(fmt::format(
            "particle {} has {} neighbours within r + skin (at most 65535): is the skin or a radius far too large?", i,
            cnt));
      list.total += cnt;
      depth = std::max(depth, cnt);
    }
    const std::size_t base = entries;
    entries += depth * kBlock;
    if (narrow)
      near.resize(entries, 0);
    else
      far.resize(entries, 0);
    for (std::size_t l = 0; l < kBlock; ++l) {
      const auto i = static_cast<std::int64_t>(b * kBlock + l);
      for (std::size_t k = 0; k < counts[l]; ++k) {
        const std::int64_t off = static_cast<std::int64_t>(scratch_[l][k]) - i;
        if (narrow)
          near[base + k * kBlock + l] = static_cast<std::int16_t>(off);
        else
          far[base + k * kBlock + l] = static_cast<std::int32_t>(off);
      }
    }
    if (entries > std::numeric_limits<std::uint32_t>::max())
      throw Error(fmt::format(
          "neighbour list of {} entries is too long (at most 2^32): too many grains or too large a skin", entries));
    list.blockStart[b + 1] = static_cast<std::uint32_t>(entries);
  }
  releaseMemory(keys_);
  releaseMemory(cellStart_);
  releaseBuildPositions();
  list.packed = false;
}

}  // namespace dem
