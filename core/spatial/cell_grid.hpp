#pragma once
/// Sorted spatial hash: cell keys from positions, a counting sort that permutes every
/// column, cell start/end tables, and the Verlet neighbour list built from them.
#include <cstdint>
#include <vector>

#include "core/state/particles.hpp"

namespace dem {

/// Whether the grid spans z (3D spheres) or lies in the xy plane (2D disks).
enum class Dimension : std::uint8_t { Two = 2, Three = 3 };

/// A full (both-ways) Verlet list in CSR form: the neighbours of i are
/// j[start[i] .. start[i+1]), ordered by cell then index, so the list is a pure function of
/// the reference positions x0 and the storage order. Each particle sums its own forces, so
/// threads never write the same particle and results do not depend on the thread count.
struct NeighborList {
  std::vector<std::uint32_t> start;  ///< size n+1
  std::vector<std::uint32_t> j;      ///< neighbour indices
  /// Accumulated tangential slip per list slot (friction only; empty otherwise), m.
  Column<float> sx, sy, sz;
  std::size_t slots() const { return j.size(); }
};

/// The grid of cells used for sorting and neighbour search.
class CellGrid {
 public:
  /// Sets x0 := x, computes cell keys and counting-sorts every particle column by key.
  /// `order` receives the permutation applied (new index k held old index order[k]).
  void sortParticles(Particles& p, float cellSize, Dimension dim, std::vector<ParticleIndex>& order);
  /// Builds cell tables from x0 (no reordering) and the neighbour list with cutoff
  /// r_i + r_j + skin measured on x0.
  void buildNeighbors(const Particles& p, float cellSize, float skin, Dimension dim, NeighborList& list);

  /// Number of cells in the last build.
  std::size_t cellCount() const { return cellStart_.empty() ? 0 : cellStart_.size() - 1; }

 private:
  void layout(const Particles& p, float cellSize, Dimension dim);
  std::uint32_t keyOf(float x, float y, float z) const;

  float origin_[3] = {0, 0, 0};
  float inv_ = 1.0f;
  std::int32_t dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> keys_;
  std::vector<std::uint32_t> cellStart_;  // size cells+1; particles of cell c: [cellStart[c], cellStart[c+1])
};

}  // namespace dem
