#pragma once
/// Walls flattened for the step loop: plain doubles (no Eigen in kernels) and the exact
/// distance from a sphere centre to each shape's surface (faces, edges and vertices).
#include <cstdint>
#include <vector>

#include "core/contact/hooke_law.hpp"
#include "core/geometry/shapes.hpp"

namespace dem {

/// Signed distance from a point to a shape and the unit normal pointing from the surface
/// towards the point. dist < 0: the point is inside the solid, -dist deep.
struct SurfaceDistance {
  double dist;
  double nx, ny, nz;
};

/// Whether shapes extend through z (2D disks ignore the depth of prisms and cylinders' caps).
enum class DepthMode : std::uint8_t { Use, Ignore };

/// One wall in kernel form.
struct WallKernel {
  enum class Kind : std::uint8_t { Plane, Prism, Cylinder };
  Kind kind = Kind::Plane;
  bool active = true;
  // Plane: p (point), n (normal), u, v (in-plane axes), hu, hv (half sizes).
  // Cylinder: p (= a), n (unit axis), hu (length), hv (radius).
  double p[3] = {0, 0, 0}, n[3] = {0, 1, 0}, u[3] = {1, 0, 0}, v[3] = {0, 0, 1};
  double hu = 0, hv = 0;
  // Prism: polygon vertices (x, y pairs) and outward edge normals with offsets; z range.
  std::vector<double> vx, vy, enx, eny, eoff;
  double z0 = 0, z1 = 0;
  double disp[3] = {0, 0, 0};   // m, current translation
  double vel[3] = {0, 0, 0};    // m/s
  ContactCoefficients coeff;
};

/// Builds the kernel form of a wall; throws dem::Error naming the wall on a bad shape
/// (non-convex or clockwise polygon, zero normal, non-positive radius).
WallKernel makeWallKernel(const Wall& wall, const ContactCoefficients& coeff);

/// Distance from point c to the wall's surface at its current displacement.
SurfaceDistance surfaceDistance(const WallKernel& w, double cx, double cy, double cz, DepthMode depth);

}  // namespace dem
