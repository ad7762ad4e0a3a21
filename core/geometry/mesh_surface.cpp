#include "core/geometry/mesh_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry/shapes.hpp"

namespace dem {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The closest point of triangle t to p and which feature holds it: 0 the face, 1-3 the edges
// ab, bc, ca, 4-6 the corners a, b, c (Ericson, Real-Time Collision Detection, 5.1.5: the
// Voronoi regions in turn). d2 is the squared distance (the face's from the plane's height).
struct Closest {
  double d2;
  double q[3];
  int feature;
};

Closest closestPoint(const MeshTriangle& t, const double* p) {
  const double ap[3] = {p[0] - t.a[0], p[1] - t.a[1], p[2] - t.a[2]};
  auto at = [&](double v, double w, int feature) {
    Closest c;
    c.feature = feature;
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      c.q[k] = t.a[k] + v * t.ab[k] + w * t.ac[k];
      const double d = p[k] - c.q[k];
      d2 += d * d;
    }
    c.d2 = d2;
    return c;
  };
  const double d1 = dot(t.ab, ap), d2 = dot(t.ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return at(0.0, 0.0, 4);
  const double bp[3] = {ap[0] - t.ab[0], ap[1] - t.ab[1], ap[2] - t.ab[2]};
  const double d3 = dot(t.ab, bp), d4 = dot(t.ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return at(1.0, 0.0, 5);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return at(d1 / (d1 - d3), 0.0, 1);
  const double cp[3] = {ap[0] - t.ac[0], ap[1] - t.ac[1], ap[2] - t.ac[2]};
  const double d5 = dot(t.ab, cp), d6 = dot(t.ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return at(0.0, 1.0, 6);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return at(0.0, d2 / (d2 - d6), 3);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return at(1.0 - w, w, 2);
  }
  // Inside the face: the height over the plane is the distance, to the last bit.
  const double s = dot(ap, t.n);
  Closest c;
  c.feature = 0;
  c.d2 = s * s;
  for (int k = 0; k < 3; ++k) c.q[k] = p[k] - s * t.n[k];
  return c;
}

// The signed answer from the closest feature of triangle t: the face by its normal, an edge or
// corner by its pseudonormal (none on the open boundary: in front).
SurfaceDistance signedDistance(const MeshTriangle& t, const Closest& c, const double* p) {
  if (c.feature == 0) {
    const double s = (p[0] - t.a[0]) * t.n[0] + (p[1] - t.a[1]) * t.n[1] + (p[2] - t.a[2]) * t.n[2];
    return {s, t.n[0], t.n[1], t.n[2]};
  }
  const double v[3] = {p[0] - c.q[0], p[1] - c.q[1], p[2] - c.q[2]};
  const double d = std::sqrt(c.d2);
  if (!(d > 0.0)) return {0.0, t.n[0], t.n[1], t.n[2]};
  const double* pseudo = c.feature <= 3 ? t.en[c.feature - 1] : t.vn[c.feature - 4];
  const double side = dot(v, pseudo) < 0.0 ? -1.0 : 1.0;
  return {side * d, side * v[0] / d, side * v[1] / d, side * v[2] / d};
}

// The grid cell of coordinate v on an axis starting at lo: floored and clamped onto the grid's
// `dims` cells (a point off the grid falls into its edge cell).
std::uint32_t cellOn(double v, double lo, double inv, std::uint32_t dims) {
  const double c = std::floor((v - lo) * inv);
  return static_cast<std::uint32_t>(std::clamp(c, 0.0, static_cast<double>(dims - 1)));
}

}  // namespace

MeshSurface::MeshSurface(const Mesh& part, double reach) {
  const TriangleMesh& m = *part.mesh;
  tris_.reserve(part.faces.size());
  for (int a = 0; a < 3; ++a) {
    lo_[a] = kInf;
    hi_[a] = -kInf;
  }
  double area = 0.0;
  for (std::uint32_t f : part.faces) {
    MeshTriangle t;
    const auto& face = m.faces[f];
    const Eigen::Vector3d &a = m.vertices[face[0]], &b = m.vertices[face[1]], &c = m.vertices[face[2]];
    for (int k = 0; k < 3; ++k) {
      t.a[k] = a[k];
      t.ab[k] = b[k] - a[k];
      t.ac[k] = c[k] - a[k];
      t.n[k] = m.faceNormal[f][k];
      for (int e = 0; e < 3; ++e) {
        t.en[e][k] = m.edgeNormal[f][e][k];
        t.vn[e][k] = m.vertexNormal[face[e]][k];
      }
      t.lo[k] = std::min({a[k], b[k], c[k]});
      t.hi[k] = std::max({a[k], b[k], c[k]});
      lo_[k] = std::min(lo_[k], t.lo[k]);
      hi_[k] = std::max(hi_[k], t.hi[k]);
    }
    area += 0.5 * (b - a).cross(c - a).norm();
    tris_.push_back(t);
  }
  if (tris_.empty()) {
    start_.assign(2, 0);
    return;
  }
  // A cell lists the triangles within the margin of it, so a query whose cutoff is within the
  // margin reads one cell. The margin is the step's reach where it is known (then cells of twice
  // it: on the funnel demo a cell lists about 6 of its 192 faces), else about a triangle's size;
  // at most 128 cells along the longest side.
  const double side = std::max({hi_[0] - lo_[0], hi_[1] - lo_[1], hi_[2] - lo_[2]});
  const double typical = std::sqrt(area / static_cast<double>(tris_.size()));
  margin_ = reach > 0.0 ? reach : std::max(side / 64.0, typical);
  cell_ = std::max(side / 128.0, reach > 0.0 ? 2.0 * reach : margin_);
  inv_ = 1.0 / cell_;
  std::size_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    dims_[a] = static_cast<std::uint32_t>(std::max(1.0, std::ceil((hi_[a] - lo_[a]) * inv_)));
    cells *= dims_[a];
  }
  // The cells within the margin of triangle i's box, visited in order; counted, then filled
  // (two passes: no list per cell, so a large grid costs its start offsets and entries only).
  auto cover = [&](std::uint32_t i, auto&& visit) {
    std::uint32_t from[3], to[3];
    for (int a = 0; a < 3; ++a) {
      from[a] = cellOn(tris_[i].lo[a] - margin_, lo_[a], inv_, dims_[a]);
      to[a] = cellOn(tris_[i].hi[a] + margin_, lo_[a], inv_, dims_[a]);
    }
    for (std::uint32_t z = from[2]; z <= to[2]; ++z)
      for (std::uint32_t y = from[1]; y <= to[1]; ++y)
        for (std::uint32_t x = from[0]; x <= to[0]; ++x)
          visit((static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x);
  };
  start_.assign(cells + 1, 0);
  for (std::uint32_t i = 0; i < tris_.size(); ++i) cover(i, [&](std::size_t c) { ++start_[c + 1]; });
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  entries_.resize(start_.back());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::uint32_t i = 0; i < tris_.size(); ++i) cover(i, [&](std::size_t c) { entries_[fill[c]++] = i; });
}

SurfaceDistance MeshSurface::distance(double cx, double cy, double cz, double cutoff) const {
  const double p[3] = {cx, cy, cz};
  std::uint32_t best = 0;
  Closest bestC{kInf, {0, 0, 0}, 0};
  auto consider = [&](std::uint32_t i) {
    const Closest c = closestPoint(tris_[i], p);
    // Ties go to the lower index, so the answer does not depend on the order of the visit.
    if (c.d2 < bestC.d2 || (c.d2 == bestC.d2 && i < best)) {
      bestC = c;
      best = i;
    }
  };
  if (cutoff <= margin_) {
    // Beyond the box grown by the cutoff no triangle is that near.
    for (int a = 0; a < 3; ++a) {
      const double gap = std::max(lo_[a] - p[a], p[a] - hi_[a]);
      if (gap >= cutoff) return {std::max(cutoff, gap), 0.0, 1.0, 0.0};
    }
    // The point's cell (clamped onto the grid: a point within the cutoff of the box is within
    // the margin of its edge cell) lists every triangle within the cutoff of it.
    std::uint32_t cell[3];
    for (int a = 0; a < 3; ++a) cell[a] = cellOn(p[a], lo_[a], inv_, dims_[a]);
    const std::size_t k = (static_cast<std::size_t>(cell[2]) * dims_[1] + cell[1]) * dims_[0] + cell[0];
    for (std::uint32_t e = start_[k]; e < start_[k + 1]; ++e) consider(entries_[e]);
    if (!(bestC.d2 < cutoff * cutoff)) return {std::max(cutoff, std::sqrt(bestC.d2)), 0.0, 1.0, 0.0};
  } else {
    for (std::uint32_t i = 0; i < tris_.size(); ++i) consider(i);
  }
  return signedDistance(tris_[best], bestC, p);
}

}  // namespace dem
