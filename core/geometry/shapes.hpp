#pragma once
/// Wall and obstacle shapes: plain data, set up once from a scene (Eigen is fine here,
/// never in kernels). Coordinates: y is up (gravity -y), x across the width, z the depth.
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dem {

/// A plane wall; particles live on the side its normal points to. Unbounded unless
/// halfU/halfV are finite (then a rectangle centred on `point` spanned by u and n x u).
struct Plane {
  Eigen::Vector3d point{0, 0, 0};   // m
  Eigen::Vector3d normal{0, 1, 0};  // unit
  Eigen::Vector3d u{1, 0, 0};       // unit, in the plane (bounded planes only)
  double halfU = std::numeric_limits<double>::infinity();  // m
  double halfV = std::numeric_limits<double>::infinity();  // m
};

/// A convex prism: a counter-clockwise convex polygon in the xy plane extruded along z
/// from z0 to z1 (the lozenge pipes, guide plates; a box is a rectangle prism).
struct Prism {
  std::vector<Eigen::Vector2d> polygon;  // m, counter-clockwise, convex
  double z0 = -std::numeric_limits<double>::infinity();  // m
  double z1 = std::numeric_limits<double>::infinity();   // m
};

/// A solid cylinder from a to b.
struct Cylinder {
  Eigen::Vector3d a{0, 0, 0};  // m, centre of one end cap
  Eigen::Vector3d b{0, 0, 1};  // m, centre of the other
  double radius = 0.01;        // m
};

/// Any wall or obstacle shape.
using Shape = std::variant<Plane, Prism, Cylinder>;

/// Contact coefficients of a wall against particles (paper Table 1: k_nw, k_sw).
struct WallMaterial {
  bool hertzMindlin = false;  // the Hertz-Mindlin law (ContactModel) instead of the linear one
  double youngModulus = 0.0;  // Pa, hertz_mindlin; 0: rigid (the grain's modulus alone)
  double poissonRatio = 0.3;  // hertz_mindlin
  double kn = 3e6;        // N/m
  double ks = 3e6;        // N/m
  double damping = 0.0;   // mu_n, 1/s (Eq. 3 coefficient); ignored when restitution is set
  double restitution = -1.0;  // (0, 1] sets mu_n from the grain mass; < 0: use damping
  double friction = 0.0;  // Coulomb coefficient, dimensionless
  double rollingFriction = 0.0;  // rolling friction mu_r, dimensionless
};

/// A wall or obstacle in the world: its shape at rest, where it has moved, and how fast.
struct Wall {
  std::string name;
  Shape shape;
  WallMaterial material;
  Eigen::Vector3d velocity{0, 0, 0};      // m/s
  Eigen::Vector3d displacement{0, 0, 0};  // m, translation of the shape since t = 0
  bool active = true;                     // false once removed (the opened bottom)
};

}  // namespace dem
