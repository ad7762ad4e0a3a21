#pragma once
/// Triangle meshes of walls and obstacles for drawing (positions relative to an origin).
#include <vector>

#include <Eigen/Geometry>

#include "core/geometry/shapes.hpp"

namespace dem::render {

/// One vertex: position relative to the camera origin (m), normal, colour.
struct WallVertex {
  float x, y, z;
  float nx, ny, nz;
  float r, g, b;
};

/// Appends the triangles of every active wall. Infinite planes and prisms are clipped to
/// `bounds` (grown by 2 % of its diagonal for planes so walls on the box faces survive). Planes
/// get `thickness` (m) behind their surface so edge-on walls show as lines; a plane whose outer
/// side faces the camera (`eye`, relative; `ortho` = direction) is skipped, since it would hide
/// the particles it holds.
void appendWallMeshes(const std::vector<const Wall*>& walls, const Eigen::AlignedBox3d& bounds,
                      const Eigen::Vector3d& origin, const Eigen::Vector3d& eye, bool ortho, double thickness,
                      std::vector<WallVertex>& out);

/// Clips a convex planar polygon to a box (Sutherland-Hodgman over the six faces).
std::vector<Eigen::Vector3d> clipToBox(std::vector<Eigen::Vector3d> polygon, const Eigen::AlignedBox3d& box);

}  // namespace dem::render
