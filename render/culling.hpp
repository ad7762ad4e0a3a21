#pragma once
/// CPU occlusion culling: a sphere whose every pixel is already covered by a nearer sphere's
/// disk is not submitted. llvmpipe runs vertex work and binning single-threaded, so past ~100k
/// spheres the frame costs what is submitted. The front view is orthographic; the orbit view's
/// perspective is reduced to the same test by screenSpheres (frame_renderer.cpp).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dem::render {

/// Sphere in screen space: the pixel its centre projects to, the radius in px of a disk about it
/// that covers every pixel it can draw (rpx) and of one it surely covers (rocc; the same disk in
/// the orthographic view), and a depth (larger = nearer the camera) with the radius in its unit.
/// Orthographic: depth is the centre's eye z. Perspective: depth is minus the centre's distance
/// from the eye; along any pixel's ray the sphere's first hit is then within [depth, depth +
/// radius] of the eye, negated, which is all the test below needs.
struct ScreenSphere {
  float sx, sy, rpx, depth, radius, rocc;  // px, px, px, m, m, px
};

/// Works on pixel centres, the points the rasterizer samples, nearest spheres first (a counting
/// sort on depth). A sphere is hidden when every pixel centre in its disk (grown by a hair)
/// already holds a depth nearer than its front point; otherwise it is kept and its disk records
/// its centre depth (the surface over the disk is at least that near). So the frame is
/// unchanged, in both depth modes, and the kept spheres come out front to back.
/// Measured (100k spheres, 10 layers, 1280x720): a first version used cells fully inside
/// disks, and at 2-3 px radii almost every cell straddles an edge: it culled 0.03 %. Two passes
/// (all occluders, then all tests) culled 79 % in ~12 ms; one sorted pass, 7.6 ms; split in
/// row bands over 2 OpenMP threads, 5.4 vs 14.5 ms in the same loaded run. With the second
/// core busy elsewhere the bands lose (8 vs 14 ms); in `dem run` the simulation waits while a
/// frame is drawn, so both cores are free. OMP_NUM_THREADS=1 gives one band.
class OcclusionCuller {
 public:
  /// Appends to `keep` the indices of spheres that may be visible; the others are hidden or
  /// off screen. Pixel (i, j) has its centre at (i + 0.5, j + 0.5); with multisampling the
  /// points tested are the samples instead, `sampleOffsets` (x, y per sample, px from the centre).
  /// `grow` (px) widens each sphere's disk where it is tested, not where it occludes: a fringe
  /// drawn past the silhouette (edge anti-aliasing).
  void cull(const std::vector<ScreenSphere>& spheres, int width, int height, std::vector<std::uint32_t>& keep,
            const std::vector<float>& sampleOffsets = {}, float grow = 0.0f);

 private:
  std::vector<float> nearest_;  // per sample point (a plane per sample), largest occluder depth
  std::vector<std::uint32_t> count_, order_;
  std::vector<std::uint8_t> flags_;  // per band and depth-ordered sphere: kept
};

}  // namespace dem::render
