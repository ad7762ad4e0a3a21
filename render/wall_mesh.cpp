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
void tri(std::vector<WallVertex>& out, const Eigen::Vector3d& a, const Eigen::Vector3d& b0, const Eigen::Vector3d& c0,
         const Eigen::Vector3d& n, Colour3 col) {
  const bool flip = (b0 - a).cross(c0 - a).dot(n) < 0;
  const Eigen::Vector3d& b = flip ? c0 : b0;
  const Eigen::Vector3d& c = flip ? b0 : c0;
  for (const Eigen::Vector3d* p : {&a, &b, &c})
    out.push_back({static_cast<float>(p->x()), static_cast<float>(p->y()), static_cast<float>(p->z()),
                   static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z()), col.r, col.g,
                   col.b});
}

// A convex polygon extruded from `cap0` to `cap0 + offset`: both caps and the sides.
void extrude(std::vector<WallVertex>& out, const std::vector<Eigen::Vector3d>& cap0, const Eigen::Vector3d& offset,
             Colour3 col) {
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

// A hollow cylinder's shell from a to b: a tube of inner radius r and wall t, with its two
// annular ends (so a drum seen along its axis shows as a ring around the grains it holds).
void tube(std::vector<WallVertex>& out, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, double t,
          Colour3 col) {
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  constexpr int kSegments = 64;
  auto dir = [&](int k) {
    const double th = 2 * std::numbers::pi * k / kSegments;
    return Eigen::Vector3d(std::cos(th) * e1 + std::sin(th) * e2);
  };
  for (int k = 0; k < kSegments; ++k) {
    const Eigen::Vector3d d0 = dir(k), d1 = dir(k + 1), mid = (d0 + d1).normalized();
    const Eigen::Vector3d i0 = a + r * d0, i1 = a + r * d1, o0 = a + (r + t) * d0, o1 = a + (r + t) * d1;
    const Eigen::Vector3d len = b - a;
    tri(out, i0, i1, i1 + len, -mid, col);  // the inner face looks at the axis
    tri(out, i0, i1 + len, i0 + len, -mid, col);
    tri(out, o0, o1, o1 + len, mid, col);
    tri(out, o0, o1 + len, o0 + len, mid, col);
    tri(out, i0, o0, o1, -axis, col);  // the end rings
    tri(out, i0, o1, i1, -axis, col);
    tri(out, i0 + len, o0 + len, o1 + len, axis, col);
    tri(out, i0 + len, o1 + len, i1 + len, axis, col);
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
                      const Eigen::Vector3d& origin, const Eigen::Vector3d& eye, bool ortho, double thickness,
                      std::vector<WallVertex>& out) {
  const double grow = 0.02 * bounds.sizes().norm();
  const Eigen::AlignedBox3d wide(bounds.min() - Eigen::Vector3d::Constant(grow),
                                 bounds.max() + Eigen::Vector3d::Constant(grow));
  const double huge = 10 * (bounds.sizes().norm() + 1.0);
  for (const Wall* wall : walls) {
    const Eigen::Vector3d shift = wall->displacement - origin;
    // A turned wall is drawn at its current angle: a rest-frame point x at
    // pivot + displacement + R (x - pivot), directions turned by R. Walls at angle 0 keep the
    // plain translation (the same vertices as before walls could turn).
    const bool turned = wall->angle != 0.0 && wall->angularVelocity.squaredNorm() > 0.0;
    const Eigen::Matrix3d rot = turned ? wallRotation(*wall) : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d pivot = turned ? wallPivot(*wall) : Eigen::Vector3d::Zero();
    auto place = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d {
      return turned ? Eigen::Vector3d(pivot + wall->displacement + rot * (x - pivot))
                    : Eigen::Vector3d(x + wall->displacement);
    };
    auto turn = [&](const Eigen::Vector3d& v) -> Eigen::Vector3d { return turned ? Eigen::Vector3d(rot * v) : v; };
    std::visit(
        [&](const auto& shape) {
          using T = std::decay_t<decltype(shape)>;
          if constexpr (std::is_same_v<T, Plane>) {
            Eigen::Vector3d n = turn(shape.normal).normalized();
            Eigen::Vector3d p = place(shape.point);
            // Seen from its outer side, a plane would cover what it holds.
            Eigen::Vector3d toEye = ortho ? eye.normalized() : Eigen::Vector3d(eye + origin - p);
            if (n.dot(toEye) < -1e-9 * (ortho ? 1.0 : toEye.norm())) return;
            const Eigen::Vector3d su = turn(shape.u);
            Eigen::Vector3d u = su - n * n.dot(su);
            if (u.squaredNorm() < 1e-12) u = n.unitOrthogonal();
            u.normalize();
            Eigen::Vector3d v = n.cross(u);
            double hu = std::isfinite(shape.halfU) ? shape.halfU : huge;
            double hv = std::isfinite(shape.halfV) ? shape.halfV : huge;
            std::vector<Eigen::Vector3d> quad = {p - u * hu - v * hv, p + u * hu - v * hv, p + u * hu + v * hv,
                                                 p - u * hu + v * hv};
            if (!std::isfinite(shape.halfU) || !std::isfinite(shape.halfV)) quad = clipToBox(quad, wide);
            for (auto& q : quad) q -= origin;
            extrude(out, quad, -n * thickness, kPlane);
          } else if constexpr (std::is_same_v<T, Prism>) {
            double z0 = std::isfinite(shape.z0) ? shape.z0 + wall->displacement.z() : bounds.min().z();
            double z1 = std::isfinite(shape.z1) ? shape.z1 + wall->displacement.z() : bounds.max().z();
            std::vector<Eigen::Vector3d> cap;
            if (turned) {
              // An unbounded depth turns about z only (WallKernel refuses the rest): its z range stays.
              const double rz0 = z0 - wall->displacement.z();
              for (const Eigen::Vector2d& q : shape.polygon)
                cap.push_back(place(Eigen::Vector3d(q.x(), q.y(), rz0)) - origin);
              extrude(out, cap, turn(Eigen::Vector3d(0, 0, z1 - z0)), kObstacle);
              return;
            }
            for (const Eigen::Vector2d& q : shape.polygon)
              cap.push_back(Eigen::Vector3d(q.x() + shift.x(), q.y() + shift.y(), z0 - origin.z()));
            extrude(out, cap, Eigen::Vector3d(0, 0, z1 - z0), kObstacle);
          } else if constexpr (std::is_same_v<T, Cylinder>) {
            Eigen::Vector3d a = turned ? Eigen::Vector3d(place(shape.a) - origin) : Eigen::Vector3d(shape.a + shift);
            Eigen::Vector3d b = turned ? Eigen::Vector3d(place(shape.b) - origin) : Eigen::Vector3d(shape.b + shift);
            Eigen::Vector3d axis = b - a;
            if (axis.squaredNorm() == 0) return;
            if (shape.inside) {
              // A shell of at least the planes' thickness, and 3 % of the radius so a drum shows.
              tube(out, a, b, shape.radius, std::max(thickness, 0.03 * shape.radius), kObstacle);
              return;
            }
            Eigen::Vector3d e1 = axis.normalized().unitOrthogonal();
            Eigen::Vector3d e2 = axis.normalized().cross(e1);
            constexpr int kSegments = 32;
            std::vector<Eigen::Vector3d> cap;
            for (int k = 0; k < kSegments; ++k) {
              double t = 2 * std::numbers::pi * k / kSegments;
              cap.push_back(a + shape.radius * (std::cos(t) * e1 + std::sin(t) * e2));
            }
            extrude(out, cap, axis, kObstacle);
          } else if constexpr (std::is_same_v<T, Mesh>) {
            // The faces as they are, wound towards the grains (so a container's near side is
            // culled and its far side shows behind what it holds).
            const TriangleMesh& m = *shape.mesh;
            for (std::uint32_t f : shape.faces) {
              const auto& v = m.faces[f];
              tri(out, place(m.vertices[v[0]]) - origin, place(m.vertices[v[1]]) - origin,
                  place(m.vertices[v[2]]) - origin, turn(m.faceNormal[f]), kObstacle);
            }
          }
        },
        wall->shape);
  }
}

}  // namespace dem::render
