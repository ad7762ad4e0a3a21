#pragma once
/// What a wall's distance query answers (wall_kernel.hpp, mesh_surface.hpp).

namespace dem {

/// Signed distance from a point to a shape and the unit normal pointing from the surface
/// towards the point. dist < 0: the point is inside the solid, -dist deep.
struct SurfaceDistance {
  double dist;
  double nx, ny, nz;
};

}  // namespace dem
