#pragma once
/// Sorted spatial hash: cell keys from positions, a counting sort that permutes every
/// column, cell start/end tables, and the Verlet neighbour list built from them.
#include <cstdint>
#include <vector>

#include "core/simd/records.hpp"
#include "core/state/particles.hpp"

namespace dem {

/// Whether the grid spans z (3D spheres) or lies in the xy plane (2D disks).
enum class Dimension : std::uint8_t { Two = 2, Three = 3 };

/// Particles per block of the slot-major layout: the padding, so a block never straddles the
/// end of the columns, and fixed (not kLanes) so the layout and the history in checkpoints do not
/// depend on the build's SIMD width (an AVX2 build runs a block as two 8-lane halves).
inline constexpr std::size_t kBlock = kPadding;

/// A full (both-ways) Verlet list in CSR form: the neighbours of i are
/// j[start[i] .. start[i+1]), ordered by cell then index, so the list is a pure function of
/// the reference positions x0 and the storage order. Each particle sums its own forces, so
/// threads never write the same particle and results do not depend on the thread count.
///
/// The same list re-laid slot-major per block of kBlock consecutive particles (what the SIMD
/// kernel reads, lanes = particles): entry blockStart[b] + k * kBlock + l holds the k-th
/// neighbour of particle b * kBlock + l, or dummy() once that particle has no more; a block is
/// as deep as its busiest particle. The dummy's record lies 1e18 m away: no lane ever touches it,
/// so padding lanes and padding slots are inert without tails or masks in the layout.
/// Tangential history uses the slot-major layout for both kernels (historySlot()).
struct NeighborList {
  std::vector<std::uint32_t> start;  ///< size n+1
  std::vector<std::uint32_t> j;      ///< neighbour indices
  std::vector<std::uint32_t> blockStart;  ///< size blocks+1, in entries of bj
  Column<std::uint32_t> bj;               ///< slot-major neighbour indices (dummy() in padding)
  /// Accumulated tangential slip per slot-major entry (friction only; empty otherwise), m.
  Column<float> sx, sy, sz;
  /// Packed records per particle (padded(n) of them, then the dummy): the SIMD kernel's input,
  /// refreshed by the drift of the SIMD step and fully repacked after a rebuild (packed = false).
  Column<PairRecord> rec;
  Column<MotionRecord> mot;
  bool packed = false;     ///< rec/mot hold the current order and radii (reset by a rebuild)
  std::size_t packedN = 0; ///< particles they were packed for

  /// Neighbour slots of the CSR list (each touching-or-near pair twice).
  std::size_t slots() const { return j.size(); }
  /// History slots: the slot-major entries, padding included (the size of sx, sy, sz).
  std::size_t historySlots() const { return bj.size(); }
  /// Index of the dummy record.
  std::uint32_t dummy() const { return static_cast<std::uint32_t>(padded(start.empty() ? 0 : start.size() - 1)); }
  /// Slot-major entry of the k-th neighbour of particle i.
  std::size_t historySlot(std::size_t i, std::size_t k) const {
    return blockStart[i / kBlock] + k * kBlock + i % kBlock;
  }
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
