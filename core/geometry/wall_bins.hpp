#pragma once
/// The walls a grain may be within reach of, by where it is: a coarse uniform grid of bins over
/// the grains' build positions, each listing (ascending) the walls whose box, widened by the
/// largest reach, meets the bin, plus every wall no finite box bounds (planes), which any grain
/// may touch. The rebuild's wall-candidate search tests a grain against its bin's list only
/// instead of every wall; the list holds every wall the box cull could keep, so the candidates
/// and their order do not change.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry/wall_kernel.hpp"

namespace dem {

/// Walls per bin of a coarse grid (see the file comment).
class WallBins {
 public:
  /// Bins the active walls for points in [lo, hi] (m): cubic bins of at least minBin (m), grown
  /// until there are at most maxBins. Wall w's box is taken shifted by shift[3 * w + a] (where
  /// the rebuild measures it from) and widened by reach (m), the largest radius plus the skin.
  /// [lo, hi] sets the grid only: a point outside it falls into the nearest bin, which still
  /// lists its walls.
  void build(const std::vector<WallKernel>& walls, const double* shift, const double lo[3], const double hi[3],
             double reach, double minBin, std::size_t maxBins, DepthMode depth);
  /// The bin of point (x, y, z), m.
  std::uint32_t binOf(double x, double y, double z) const {
    return static_cast<std::uint32_t>((cell(z, 2) * dims_[1] + cell(y, 1)) * dims_[0] + cell(x, 0));
  }
  /// The walls to test for a point in bin b, ascending by wall index.
  std::span<const std::uint16_t> walls(std::uint32_t b) const {
    return {entries_.data() + start_[b], entries_.data() + start_[b + 1]};
  }
  /// Whether wall w's box bounds nothing on the axes boxGap measures (boxAxes; planes): its
  /// gap is 0 wherever a point is, so the search skips the cull (exactly what the cull would
  /// keep). Kept for speed: on the softened dryer (kn / 1000, 4500 grains, 2149 builds; taskset
  /// -c 1, 8 alternating runs) the wall search took 0.125-0.133 ms a build with the skip and
  /// 0.140-0.146 ms calling boxGap for the planes too.
  bool boxless(std::size_t w) const { return boxless_[w] != 0; }
  /// Number of bins of the last build.
  std::size_t bins() const { return start_.empty() ? 0 : start_.size() - 2; }

 private:
  // Monotone in v (what makes a wall's covered range hold every point near it), clamped to the
  // grid; NaN goes to bin 0.
  std::uint32_t cell(double v, int a) const {
    double t = (v - origin_[a]) * inv_;
    t = t > 0.0 ? t : 0.0;
    t = t < maxCell_[a] ? t : maxCell_[a];
    return static_cast<std::uint32_t>(t);
  }

  double origin_[3] = {0, 0, 0};
  double inv_ = 1.0;               // 1 / bin edge, 1/m
  double maxCell_[3] = {0, 0, 0};  // dims - 1 per axis
  std::uint32_t dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> start_;  // bins + 2: the walls of bin b are entries_[start_[b], start_[b + 1])
  std::vector<std::uint16_t> entries_;
  std::vector<std::uint8_t> boxless_;  // per wall
  std::vector<std::uint32_t> range_;   // per wall: first and last bin per axis while binning
};

}  // namespace dem
