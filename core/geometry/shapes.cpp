#include "core/geometry/shapes.hpp"

#include <algorithm>
#include <cmath>

namespace dem {

void extendBounds(const Wall& w, Eigen::AlignedBox3d& box) {
  if (const auto* pr = std::get_if<Prism>(&w.shape)) {
    for (const Eigen::Vector2d& v : pr->polygon) {
      double z0 = std::isfinite(pr->z0) ? pr->z0 : box.min().z();
      double z1 = std::isfinite(pr->z1) ? pr->z1 : box.max().z();
      box.extend(Eigen::Vector3d(v.x(), v.y(), z0));
      box.extend(Eigen::Vector3d(v.x(), v.y(), z1));
    }
  } else if (const auto* cy = std::get_if<Cylinder>(&w.shape)) {
    box.extend(cy->a);
    box.extend(cy->b);
    // A drum holds its grains: the camera frames its shell (the end circles' boxes: radius
    // sqrt(1 - n_a^2) on axis a).
    if (cy->inside && (cy->b - cy->a).norm() > 0.0) {
      const Eigen::Vector3d n = (cy->b - cy->a).normalized();
      Eigen::Vector3d half;
      for (int a = 0; a < 3; ++a) half[a] = cy->radius * std::sqrt(std::max(0.0, 1.0 - n[a] * n[a]));
      for (const Eigen::Vector3d& e : {cy->a, cy->b}) {
        box.extend(e - half);
        box.extend(e + half);
      }
    }
  } else if (const auto* pl = std::get_if<Plane>(&w.shape)) {
    box.extend(pl->point);
  } else if (const auto* me = std::get_if<Mesh>(&w.shape)) {
    for (std::uint32_t f : me->faces)
      for (std::uint32_t v : me->mesh->faces[f]) box.extend(me->mesh->vertices[v]);
  }
}

}  // namespace dem
