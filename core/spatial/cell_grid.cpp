#include "core/spatial/cell_grid.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace dem {

namespace {
// Keeps the dense grid bounded when a stray particle stretches the box: past this many cells
// per particle the cell size grows (fewer, larger cells; the cutoff test stays exact).
constexpr double kMaxCellsPerParticle = 8.0;
}  // namespace

void CellGrid::layout(const Particles& p, float cellSize, Dimension dim) {
  DEM_ASSERT(cellSize > 0.0f);
  std::size_t n = p.size();
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  if (n > 0) {
    lo[0] = hi[0] = p.x0[0]; lo[1] = hi[1] = p.y0[0]; lo[2] = hi[2] = p.z0[0];
    for (std::size_t i = 1; i < n; ++i) {
      lo[0] = std::min(lo[0], p.x0[i]); hi[0] = std::max(hi[0], p.x0[i]);
      lo[1] = std::min(lo[1], p.y0[i]); hi[1] = std::max(hi[1], p.y0[i]);
      lo[2] = std::min(lo[2], p.z0[i]); hi[2] = std::max(hi[2], p.z0[i]);
    }
  }
  int axes = dim == Dimension::Three ? 3 : 2;
  double h = cellSize;
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < axes; ++a) cells *= std::floor(static_cast<double>(hi[a] - lo[a]) / h) + 1.0;
    if (cells <= kMaxCellsPerParticle * static_cast<double>(n) + 64.0) break;
    h *= 1.5;
  }
  inv_ = static_cast<float>(1.0 / h);
  for (int a = 0; a < 3; ++a) {
    origin_[a] = lo[a];
    dims_[a] = a < axes ? static_cast<std::int32_t>(std::floor((hi[a] - lo[a]) * inv_)) + 1 : 1;
  }
  keys_.resize(n);
  for (std::size_t i = 0; i < n; ++i) keys_[i] = keyOf(p.x0[i], p.y0[i], p.z0[i]);
}

std::uint32_t CellGrid::keyOf(float x, float y, float z) const {
  auto cell = [&](float v, int a) {
    auto c = static_cast<std::int32_t>((v - origin_[a]) * inv_);
    return std::clamp(c, 0, dims_[a] - 1);
  };
  return static_cast<std::uint32_t>((cell(z, 2) * dims_[1] + cell(y, 1)) * dims_[0] + cell(x, 0));
}

void CellGrid::sortParticles(Particles& p, float cellSize, Dimension dim, std::vector<ParticleIndex>& order) {
  std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    p.x0[i] = static_cast<float>(p.x[i]);
    p.y0[i] = static_cast<float>(p.y[i]);
    p.z0[i] = static_cast<float>(p.z[i]);
  }
  layout(p, cellSize, dim);
  // Counting sort by cell key: stable, O(n + cells).
  std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  std::vector<std::uint32_t> count(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++count[keys_[i] + 1];
  for (std::size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[count[keys_[i]]++] = static_cast<ParticleIndex>(i);
  p.permute(order);
}

void CellGrid::buildNeighbors(const Particles& p, float cellSize, float skin, Dimension dim, NeighborList& list) {
  layout(p, cellSize, dim);
  std::size_t n = p.size();
  std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  // Cell start table (particles are sorted by key after sortParticles; on a restart they are
  // too, since the checkpoint holds the sorted order and x0).
  cellStart_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cellStart_[keys_[i] + 1];
  for (std::size_t c = 0; c < cells; ++c) cellStart_[c + 1] += cellStart_[c];
  std::vector<std::uint32_t> members(n);
  {
    std::vector<std::uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members[fill[keys_[i]]++] = static_cast<std::uint32_t>(i);
  }
  list.start.assign(n + 1, 0);
  list.j.clear();
  list.j.reserve(n * 14);
  int zr = dim == Dimension::Three ? 1 : 0;
  for (std::size_t i = 0; i < n; ++i) {
    list.start[i] = static_cast<std::uint32_t>(list.j.size());
    std::uint32_t key = keys_[i];
    std::int32_t cx = static_cast<std::int32_t>(key % dims_[0]);
    std::int32_t cy = static_cast<std::int32_t>((key / dims_[0]) % dims_[1]);
    std::int32_t cz = static_cast<std::int32_t>(key / dims_[0] / dims_[1]);
    float xi = p.x0[i], yi = p.y0[i], zi = p.z0[i], ri = p.radius[i] + skin;
    for (int dz = -zr; dz <= zr; ++dz) {
      std::int32_t z = cz + dz;
      if (z < 0 || z >= dims_[2]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        std::int32_t y = cy + dy;
        if (y < 0 || y >= dims_[1]) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          std::int32_t x = cx + dx;
          if (x < 0 || x >= dims_[0]) continue;
          std::size_t c = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
          for (std::uint32_t m = cellStart_[c]; m < cellStart_[c + 1]; ++m) {
            std::uint32_t j = members[m];
            if (j == i) continue;
            float ddx = xi - p.x0[j], ddy = yi - p.y0[j], ddz = zi - p.z0[j];
            float cut = ri + p.radius[j];
            if (ddx * ddx + ddy * ddy + ddz * ddz < cut * cut) list.j.push_back(j);
          }
        }
      }
    }
  }
  list.start[n] = static_cast<std::uint32_t>(list.j.size());

  // Slot-major re-layout per block (see NeighborList); padding slots point at the dummy.
  std::size_t blocks = padded(n) / kBlock;
  std::uint32_t dummy = list.dummy();
  list.blockStart.assign(blocks + 1, 0);
  for (std::size_t b = 0; b < blocks; ++b) {
    std::uint32_t depth = 0;
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) depth = std::max(depth, list.start[i + 1] - list.start[i]);
    list.blockStart[b + 1] = list.blockStart[b] + depth * static_cast<std::uint32_t>(kBlock);
  }
  list.bj.assign(list.blockStart[blocks], dummy);
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t s = list.start[i]; s < list.start[i + 1]; ++s) list.bj[list.historySlot(i, s - list.start[i])] = list.j[s];
  list.packed = false;
}

}  // namespace dem
