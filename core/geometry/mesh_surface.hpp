#pragma once
/// A mesh part (an STL wall between creases) in kernel form: its triangles as plain doubles and a
/// uniform grid over them, for the exact distance from a grain's centre to the closest face, edge
/// or vertex, signed by the closest feature's pseudonormal (triangle_mesh.hpp).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/geometry/surface_distance.hpp"

namespace dem {

struct Mesh;

/// One triangle: corner a, its edges to b and c, its normal and its features' pseudonormals.
struct MeshTriangle {
  double a[3], ab[3], ac[3];  // m
  double n[3];                // unit, towards the grains
  double en[3][3];            // edges ab, bc, ca: pseudonormals, zero on the open boundary
  double vn[3][3];            // corners a, b, c: pseudonormals, zero on the open boundary
  double lo[3], hi[3];        // m, the triangle's box
};

/// A mesh part's triangles and the grid that finds those near a point.
class MeshSurface {
 public:
  /// The part's faces (m); a part with no face is refused by the caller. `reach` (m): the
  /// largest cutoff the step will ask with (the largest radius plus the skin), which sets the
  /// grid's margin; 0: not known, a margin of about a triangle's size.
  MeshSurface(const Mesh& part, double reach);

  /// Signed distance from point c (m, in the mesh's rest frame) to the part and the normal
  /// from the closest point towards c (away from the surface when c is behind it). Exact
  /// where |dist| < cutoff; where no point of the part lies within cutoff, a lower bound that
  /// is at least cutoff (positive: a point deeper than cutoff behind the surface is not seen).
  /// An infinite cutoff, or one past the grid's margin, tests every triangle.
  SurfaceDistance distance(double cx, double cy, double cz, double cutoff) const;

  /// The part's box, m.
  const double* lo() const { return lo_; }
  const double* hi() const { return hi_; }
  std::size_t triangles() const { return tris_.size(); }
  /// The grid's cells and the triangles they list (each triangle once per cell it is near).
  std::size_t cells() const { return start_.size() - 1; }
  std::size_t entries() const { return entries_.size(); }

 private:
  std::vector<MeshTriangle> tris_;
  double lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0};
  double cell_ = 1.0, inv_ = 1.0;  // m, 1/m: the cells' edge
  double margin_ = 0.0;            // m: a cell lists every triangle within this of it
  std::uint32_t dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> start_;    // cells + 1
  std::vector<std::uint32_t> entries_;  // triangle indices, ascending in each cell
};

}  // namespace dem
