#pragma once
/// Sorted spatial hash: cell keys from positions, a counting sort that permutes every
/// column, cell start/end tables, and the Verlet neighbour list built from them.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/state/column.hpp"
#include "core/state/particles.hpp"

namespace dem {

/// Whether the grid spans z (3D spheres) or lies in the xy plane (2D disks).
enum class Dimension : std::uint8_t { Two = 2, Three = 3 };

/// Particles per block of the slot-major layout: the padding, so a block never straddles the
/// end of the columns, and fixed (not kLanes) so the layout and the history in checkpoints do not
/// depend on the build's SIMD width (an AVX2 build runs a block as two 8-lane halves).
inline constexpr std::size_t kBlock = kPadding;

/// A full (both-ways) Verlet list laid out slot-major per block of kBlock consecutive particles
/// (what the SIMD kernel reads, lanes = particles): entry blockStart[b] + k * kBlock + l holds
/// the k-th neighbour j of particle i = b * kBlock + l as the offset j - i, or 0 (i itself) once
/// that particle has no more; a block is as deep as its busiest particle. The neighbours of a
/// particle are ordered by cell, then index, so the list is a pure function of the positions at
/// its build (rounded to fp32) and the storage order; the cells come in key order and the
/// storage is sorted by key, so a row ascends in j (the history carry-over stops on it). Each
/// particle sums its own forces, so threads never write the same particle and results do not
/// depend on the thread count. Padding lanes and padding slots are inert without tails or
/// masks: a particle's distance to itself is exactly zero, and both kernels count a pair only
/// at 0 < d^2 < (r_i + r_j)^2.
///
/// The offsets are int16 (`near`) whenever the build can prove every neighbour lies within
/// kNarrowSpan storage indices, which the spatial sort makes the usual case (the 1M-grain bench
/// bed spans 6.5k: cells in rows, so the window is two planes of cells), else int32 (`far`);
/// exactly one of the two is filled. int16 halves the list (24 instead of 48 B a grain at 1M)
/// and what the force pass streams of it. The scalar reference walks the same layout
/// (historySlot()), and tangential history is kept per entry for both kernels. There is no
/// second (CSR) copy: at 50k grains it was 52 of the 276 bytes per particle.
struct NeighborList {
  /// Largest |j - i| the int16 layout takes.
  static constexpr std::int32_t kNarrowSpan = 32767;
  std::vector<std::uint32_t> blockStart;  ///< size blocks+1, in entries
  Column<std::int16_t> near;              ///< slot-major offsets j - i (0 in padding), narrow builds
  Column<std::int32_t> far;               ///< the same as int32, where some neighbour is further
  bool narrowOffsets = true;              ///< which of near / far the last build filled
  std::size_t built = 0;                  ///< particles the list was built for
  std::size_t total = 0;                  ///< neighbour slots in use (not padding)
  /// Accumulated tangential slip per slot-major entry (friction only; empty otherwise), m.
  Column<float> sx, sy, sz;
  /// Whether the particles' records (Particles::rec) hold u for the current order: reset by a
  /// build; the next drift sets it first (their positions, radii and 1/m are state).
  bool packed = false;
  std::size_t packedN = 0;  ///< particles they were packed for

  /// Particles the list was built for.
  std::size_t size() const { return built; }
  /// Neighbour slots (each touching-or-near pair twice).
  std::size_t slots() const { return total; }
  /// Whether the offsets are int16 (near) rather than int32 (far).
  bool narrow() const { return narrowOffsets; }
  /// History slots: the slot-major entries, padding included (the size of sx, sy, sz).
  std::size_t historySlots() const { return blockStart.empty() ? 0 : blockStart.back(); }
  /// Slot-major entry of the k-th neighbour of particle i.
  std::size_t historySlot(std::size_t i, std::size_t k) const {
    return blockStart[i / kBlock] + k * kBlock + i % kBlock;
  }
  /// j - i of slot-major entry e (0 in padding).
  std::ptrdiff_t offset(std::size_t e) const { return narrow() ? near[e] : far[e]; }
  /// Slots of i's block per particle (its busiest particle's neighbours).
  std::size_t depth(std::size_t i) const { return (blockStart[i / kBlock + 1] - blockStart[i / kBlock]) / kBlock; }
  /// f(i, e, off) for every slot-major entry e of particles [0, n) (n <= size()), as the list
  /// lies: block by block, slot k of every lane, so each particle's entries come in k order,
  /// particles interleaved; off is the entry's j - i, 0 past the end of i's row. For walks over
  /// the whole list (the rebuild's history collect): a row per particle, branching per test,
  /// was 0.56 of a 2.05 ms rebuild on the softened dryer with friction 0.5; this walk 0.23 ms.
  template <class F>
  void forEachEntry(std::size_t n, F&& f) const {
    const std::size_t blocks = padded(n) / kBlock;
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::size_t lanes = std::min(kBlock, n - b * kBlock);
      for (std::size_t row = blockStart[b]; row < blockStart[b + 1]; row += kBlock)
        for (std::size_t l = 0; l < lanes; ++l) f(b * kBlock + l, row + l, offset(row + l));
    }
  }
  /// Lays out rows for particles [0, n) that are known already (a world gathered from or
  /// split over processes, not a build): length(i) is i's neighbour count, entry(i, k, slip)
  /// returns its k-th neighbour's offset j - i and writes the slip (with `history`) into
  /// slip[3]. The width is narrowOffsets as set; the offsets must fit it.
  template <class Length, class Entry>
  void layOut(std::size_t n, bool history, Length&& length, Entry&& entry) {
    const std::size_t blocks = padded(n) / kBlock;
    blockStart.assign(blocks + 1, 0);
    for (std::size_t b = 0; b < blocks; ++b) {
      std::size_t deepest = 0;
      for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) deepest = std::max(deepest, length(i));
      blockStart[b + 1] = blockStart[b] + static_cast<std::uint32_t>(deepest * kBlock);
    }
    const std::size_t entries = blockStart.back();
    if (narrowOffsets) {
      far.clear();
      near.assign(entries, 0);
    } else {
      near.clear();
      far.assign(entries, 0);
    }
    if (history) {
      sx.assign(entries, 0.0f);
      sy.assign(entries, 0.0f);
      sz.assign(entries, 0.0f);
    }
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0, d = length(i); k < d; ++k) {
        const std::size_t h = historySlot(i, k);
        float slip[3] = {0, 0, 0};
        const std::int64_t off = entry(i, k, slip);
        if (narrowOffsets)
          near[h] = static_cast<std::int16_t>(off);
        else
          far[h] = static_cast<std::int32_t>(off);
        if (history) {
          sx[h] = slip[0];
          sy[h] = slip[1];
          sz[h] = slip[2];
        }
      }
  }
  /// Number of neighbours of i: its slots up to the first offset 0 (no count is stored: a
  /// neighbour is never i itself, so 0 ends the row; 2 bytes a grain less). And the k-th.
  /// Used by tests and checks; the kernels and the rebuild walk the slots themselves
  /// (historySlot(), forEachEntry()).
  std::size_t neighbors(std::size_t i) const {
    const std::size_t d = depth(i);
    std::size_t k = 0;
    while (k < d && offset(historySlot(i, k)) != 0) ++k;
    return k;
  }
  std::uint32_t neighbor(std::size_t i, std::size_t k) const {
    return static_cast<std::uint32_t>(static_cast<std::ptrdiff_t>(i) + offset(historySlot(i, k)));
  }
  /// f(offsets) with the filled column's data (const std::int16_t* or const std::int32_t*):
  /// how kernels templated on the width pick theirs.
  template <class F>
  decltype(auto) withOffsets(F&& f) const {
    return narrow() ? f(near.data()) : f(far.data());
  }
  /// Bytes of the offsets (capacity).
  std::size_t offsetBytes() const { return near.capacity() * sizeof(near[0]) + far.capacity() * sizeof(far[0]); }
  /// Why the blocks and offsets are not a list of n particles (every neighbour a live particle
  /// other than itself, then only padding 0), or "" when they are; sets built and total. Checkpoints call
  /// it so that a damaged file cannot send the kernels outside the columns.
  std::string layoutError(std::size_t n);
};

/// The position a build measures for coordinate v: the double rounded to fp32 (the cells, the
/// cutoff test and the wall candidates all use it).
inline float buildPosition(double v) { return static_cast<float>(v); }

/// Where the cells lie: the origin, the inverse cell size and the cells per axis, fitted to a
/// box of build positions (fp32) holding n grains, and the order of the axes in the cell keys.
/// A pure function of its inputs, so processes that agree on the box and the count agree on
/// every cell and key.
///
/// The keys run fastest along keyAxis[0] and slowest along keyAxis[2], the axis with the most
/// cells (z on ties, then y; in 2D x or y, z being one cell deep): a domain is split along it
/// (slabs of planes: a process's cells are one range of keys, so its grains are one range of
/// the sorted storage), and the int16 offsets' window, two planes of cells, is the smallest.
/// A periodic axis: the grid spans the period wherever the grains are in it. Sets lo and hi
/// of each periodic axis of `frame` to its period and period[a] to its length (0: free), in
/// fp32 as the grid holds them; a free axis's lo and hi are left as they are.
void spanPeriods(const PositionFrame& frame, float lo[3], float hi[3], float period[3]);

struct GridGeometry {
  float origin[3] = {0, 0, 0};
  float inv = 1.0f;
  std::int32_t dims[3] = {1, 1, 1};
  int keyAxis[3] = {0, 1, 2};
  /// The axis the keys run slowest along (and a domain is split along).
  int slabAxis() const { return keyAxis[2]; }
  /// period[a] > 0: axis a is periodic over [lo[a], lo[a] + period[a]) (hi[a] ignored): its cells
  /// tile the period, the last one wider than the rest (up to twice), so cells c - 1 .. c + 1
  /// taken round the seam hold every partner (period >= 2 * the cutoff; World checks it).
  static GridGeometry fit(const float lo[3], const float hi[3], std::size_t n, float cellSize, Dimension dim,
                          const float period[3] = nullptr);
  /// The cell of build coordinate v on axis a (clamped to the grid).
  std::int32_t cell(float v, int a) const {
    const auto c = static_cast<std::int32_t>((v - origin[a]) * inv);
    return std::clamp(c, 0, dims[a] - 1);
  }
  /// Where plane k of cells begins on axis a (k = dims[a]: where the grid ends), m.
  float planeStart(std::int32_t k, int a) const { return origin[a] + static_cast<float>(k) / inv; }
  /// The plane boundary nearest coordinate v on axis a, in [0, dims[a]].
  std::int32_t nearestPlaneStart(float v, int a) const {
    return std::clamp(static_cast<std::int32_t>(std::lround((v - origin[a]) * inv)), 0, dims[a]);
  }
};

/// What the processes of a split domain agree on before a build: the box of every process's
/// build positions and their count, and which planes of cells (along slabAxis) this process
/// holds, its own and the ghosts' beside them: [first, last) (GridGeometry::slabAxis).
struct SharedLayout {
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  std::size_t particles = 0;
  std::int32_t first = 0, last = 0;
  std::int32_t ownFirst = 0, ownLast = 0;  ///< the own planes, [ownFirst, ownLast)
  /// The largest of every process's value (a collective): the offsets' width is agreed on.
  std::function<std::size_t(std::size_t)> widest;
};

/// The grid of cells used for sorting and neighbour search.
class CellGrid {
 public:
  /// Computes cell keys from the positions (rounded to fp32) and sorts every particle column by
  /// key, a cell's grains by id (so the order is the same whichever grains a process holds).
  /// `order` receives the permutation applied (new index k held old index order[k]).
  void sortParticles(Particles& p, float cellSize, Dimension dim, std::vector<ParticleIndex>& order);
  /// Builds cell tables from the positions (no reordering) and the neighbour list with cutoff
  /// r_i + r_j + skin measured on the positions rounded to fp32 (buildPosition). Only particles
  /// [rowsBegin, rowsEnd) get rows (a process's own grains; its ghosts are partners only).
  void buildNeighbors(const Particles& p, float cellSize, float skin, Dimension dim, NeighborList& list,
                      std::size_t rowsBegin = 0, std::size_t rowsEnd = static_cast<std::size_t>(-1));
  /// Lays the next builds out on a box, count and plane window agreed with other processes
  /// (nullptr: the particles' own, as one process).
  void share(const SharedLayout* layout) { shared_ = layout; }
  /// The tightest fixed-point frame over the last build's positions, with room for them to
  /// move until the next (the world reframes the particles in it).
  const PositionFrame& buildFrame() const { return frame_; }
  /// The box of the last build's positions (fp32, buildPosition), m.
  void buildBounds(double lo[3], double hi[3]) const {
    for (int a = 0; a < 3; ++a) {
      lo[a] = lo_[a];
      hi[a] = hi_[a];
    }
  }
  /// Largest index span the int16 layout is used for (tests lower it to exercise int32).
  void setNarrowSpan(std::int32_t span) { narrowSpan_ = span; }

  /// The whole grid of the last build (every process's).
  const GridGeometry& geometry() const { return geom_; }
  /// Number of cells in the last build.
  std::size_t cellCount() const { return static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2]; }

 private:
  /// Takes the build positions (fp32), the bounds, the cell size and the keys from p.
  void layout(const Particles& p, float cellSize, Dimension dim);
  void releaseBuildPositions();
  std::uint32_t keyOf(float x, float y, float z) const;

  GridGeometry geom_;  // the whole grid (every process's)
  // The cells held here in key order (dims_[0] along keyAxis[0]): geom_'s, less the planes
  // outside the window along the slab axis (keyAxis[2]).
  std::int32_t dims_[3] = {1, 1, 1};
  std::int32_t firstPlane_ = 0;  // the window's first plane along the slab axis
  const SharedLayout* shared_ = nullptr;
  std::vector<std::uint32_t> keys_;
  // Size cells+1; particles of cell c: [cellStart[c], cellStart[c+1]). Only the build reads it,
  // so it is freed after (~3 bytes a grain at 1M: one cell per grain or so).
  std::vector<std::uint32_t> cellStart_;
  std::vector<std::uint32_t> scratch_[kBlock];    // one block's neighbours while it is laid out
  double lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0};  // bounds of the build positions at the last layout
  float period_[3] = {0, 0, 0};                   // per axis, fp32 (0: free), from the particles' frame
  // The positions a build measures, rounded to fp32 once: only while it runs (12 bytes a grain
  // that the state no longer keeps; the rebuild trigger bounds displacements instead).
  Column<float> bx_, by_, bz_;
  Column<float> br_;  // the radii, contiguous for the cutoff test (the records hold them)
  std::int32_t narrowSpan_ = NeighborList::kNarrowSpan;
  PositionFrame frame_;
};

}  // namespace dem
