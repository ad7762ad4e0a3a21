#pragma once
/// Wall and obstacle shapes: plain data, set up once from a scene (Eigen is fine here,
/// never in kernels). Coordinates: y is up (gravity -y), x across the width, z the depth.
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/geometry/triangle_mesh.hpp"

namespace dem {

/// A plane wall; particles live on the side its normal points to. Unbounded unless
/// halfU/halfV are finite (then a rectangle centred on `point` spanned by u and n x u).
struct Plane {
  Eigen::Vector3d point{0, 0, 0};                          // m
  Eigen::Vector3d normal{0, 1, 0};                         // unit
  Eigen::Vector3d u{1, 0, 0};                              // unit, in the plane (bounded planes only)
  double halfU = std::numeric_limits<double>::infinity();  // m
  double halfV = std::numeric_limits<double>::infinity();  // m
};

/// A convex prism: a counter-clockwise convex polygon in the xy plane extruded along z
/// from z0 to z1 (the lozenge pipes, guide plates; a box is a rectangle prism).
struct Prism {
  std::vector<Eigen::Vector2d> polygon;                  // m, counter-clockwise, convex
  double z0 = -std::numeric_limits<double>::infinity();  // m
  double z1 = std::numeric_limits<double>::infinity();   // m
};

/// A solid cylinder from a to b, or with `inside` a hollow one: the solid is everything
/// outside the radius between the two end planes through a and b (a drum's shell, open at
/// both ends: grains live inside, the drum's ends are separate walls).
struct Cylinder {
  Eigen::Vector3d a{0, 0, 0};  // m, centre of one end cap
  Eigen::Vector3d b{0, 0, 1};  // m, centre of the other
  double radius = 0.01;        // m
  bool inside = false;         // hollow: grains inside, the shell around them
};

/// A part of a triangle mesh (an STL wall): the faces of `mesh` it holds, one part between
/// creases (meshParts). The mesh is shared by its parts and never changes once read.
struct Mesh {
  std::shared_ptr<const TriangleMesh> mesh;
  std::vector<std::uint32_t> faces;  // ascending indices into mesh->faces
};

/// Any wall or obstacle shape.
using Shape = std::variant<Plane, Prism, Cylinder, Mesh>;

/// Contact coefficients of a wall against particles (paper Table 1: k_nw, k_sw).
struct WallMaterial {
  bool hertzMindlin = false;     // the Hertz-Mindlin law (ContactModel) instead of the linear one
  double youngModulus = 0.0;     // Pa, hertz_mindlin; 0: rigid (the grain's modulus alone)
  double poissonRatio = 0.3;     // hertz_mindlin
  double kn = 3e6;               // N/m
  double ks = 3e6;               // N/m
  double damping = 0.0;          // mu_n, 1/s (Eq. 3 coefficient); ignored when restitution is set
  double restitution = -1.0;     // (0, 1] sets mu_n from the grain mass; < 0: use damping
  double friction = 0.0;         // Coulomb coefficient, dimensionless
  double rollingFriction = 0.0;  // rolling friction mu_r, dimensionless
};

/// A wall or obstacle in the world: its shape at rest, where it has moved and turned, and how
/// fast. A point x of the shape at rest is at pivot + displacement + R (x - pivot) now, R the
/// turn by `angle` about angularVelocity's direction.
struct Wall {
  std::string name;
  Shape shape;
  WallMaterial material;
  Eigen::Vector3d velocity{0, 0, 0};         // m/s
  Eigen::Vector3d displacement{0, 0, 0};     // m, translation of the shape since t = 0
  Eigen::Vector3d angularVelocity{0, 0, 0};  // rad/s, about the pivot (which moves with the displacement)
  std::optional<Eigen::Vector3d> pivot;      // m, at rest; unset: wallPivot's default for the shape
  double angle = 0.0;                        // rad, turned since t = 0: |angularVelocity| t (from the step count)
  bool active = true;                        // false once removed (the opened bottom)
};

/// The point wall w turns about, at rest: its pivot if given, else a cylinder's axis midpoint,
/// a prism polygon's centroid at mid-depth (z = 0 when the depth is unbounded), a plane's point,
/// the centre of a mesh's box (its whole mesh's, so that every part turns about one point).
inline Eigen::Vector3d wallPivot(const Wall& w) {
  if (w.pivot) return *w.pivot;
  if (const auto* cy = std::get_if<Cylinder>(&w.shape)) return 0.5 * (cy->a + cy->b);
  if (const auto* pl = std::get_if<Plane>(&w.shape)) return pl->point;
  if (const auto* me = std::get_if<Mesh>(&w.shape)) {
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3d& v : me->mesh->vertices) box.extend(v);
    return box.isEmpty() ? Eigen::Vector3d(Eigen::Vector3d::Zero()) : Eigen::Vector3d(box.center());
  }
  const Prism& pr = std::get<Prism>(w.shape);
  double area = 0.0, cx = 0.0, cy = 0.0;
  const std::size_t m = pr.polygon.size();
  for (std::size_t k = 0; k < m; ++k) {
    const Eigen::Vector2d& a = pr.polygon[k];
    const Eigen::Vector2d& b = pr.polygon[(k + 1) % m];
    const double cross = a.x() * b.y() - b.x() * a.y();
    area += cross;
    cx += (a.x() + b.x()) * cross;
    cy += (a.y() + b.y()) * cross;
  }
  const double z = std::isfinite(pr.z0) && std::isfinite(pr.z1) ? 0.5 * (pr.z0 + pr.z1) : 0.0;
  if (area == 0.0) return {m ? pr.polygon[0].x() : 0.0, m ? pr.polygon[0].y() : 0.0, z};  // degenerate: refused later
  return {cx / (3.0 * area), cy / (3.0 * area), z};
}

/// Grows box (the scene's extent so far: emitters, earlier walls) to hold wall w at rest: a
/// prism's polygon over its z range (an unbounded depth takes the box's own), a cylinder's ends
/// (a drum's whole shell), a plane's point, a mesh part's vertices (World::bounds, the camera's
/// frame).
void extendBounds(const Wall& w, Eigen::AlignedBox3d& box);

/// Wall w's turn now (rest frame to world): `angle` about angularVelocity's direction; the
/// identity for a wall that does not turn.
inline Eigen::Matrix3d wallRotation(const Wall& w) {
  const double rate = w.angularVelocity.norm();
  if (!(rate > 0.0)) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(w.angle, w.angularVelocity / rate).toRotationMatrix();
}

}  // namespace dem
