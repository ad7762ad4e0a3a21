#include "core/geometry/wall_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "core/error.hpp"

namespace dem {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void set3(double* d, const Eigen::Vector3d& s) {
  d[0] = s.x();
  d[1] = s.y();
  d[2] = s.z();
}

SurfaceDistance fromVector(double dx, double dy, double dz) {
  double d = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (d <= 0.0) return {0.0, 0.0, 1.0, 0.0};
  return {d, dx / d, dy / d, dz / d};
}

SurfaceDistance planeDistance(const WallKernel& w, double cx, double cy, double cz) {
  double rx = cx - w.p[0], ry = cy - w.p[1], rz = cz - w.p[2];
  double s = rx * w.n[0] + ry * w.n[1] + rz * w.n[2];
  double a = rx * w.u[0] + ry * w.u[1] + rz * w.u[2];
  double b = rx * w.v[0] + ry * w.v[1] + rz * w.v[2];
  if (std::abs(a) <= w.hu && std::abs(b) <= w.hv) return {s, w.n[0], w.n[1], w.n[2]};
  // Outside the rectangle: the closest point lies on its rim (edge or corner).
  double ca = std::clamp(a, -w.hu, w.hu), cb = std::clamp(b, -w.hv, w.hv);
  double qx = w.p[0] + ca * w.u[0] + cb * w.v[0];
  double qy = w.p[1] + ca * w.u[1] + cb * w.v[1];
  double qz = w.p[2] + ca * w.u[2] + cb * w.v[2];
  return fromVector(cx - qx, cy - qy, cz - qz);
}

// A prism is polygon x interval, so its closest point is the pair of closest points.
SurfaceDistance prismDistance(const WallKernel& w, double cx, double cy, double cz, DepthMode depth, double cutoff) {
  std::size_t m = w.vx.size();
  double worst = -std::numeric_limits<double>::infinity();
  std::size_t worstEdge = 0;
  for (std::size_t e = 0; e < m; ++e) {
    double s = w.enx[e] * cx + w.eny[e] * cy - w.eoff[e];
    if (s > worst) {
      worst = s;
      worstEdge = e;
    }
  }
  // The distance is at least the largest edge-line distance (the polygon lies inside every
  // edge's half-plane): at or beyond the cutoff, that bound is the answer. (A step's contact is
  // off either way: float(worst) >= r_i. Bit-identical to the exact path unless the exact
  // distance's rounding, ~|x| * 1e-16, reaches half a float ulp of r, i.e. |x| ~ 1e8 r.)
  if (worst > 0.0 && worst >= cutoff) return {worst, w.enx[worstEdge], w.eny[worstEdge], 0.0};
  bool useZ = depth == DepthMode::Use;
  double qz = useZ ? std::clamp(cz, w.z0, w.z1) : cz;
  if (worst <= 0.0 && qz == cz) {
    // Inside the solid: leave through the nearest face (an edge face or a z cap).
    double depthXY = -worst;
    double best = depthXY;
    SurfaceDistance out{-depthXY, w.enx[worstEdge], w.eny[worstEdge], 0.0};
    if (useZ) {
      if (cz - w.z0 < best) {
        best = cz - w.z0;
        out = {-best, 0.0, 0.0, -1.0};
      }
      if (w.z1 - cz < best) {
        best = w.z1 - cz;
        out = {-best, 0.0, 0.0, 1.0};
      }
    }
    return out;
  }
  double qx = cx, qy = cy;
  if (worst > 0.0) {
    // Outside the polygon: nearest point on its boundary (an edge or a vertex).
    double bestD2 = std::numeric_limits<double>::infinity();
    for (std::size_t e = 0; e < m; ++e) {
      std::size_t f = e + 1 == m ? 0 : e + 1;
      double ex = w.vx[f] - w.vx[e], ey = w.vy[f] - w.vy[e];
      double t = ((cx - w.vx[e]) * ex + (cy - w.vy[e]) * ey) / (ex * ex + ey * ey);
      t = std::clamp(t, 0.0, 1.0);
      double px = w.vx[e] + t * ex, py = w.vy[e] + t * ey;
      double d2 = (cx - px) * (cx - px) + (cy - py) * (cy - py);
      if (d2 < bestD2) {
        bestD2 = d2;
        qx = px;
        qy = py;
      }
    }
  }
  return fromVector(cx - qx, cy - qy, cz - qz);
}

SurfaceDistance cylinderDistance(const WallKernel& w, double cx, double cy, double cz, DepthMode depth) {
  double rx = cx - w.p[0], ry = cy - w.p[1], rz = cz - w.p[2];
  double h = rx * w.n[0] + ry * w.n[1] + rz * w.n[2];
  double ax = rx - h * w.n[0], ay = ry - h * w.n[1], az = rz - h * w.n[2];
  double rho = std::sqrt(ax * ax + ay * ay + az * az);
  double len = w.hu, rad = w.hv;
  bool capsMatter = depth == DepthMode::Use;
  double ux = 0, uy = 0, uz = 0;  // unit radial direction
  if (rho > 0.0) {
    ux = ax / rho;
    uy = ay / rho;
    uz = az / rho;
  } else {
    ux = w.u[0];
    uy = w.u[1];
    uz = w.u[2];
  }
  if (w.inside) {
    // Between the end planes (every h in 2D) the shell is rad - rho away, towards the axis;
    // beyond an end the nearest solid point is on the shell's end face (rho >= rad: straight
    // along the axis) or its rim.
    if (!capsMatter || (h >= 0.0 && h <= len)) return {rad - rho, -ux, -uy, -uz};
    double hq = std::clamp(h, 0.0, len);
    double rq = std::max(rho, rad);
    return fromVector(cx - (w.p[0] + hq * w.n[0] + rq * ux), cy - (w.p[1] + hq * w.n[1] + rq * uy),
                      cz - (w.p[2] + hq * w.n[2] + rq * uz));
  }
  bool insideAxial = !capsMatter || (h > 0.0 && h < len);
  if (rho < rad && insideAxial) {
    double best = rad - rho;
    SurfaceDistance out{-best, ux, uy, uz};
    if (capsMatter) {
      if (h < best) {
        best = h;
        out = {-best, -w.n[0], -w.n[1], -w.n[2]};
      }
      if (len - h < best) {
        best = len - h;
        out = {-best, w.n[0], w.n[1], w.n[2]};
      }
    }
    return out;
  }
  double hq = capsMatter ? std::clamp(h, 0.0, len) : h;
  double rq = std::min(rho, rad);
  double qx = w.p[0] + hq * w.n[0] + rq * ux;
  double qy = w.p[1] + hq * w.n[1] + rq * uy;
  double qz = w.p[2] + hq * w.n[2] + rq * uz;
  return fromVector(cx - qx, cy - qy, cz - qz);
}

// The turn of a wall with an angular velocity: whether its shape is invariant under it, the
// sweep (for the rebuild trigger) and a box around every orientation.
void setTurn(WallKernel& w, const Wall& wall) {
  const Eigen::Vector3d omega = wall.angularVelocity;
  const double rate = omega.norm();
  if (!(rate > 0.0)) return;
  const Eigen::Vector3d axis = omega / rate, pivot = wallPivot(wall);
  w.rotating = true;
  set3(w.omega, omega);
  set3(w.axis, axis);
  set3(w.pivot, pivot);
  setWallAngle(w, wall.angle);
  const Eigen::Vector3d n(w.n[0], w.n[1], w.n[2]);
  const bool alongNormal = axis.cross(n).norm() <= 1e-12;
  const std::string what =
      fmt::format("wall '{}': angular_velocity = [{}, {}, {}] rad/s", wall.name, omega.x(), omega.y(), omega.z());
  if (w.kind == WallKernel::Kind::Plane && w.unbounded) {
    // Spinning about its normal leaves an unbounded plane where it is (a turntable); about any
    // other axis its far parts would sweep without bound.
    if (!alongNormal)
      throw Error(
          fmt::format("{} turns an unbounded plane about an axis other than its normal [{}, {}, {}]: "
                      "give it half_size",
                      what, n.x(), n.y(), n.z()));
    return;
  }
  if (w.kind == WallKernel::Kind::Cylinder) {
    const Eigen::Vector3d a(w.p[0], w.p[1], w.p[2]), off = pivot - a;
    const bool onAxis = (off - off.dot(n) * n).norm() <= 1e-12 * (1.0 + a.norm() + w.hu + w.hv);
    if (alongNormal && onAxis) return;  // spins about its own axis: the same shape at every angle
    if (w.inside)
      throw Error(
          fmt::format("{}: an inside cylinder may only spin about its own axis (angular_velocity along b - a, "
                      "pivot on the axis)",
                      what));
  }
  // The rest box's corners bound the shape; the farthest from the axis sets the sweep, the
  // farthest from the pivot the box of every orientation. A prism of unbounded depth may turn
  // about z (its z extent does not change).
  const bool zAxis = axis.x() == 0.0 && axis.y() == 0.0;
  double sweep = 0.0, reach = 0.0;
  Eigen::Vector3d lo(w.lo[0], w.lo[1], w.lo[2]), hi(w.hi[0], w.hi[1], w.hi[2]);
  if (w.kind == WallKernel::Kind::Plane) {
    // A rectangle: its four corners (planes keep an infinite box; they are never culled).
    lo = hi = Eigen::Vector3d(w.p[0], w.p[1], w.p[2]);
    for (double su : {-1.0, 1.0})
      for (double sv : {-1.0, 1.0})
        for (int a = 0; a < 3; ++a) {
          const double c = w.p[a] + su * w.hu * w.u[a] + sv * w.hv * w.v[a];
          lo[a] = std::min(lo[a], c);
          hi[a] = std::max(hi[a], c);
        }
  }
  const bool depthless = !std::isfinite(lo.z()) || !std::isfinite(hi.z());
  if (!std::isfinite(lo.x()) || !std::isfinite(hi.x()) || !std::isfinite(lo.y()) || !std::isfinite(hi.y()) ||
      (depthless && !zAxis))
    throw Error(
        fmt::format("{} turns a shape no finite box bounds (only an unbounded plane about its normal and a prism "
                    "of unbounded depth about z may turn so)",
                    what));
  for (int k = 0; k < 8; ++k) {
    Eigen::Vector3d c((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
    if (depthless) c.z() = pivot.z();
    const Eigen::Vector3d d = c - pivot;
    sweep = std::max(sweep, (d - d.dot(axis) * axis).norm());
    reach = std::max(reach, d.norm());
  }
  w.turns = true;
  w.sweep = sweep * (1.0 + 1e-12);
  if (w.kind == WallKernel::Kind::Plane) return;
  for (int a = 0; a < 3; ++a) {
    if (depthless && a == 2) continue;
    w.lo[a] = pivot[a] - reach * (1.0 + 1e-12);
    w.hi[a] = pivot[a] + reach * (1.0 + 1e-12);
  }
}

}  // namespace

WallKernel makeWallKernel(const Wall& wall, const ContactCoefficients& coeff, double reach) {
  WallKernel w;
  w.coeff = coeff;
  w.active = wall.active;
  set3(w.disp, wall.displacement);
  set3(w.vel, wall.velocity);
  if (const auto* pl = std::get_if<Plane>(&wall.shape)) {
    w.kind = WallKernel::Kind::Plane;
    if (pl->normal.norm() <= 0.0) throw Error(fmt::format("wall '{}': normal must be non-zero", wall.name));
    Eigen::Vector3d n = pl->normal.normalized();
    Eigen::Vector3d u = pl->u - pl->u.dot(n) * n;
    if (u.norm() < 1e-9) u = n.unitOrthogonal();
    u.normalize();
    Eigen::Vector3d v = n.cross(u);
    set3(w.p, pl->point);
    set3(w.n, n);
    set3(w.u, u);
    set3(w.v, v);
    w.hu = pl->halfU;
    w.hv = pl->halfV;
    if (!(w.hu > 0.0) || !(w.hv > 0.0))
      throw Error(fmt::format("wall '{}': half sizes must be > 0, got {} and {}", wall.name, w.hu, w.hv));
    w.unbounded = std::isinf(w.hu) && std::isinf(w.hv);
    // Never culled: a plane's "inside" (negative distance) is the whole half-space behind it,
    // which no box holds, and its distance is three products anyway.
    for (int a = 0; a < 3; ++a) {
      w.lo[a] = -kInf;
      w.hi[a] = kInf;
    }
  } else if (const auto* pr = std::get_if<Prism>(&wall.shape)) {
    w.kind = WallKernel::Kind::Prism;
    std::size_t m = pr->polygon.size();
    if (m < 3) throw Error(fmt::format("wall '{}': a prism polygon needs >= 3 vertices, got {}", wall.name, m));
    if (!(pr->z1 > pr->z0)) throw Error(fmt::format("wall '{}': z range [{}, {}] is empty", wall.name, pr->z0, pr->z1));
    for (std::size_t e = 0; e < m; ++e) {
      const Eigen::Vector2d& a = pr->polygon[e];
      const Eigen::Vector2d& b = pr->polygon[(e + 1) % m];
      const Eigen::Vector2d& c = pr->polygon[(e + 2) % m];
      Eigen::Vector2d ab = b - a, bc = c - b;
      if (ab.x() * bc.y() - ab.y() * bc.x() <= 0.0)
        throw Error(
            fmt::format("wall '{}': polygon must be convex and counter-clockwise (vertex {})", wall.name, (e + 1) % m));
      Eigen::Vector2d nrm(ab.y(), -ab.x());
      nrm.normalize();
      w.vx.push_back(a.x());
      w.vy.push_back(a.y());
      w.enx.push_back(nrm.x());
      w.eny.push_back(nrm.y());
      w.eoff.push_back(nrm.dot(a));
    }
    w.z0 = pr->z0;
    w.z1 = pr->z1;
    w.lo[0] = *std::min_element(w.vx.begin(), w.vx.end());
    w.hi[0] = *std::max_element(w.vx.begin(), w.vx.end());
    w.lo[1] = *std::min_element(w.vy.begin(), w.vy.end());
    w.hi[1] = *std::max_element(w.vy.begin(), w.vy.end());
    w.lo[2] = w.z0;
    w.hi[2] = w.z1;
    w.depthFree = true;
  } else if (const auto* me = std::get_if<Mesh>(&wall.shape)) {
    w.kind = WallKernel::Kind::Mesh;
    if (!me->mesh || me->faces.empty())
      throw Error(fmt::format("wall '{}': a mesh part needs at least one face", wall.name));
    w.mesh = std::make_shared<const MeshSurface>(*me, reach);
    for (int a = 0; a < 3; ++a) {
      w.lo[a] = w.mesh->lo()[a];
      w.hi[a] = w.mesh->hi()[a];
    }
  } else {
    const auto& cy = std::get<Cylinder>(wall.shape);
    w.kind = WallKernel::Kind::Cylinder;
    Eigen::Vector3d axis = cy.b - cy.a;
    if (axis.norm() <= 0.0) throw Error(fmt::format("wall '{}': cylinder ends a and b coincide", wall.name));
    if (!(cy.radius > 0.0)) throw Error(fmt::format("wall '{}': radius must be > 0, got {}", wall.name, cy.radius));
    Eigen::Vector3d n = axis.normalized();
    set3(w.p, cy.a);
    set3(w.n, n);
    set3(w.u, n.unitOrthogonal());
    w.hu = axis.norm();
    w.hv = cy.radius;
    w.inside = cy.inside;
    for (int a = 0; a < 3; ++a) {
      w.lo[a] = std::min(cy.a[a], cy.b[a]) - cy.radius;
      w.hi[a] = std::max(cy.a[a], cy.b[a]) + cy.radius;
      // Hollow: the solid holds every point outside the radius between the end planes, so the
      // box is that slab, bounded only on the axis the cylinder's axis lies along. (The outer
      // box a, b +- radius would let the rebuild cull a grain that went through the shell:
      // inside the solid, beyond the box.) Grains in the drum all test the shell anyway.
      if (cy.inside && !(n[(a + 1) % 3] == 0.0 && n[(a + 2) % 3] == 0.0)) {
        w.lo[a] = -kInf;
        w.hi[a] = kInf;
      } else if (cy.inside) {
        w.lo[a] = std::min(cy.a[a], cy.b[a]);
        w.hi[a] = std::max(cy.a[a], cy.b[a]);
      }
    }
    w.depthFree = true;
    w.boxBounds2D = n.x() == 0.0 && n.y() == 0.0;  // infinite along its axis in 2D
  }
  setTurn(w, wall);
  return w;
}

void setWallAngle(WallKernel& w, double angle) {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(angle, Eigen::Vector3d(w.axis[0], w.axis[1], w.axis[2])).toRotationMatrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) w.rot[3 * i + j] = r(i, j);
}

SurfaceDistance turnedDistance(const WallKernel& w, double cx, double cy, double cz, DepthMode depth, double cutoff) {
  // x_rest = pivot + rot^T (c - pivot); a turn keeps distances, so the cutoff holds as it is.
  const double* r = w.rot;
  const double dx = cx - w.pivot[0], dy = cy - w.pivot[1], dz = cz - w.pivot[2];
  const double rx = w.pivot[0] + (r[0] * dx + r[3] * dy + r[6] * dz);
  const double ry = w.pivot[1] + (r[1] * dx + r[4] * dy + r[7] * dz);
  const double rz = w.pivot[2] + (r[2] * dx + r[5] * dy + r[8] * dz);
  const SurfaceDistance s = solidDistance(w, rx, ry, rz, depth, cutoff);
  return {s.dist, r[0] * s.nx + r[1] * s.ny + r[2] * s.nz, r[3] * s.nx + r[4] * s.ny + r[5] * s.nz,
          r[6] * s.nx + r[7] * s.ny + r[8] * s.nz};
}

SurfaceDistance solidDistance(const WallKernel& w, double cx, double cy, double cz, DepthMode depth, double cutoff) {
  switch (w.kind) {
    case WallKernel::Kind::Plane:
      return planeDistance(w, cx, cy, cz);
    case WallKernel::Kind::Prism:
      return prismDistance(w, cx, cy, cz, depth, cutoff);
    case WallKernel::Kind::Cylinder:
      return cylinderDistance(w, cx, cy, cz, depth);
    // A mesh is a surface in 3D: 2D disks meet its section through their plane.
    case WallKernel::Kind::Mesh:
      return w.mesh->distance(cx, cy, cz, cutoff);
  }
  return {std::numeric_limits<double>::infinity(), 0, 1, 0};
}

}  // namespace dem
