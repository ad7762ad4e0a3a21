#include "render/culling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dem::render {

namespace {

// Pixel-centre span of a disk on row j: centres x = i + 0.5 with |x - sx| <= half chord.
// Returns false when the row misses the disk.
inline bool rowSpan(const ScreenSphere& s, float r, int j, int width, int& i0, int& i1) {
  const float dy = static_cast<float>(j) + 0.5f - s.sy;
  const float h2 = r * r - dy * dy;
  if (h2 < 0) return false;
  const float hw = std::sqrt(h2);
  i0 = std::max(0, static_cast<int>(std::ceil(s.sx - hw - 0.5f)));
  i1 = std::min(width - 1, static_cast<int>(std::floor(s.sx + hw - 0.5f)));
  return i0 <= i1;
}

}  // namespace

void OcclusionCuller::cull(const std::vector<ScreenSphere>& spheres, int width, int height,
                           std::vector<std::uint32_t>& keep) {
  const std::size_t n = spheres.size();
  nearest_.assign(static_cast<std::size_t>(width) * height, -std::numeric_limits<float>::infinity());
  // The GPU evaluates the same disk in float with another formula; these margins (px) absorb
  // the rounding: occluders claim a hair less, tests look a hair further.
  constexpr float kShrink = 0.02f, kGrow = 0.02f;

  // Pass 1: occluders.
  for (const ScreenSphere& s : spheres) {
    const float r = s.rpx - kShrink;
    if (r <= 0) continue;
    const int j0 = std::max(0, static_cast<int>(std::ceil(s.sy - r - 0.5f)));
    const int j1 = std::min(height - 1, static_cast<int>(std::floor(s.sy + r - 0.5f)));
    for (int j = j0; j <= j1; ++j) {
      int i0, i1;
      if (!rowSpan(s, r, j, width, i0, i1)) continue;
      float* row = nearest_.data() + static_cast<std::size_t>(j) * width;
      for (int i = i0; i <= i1; ++i) row[i] = std::max(row[i], s.depth);
    }
  }

  // Pass 2: keep a sphere if some pixel centre in its disk is not yet nearer than its front
  // point. Spheres with no pixel centre on screen are dropped (they draw nothing).
  for (std::size_t k = 0; k < n; ++k) {
    const ScreenSphere& s = spheres[k];
    const float r = s.rpx + kGrow;
    const float front = s.depth + s.radius;
    const int j0 = std::max(0, static_cast<int>(std::ceil(s.sy - r - 0.5f)));
    const int j1 = std::min(height - 1, static_cast<int>(std::floor(s.sy + r - 0.5f)));
    bool visible = false;
    for (int j = j0; j <= j1 && !visible; ++j) {
      int i0, i1;
      if (!rowSpan(s, r, j, width, i0, i1)) continue;
      const float* row = nearest_.data() + static_cast<std::size_t>(j) * width;
      for (int i = i0; i <= i1; ++i)
        if (row[i] <= front) {
          visible = true;
          break;
        }
    }
    if (visible) keep.push_back(static_cast<std::uint32_t>(k));
  }
}

}  // namespace dem::render
