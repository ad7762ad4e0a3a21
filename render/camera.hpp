#pragma once
/// Cameras framed from the scene bounds: the paper's orthographic front view and an orbit view.
#include <Eigen/Geometry>

#include "render/options.hpp"

namespace dem::render {

/// Matrices act on positions relative to `origin` (uploaded as float).
struct Camera {
  Eigen::Vector3d origin{0, 0, 0};                     // m, world point at relative (0, 0, 0)
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();  // relative world -> eye
  Eigen::Matrix4d proj = Eigen::Matrix4d::Identity();  // eye -> clip; y flipped so row 0 is the top
  bool ortho = true;
  double pixelsPerMetre = 1.0;             // ortho only
  double left = -1, top = 1;               // m, eye-space left and top edges (ortho only)
  double nearPlane = 0.0, farPlane = 1.0;  // m, eye-space distances
  Eigen::Vector3d eye{0, 0, 1};            // m, camera position relative to origin (ortho: far along +z)
};

/// Frames `bounds` for an image of options.width x options.height; `maxRadius` (m) pads the
/// depth range so no sphere inside the bounds is clipped.
Camera frameCamera(const ViewOptions& options, const Eigen::AlignedBox3d& bounds, double maxRadius);

}  // namespace dem::render
