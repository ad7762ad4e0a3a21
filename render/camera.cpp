#include "render/camera.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dem::render {

namespace {

Eigen::Matrix4d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, Eigen::Vector3d up) {
  Eigen::Vector3d f = (target - eye).normalized();
  if (std::abs(f.dot(up.normalized())) > 0.999) up = Eigen::Vector3d(0, 0, 1);
  Eigen::Vector3d s = f.cross(up).normalized();
  Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

}  // namespace

Camera frameCamera(const ViewOptions& o, const Eigen::AlignedBox3d& boundsIn, double maxRadius) {
  Eigen::AlignedBox3d bounds = boundsIn;
  if (bounds.isEmpty()) bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-0.5, -0.5, -0.5), Eigen::Vector3d(0.5, 0.5, 0.5));
  Camera cam;
  cam.origin = bounds.center();
  const Eigen::Vector3d half = bounds.sizes() / 2;
  const double aspect = static_cast<double>(o.width) / o.height;
  const double pad = maxRadius + 1e-3 * half.norm() + 1e-9;
  if (o.view == ViewKind::Front) {
    // Orthographic along -z: fit the xy extent with the margin, keep pixels square.
    double hw = std::max(half.x(), 1e-9) * (1 + 2 * o.margin);
    double hh = std::max(half.y(), 1e-9) * (1 + 2 * o.margin);
    if (hw / hh < aspect)
      hw = hh * aspect;
    else
      hh = hw / aspect;
    const double depth = half.z() + pad;
    cam.ortho = true;
    cam.eye = Eigen::Vector3d(0, 0, depth);
    cam.view = Eigen::Matrix4d::Identity();
    cam.view(2, 3) = -depth;
    cam.nearPlane = 0.0;
    cam.farPlane = 2 * depth;
    cam.left = -hw;
    cam.top = hh;
    cam.pixelsPerMetre = o.height / (2 * hh);
    Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
    p(0, 0) = 1 / hw;
    p(1, 1) = -1 / hh;  // flipped: glReadPixels then returns rows top first
    p(2, 2) = -2 / (cam.farPlane - cam.nearPlane);
    p(2, 3) = -(cam.farPlane + cam.nearPlane) / (cam.farPlane - cam.nearPlane);
    p(3, 3) = 1;
    cam.proj = p;
    return cam;
  }
  // Orbit: perspective, 30 degree vertical field (or horizontal, for portrait frames),
  // far enough that the bounding sphere fits.
  const double radius = half.norm() + maxRadius;
  const double fovY = 30.0 * std::numbers::pi / 180.0;
  const double fovLimit = aspect >= 1 ? fovY : 2 * std::atan(std::tan(fovY / 2) * aspect);
  const double dist = radius * (1 + o.margin) / std::sin(fovLimit / 2);
  const double yaw = o.orbitYaw * std::numbers::pi / 180.0, pitch = o.orbitPitch * std::numbers::pi / 180.0;
  cam.ortho = false;
  cam.eye = dist * Eigen::Vector3d(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
  cam.view = lookAt(cam.eye, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 1, 0));
  cam.nearPlane = std::max(dist - radius * 1.05, dist * 1e-3);
  cam.farPlane = dist + radius * 1.05;
  const double f = 1 / std::tan(fovY / 2);
  const double n = cam.nearPlane, fa = cam.farPlane;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = -f;  // flipped, as above
  p(2, 2) = -(fa + n) / (fa - n);
  p(2, 3) = -2 * fa * n / (fa - n);
  p(3, 2) = -1;
  cam.proj = p;
  return cam;
}

}  // namespace dem::render
