#include "render/wall_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>

namespace dem::render {

namespace {

struct Colour3 {
  float r, g, b;
};
constexpr Colour3 kObstacle{0.42f, 0.44f, 0.48f};  // pipes, plates, cylinders
constexpr Colour3 kPlane{0.90f, 0.91f, 0.93f};     // chamber walls: light, so dark grains stand out

// Emits a triangle wound counter-clockwise about its outward normal n, so the renderer can
// cull back faces (half the wall fragments: the far cap of every slab and prism).
void tri(std::vector<WallVertex>& out, const Eigen::Vector3d& a, const Eigen::Vector3d& b0,
         const Eigen::Vector3d& c0, const Eigen::Vector3d& n, Colour3 col) {
  const bool flip = (b0 - a).cross(c0 - a).dot(n) < 0;
  const Eigen::Vector3d& b = flip ? c0 : b0;
  const Eigen::Vector3d& c = flip ? b0 : c0;
  for (const Eigen::Vector3d* p : {&a, &b, &c})
    out.push_back({static_cast<float>(p->x()), static_cast<float>(p->y()), static_cast<float>(p->z()),
                   static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z()),
                   col.r, col.g, col.b});
}

// A convex polygon extruded from `cap0` to `cap0 + offset`: both caps and the sides.
void extrude(std::vector<WallVertex>& out, const std::vector<Eigen::Vector3d>& cap0,
             const Eigen::Vector3d& offset, Colour3 col) {
  const std::size_t n = cap0.size();
  if (n < 3) return;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : cap0) centre += p;
  centre /= static_cast<double>(n);
  Eigen::Vector3d axis = offset.normalized();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& a = cap0[i];
    const Eigen::Vector3d& b = cap0[(i + 1) % n];
    tri(out, centre, a, b, -axis, col);
    tri(out, centre + offset, a + offset, b + offset, axis, col);
    Eigen::Vector3d side = (b - a).cross(axis);
    if (side.squaredNorm() > 0) side.normalize();
    if (side.dot(a - centre) < 0) side = -side;
    tri(out, a, b, b + offset, side, col);
    tri(out, a, b + offset, a + offset, side, col);
  }
}

}  // namespace

std::vector<Eigen::Vector3d> clipToBox(std::vector<Eigen::Vector3d> poly, const Eigen::AlignedBox3d& box) {
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      if (poly.empty()) return poly;
      const double limit = side ? box.max()[axis] : box.min()[axis];
      auto inside = [&](const Eigen::Vector3d& p) { return side ? p[axis] <= limit : p[axis] >= limit; };
      std::vector<Eigen::Vector3d> next;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector3d& a = poly[i];
        const Eigen::Vector3d& b = poly[(i + 1) % poly.size()];
        bool ia = inside(a), ib = inside(b);
        if (ia) next.push_back(a);
        if (ia != ib) next.push_back(a + (b - a) * ((limit - a[axis]) / (b[axis] - a[axis])));
      }
      poly = std::move(next);
    }
  return poly;
}

void appendWallMeshes(const std::vector<const Wall*>& walls, const Eigen::AlignedBox3d& bounds,
                      const Eigen::Vector3d& origin, const Eigen::Vector3d& eye, bool ortho,
                      double thickness, std::vector<WallVertex>& out) {
  const double grow = 0.02 * bounds.sizes().norm();
  const Eigen::AlignedBox3d wide(bounds.min() - Eigen::Vector3d::Constant(grow),
                                 bounds.max() + Eigen::Vector3d::Constant(grow));
  const double huge = 10 * (bounds.sizes().norm() + 1.0);
  for (const Wall* wall : walls) {
    const Eigen::Vector3d shift = wall->displacement - origin;
    std::visit(
        [&](const auto& shape) {
          using T = std::decay_t<decltype(shape)>;
          if constexpr (std::is_same_v<T, Plane>) {
            Eigen::Vector3d n = shape.normal.normalized();
            Eigen::Vector3d p = shape.point + wall->displacement;
            // Seen from its outer side, a plane would cover what it holds.
            Eigen::Vector3d toEye = ortho ? eye.normalized() : Eigen::Vector3d(eye + origin - p);
            if (n.dot(toEye) < -1e-9 * (ortho ? 1.0 : toEye.norm())) return;
            Eigen::Vector3d u = shape.u - n * n.dot(shape.u);
            if (u.squaredNorm() < 1e-12) u = n.unitOrthogonal();
            u.normalize();
            Eigen::Vector3d v = n.cross(u);
            double hu = std::isfinite(shape.halfU) ? shape.halfU : huge;
            double hv = std::isfinite(shape.halfV) ? shape.halfV : huge;
            std::vector<Eigen::Vector3d> quad = {p - u * hu - v * hv, p + u * hu - v * hv,
                                                 p + u * hu + v * hv, p - u * hu + v * hv};
            if (!std::isfinite(shape.halfU) || !std::isfinite(shape.halfV)) quad = clipToBox(quad, wide);
            for (auto& q : quad) q -= origin;
            extrude(out, quad, -n * thickness, kPlane);
          } else if constexpr (std::is_same_v<T, Prism>) {
            double z0 = std::isfinite(shape.z0) ? shape.z0 + wall->displacement.z() : bounds.min().z();
            double z1 = std::isfinite(shape.z1) ? shape.z1 + wall->displacement.z() : bounds.max().z();
            std::vector<Eigen::Vector3d> cap;
            for (const Eigen::Vector2d& q : shape.polygon)
              cap.push_back(Eigen::Vector3d(q.x() + shift.x(), q.y() + shift.y(), z0 - origin.z()));
            extrude(out, cap, Eigen::Vector3d(0, 0, z1 - z0), kObstacle);
          } else if constexpr (std::is_same_v<T, Cylinder>) {
            Eigen::Vector3d a = shape.a + shift, b = shape.b + shift;
            Eigen::Vector3d axis = b - a;
            if (axis.squaredNorm() == 0) return;
            Eigen::Vector3d e1 = axis.normalized().unitOrthogonal();
            Eigen::Vector3d e2 = axis.normalized().cross(e1);
            constexpr int kSegments = 32;
            std::vector<Eigen::Vector3d> cap;
            for (int k = 0; k < kSegments; ++k) {
              double t = 2 * std::numbers::pi * k / kSegments;
              cap.push_back(a + shape.radius * (std::cos(t) * e1 + std::sin(t) * e2));
            }
            extrude(out, cap, axis, kObstacle);
          }
        },
        wall->shape);
  }
}

}  // namespace dem::render
