#pragma once
/// CPU occlusion culling for the orthographic front view: a sphere whose every pixel is
/// already covered by a nearer sphere's disk is not submitted. llvmpipe runs vertex work and
/// binning single-threaded, so past ~100k spheres the frame costs what is submitted.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dem::render {

/// Sphere in screen space: pixel centre, radius in px, and depth (larger = nearer the camera).
struct ScreenSphere {
  float sx, sy, rpx, depth, radius;  // px, px, px, m, m
};

/// Two passes over pixel centres, the points the rasterizer samples. Pass 1: each pixel whose
/// centre lies in a sphere's disk keeps the largest centre depth seen (the surface over the
/// disk is at least that near). Pass 2: a sphere is hidden when every pixel centre in its disk
/// (grown by a hair) already holds a depth nearer than its front point. So the frame is
/// unchanged, in both depth modes.
/// A first version used cells fully inside disks: at 2-3 px radii almost every cell straddles
/// an edge, and it culled 0.03 % of a 10-layer packing.
class OcclusionCuller {
 public:
  /// Appends to `keep` the indices of spheres that may be visible; the others are hidden or
  /// off screen. Pixel (i, j) has its centre at (i + 0.5, j + 0.5).
  void cull(const std::vector<ScreenSphere>& spheres, int width, int height,
            std::vector<std::uint32_t>& keep);

 private:
  std::vector<float> nearest_;  // per pixel, largest occluder depth
};

}  // namespace dem::render
