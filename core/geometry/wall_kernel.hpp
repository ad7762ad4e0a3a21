#pragma once
/// Walls flattened for the step loop: plain doubles (no Eigen in kernels) and the exact
/// distance from a sphere centre to each shape's surface (faces, edges and vertices).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "core/contact/coefficients.hpp"
#include "core/geometry/mesh_surface.hpp"
#include "core/geometry/shapes.hpp"
#include "core/geometry/surface_distance.hpp"

namespace dem {

/// Whether shapes extend through z (2D disks ignore the depth of prisms and cylinders' caps).
enum class DepthMode : std::uint8_t { Use, Ignore };

/// One wall in kernel form.
struct WallKernel {
  enum class Kind : std::uint8_t { Plane, Prism, Cylinder, Mesh };
  Kind kind = Kind::Plane;
  bool active = true;
  // Plane: p (point), n (normal), u, v (in-plane axes), hu, hv (half sizes).
  // Cylinder: p (= a), n (unit axis), hu (length), hv (radius).
  double p[3] = {0, 0, 0}, n[3] = {0, 1, 0}, u[3] = {1, 0, 0}, v[3] = {0, 0, 1};
  double hu = 0, hv = 0;
  // Prism: polygon vertices (x, y pairs) and outward edge normals with offsets; z range.
  std::vector<double> vx, vy, enx, eny, eoff;
  double z0 = 0, z1 = 0;
  // Mesh: a part's triangles and their grid, shared by the copies of the kernel.
  std::shared_ptr<const MeshSurface> mesh;
  // Axis-aligned box around the solid at rest (infinite where it is unbounded; for a turning
  // wall around every orientation): what boxGap measures against. In DepthMode::Ignore (2D)
  // prisms and cylinders lose their depth: a prism's xy box still bounds it, a cylinder's only
  // when its axis is z. An inside cylinder's solid reaches out without end: only its end
  // planes bound it, on the axis that its own axis lies along.
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  bool depthFree = false;      // the shape ignores z in DepthMode::Ignore (prisms, cylinders)
  bool boxBounds2D = true;     // then its xy box still bounds it
  bool unbounded = false;      // a plane without rim (infinite half sizes)
  double disp[3] = {0, 0, 0};  // m, current translation
  double vel[3] = {0, 0, 0};   // m/s
  // Cylinder with `inside`: the solid is outside the radius between the end planes (a drum).
  bool inside = false;
  // Turning walls (angular velocity omega != 0): the surface velocity at a contact point x is
  // vel + omega x (x - pivot - disp). `turns` when the shape is not invariant under the turn
  // (everything but a cylinder spinning about its own axis with the pivot on it, or an
  // unbounded plane about its normal): then a distance takes the point into the rest frame
  // (rot^T about the pivot) and turns the normal back, and lo/hi enclose every orientation.
  bool rotating = false;
  bool turns = false;
  double omega[3] = {0, 0, 0};                  // rad/s
  double axis[3] = {0, 0, 1};                   // unit, omega's direction
  double pivot[3] = {0, 0, 0};                  // m, at rest
  double rot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // rest frame to world at the current angle, row-major
  double sweep = 0.0;  // m, the farthest a point of the rest box lies from the turning axis (turns only)
  ContactCoefficients coeff;
};

/// Builds the kernel form of a wall at its displacement and angle; throws dem::Error naming
/// the wall on a bad shape (non-convex or clockwise polygon, zero normal, non-positive radius)
/// or a turn no finite box bounds (an unbounded plane about another axis than its normal, an
/// inside cylinder about another axis than its own).
/// `reach` (m, the largest radius plus the skin; 0 when not known) sizes a mesh's grid.
WallKernel makeWallKernel(const Wall& wall, const ContactCoefficients& coeff, double reach = 0.0);

/// Sets a turning wall's rotation to `angle` (rad) about its axis: the same matrix
/// makeWallKernel builds from Wall::angle (wallRotation).
void setWallAngle(WallKernel& w, double angle);

/// Distance from point c (already shifted by -disp) to a turning wall: c taken into the rest
/// frame about the pivot, the normal turned back.
SurfaceDistance turnedDistance(const WallKernel& w, double cx, double cy, double cz, DepthMode depth, double cutoff);

/// Distance from point c (in the wall's rest frame) to a bounded plane, a prism, a cylinder or a
/// mesh part: the out-of-line part of surfaceDistance.
SurfaceDistance solidDistance(const WallKernel& w, double cx, double cy, double cz, DepthMode depth, double cutoff);

/// Distance from point c to the wall's surface at its current displacement. Where the exact
/// distance is cutoff (> 0) or more, a prism or a mesh may return sooner with a lower bound that
/// is still at least cutoff (the step's wall contacts pass the radius: a grain within the skin of
/// a pipe but not touching it skips the nearest-edge search; a mesh reads the triangles of one
/// cell). A mesh sees a point behind its surface only within the cutoff: deeper, the bound. Inline for unbounded planes (the
/// dryer's side walls: most of a step's wall candidates), where the call cost more than the
/// three products.
inline SurfaceDistance surfaceDistance(const WallKernel& w, double cx, double cy, double cz, DepthMode depth,
                                       double cutoff = std::numeric_limits<double>::infinity()) {
  // Move the point into the wall's rest frame instead of moving the wall.
  cx -= w.disp[0];
  cy -= w.disp[1];
  cz -= w.disp[2];
  // (An unbounded plane never turns: one may only spin about its normal, which leaves it as it is.)
  if (w.kind == WallKernel::Kind::Plane && w.unbounded) {
    double s = (cx - w.p[0]) * w.n[0] + (cy - w.p[1]) * w.n[1] + (cz - w.p[2]) * w.n[2];
    return {s, w.n[0], w.n[1], w.n[2]};
  }
  if (w.turns) return turnedDistance(w, cx, cy, cz, depth, cutoff);
  return solidDistance(w, cx, cy, cz, depth, cutoff);
}

/// The first active wall (in order) whose surface is closer than `within` to point c (a negative
/// distance: c inside the solid), and that distance; wall is walls.size() when there is none.
struct WallWithin {
  std::size_t wall;
  double dist;
};
inline WallWithin firstWallWithin(const std::vector<WallKernel>& walls, double cx, double cy, double cz,
                                  DepthMode depth, double within) {
  for (std::size_t k = 0; k < walls.size(); ++k) {
    if (!walls[k].active) continue;
    const double d = surfaceDistance(walls[k], cx, cy, cz, depth).dist;
    if (d < within) return {k, d};
  }
  return {walls.size(), 0.0};
}

/// The axes (x, y, z in order) on which wall w's box bounds it in `depth` mode, the axes boxGap
/// measures: 3; 2 where 2D ignores a prism's depth or a cylinder's caps (the box spans every z);
/// 0 where the xy box does not bound it either (a cylinder whose axis is not z), so it spans
/// everywhere. WallBins bins a wall on the same axes.
inline int boxAxes(const WallKernel& w, DepthMode depth) {
  if (depth == DepthMode::Ignore && w.depthFree) return w.boxBounds2D ? 2 : 0;
  return 3;
}

/// Distance from point c to the wall's bounding box at its current displacement (0 inside):
/// a lower bound of surfaceDistance for points outside the solid, so walls whose box is
/// further than a reach cannot be within it (the rebuild's cull before the exact distance).
/// 0 for an unbounded plane (its box is infinite) and where boxAxes is 0.
inline double boxGap(const WallKernel& w, double cx, double cy, double cz, DepthMode depth) {
  const double c[3] = {cx - w.disp[0], cy - w.disp[1], cz - w.disp[2]};
  const int axes = boxAxes(w, depth);
  double g2 = 0.0;
  for (int a = 0; a < axes; ++a) {
    double g = std::max({0.0, w.lo[a] - c[a], c[a] - w.hi[a]});
    g2 += g * g;
  }
  return std::sqrt(g2);
}

}  // namespace dem
