#include "render/culling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <omp.h>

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
                           std::vector<std::uint32_t>& keep, const std::vector<float>& sampleOffsets, float grow) {
  const std::size_t n = spheres.size();
  if (n == 0) return;
  // One plane of nearest depths per sample point: pixel centres, or multisampling's samples.
  const std::vector<float> centre = {0.0f, 0.0f};
  const std::vector<float>& offsets = sampleOffsets.empty() ? centre : sampleOffsets;
  const int planes = static_cast<int>(offsets.size() / 2);
  const std::size_t plane = static_cast<std::size_t>(width) * height;
  nearest_.assign(plane * planes, -std::numeric_limits<float>::infinity());
  // The GPU evaluates the same disk in float with another formula; these margins (px) absorb
  // the rounding: occluders claim a hair less, tests look a hair further.
  constexpr float kShrink = 0.02f, kGrow = 0.02f;

  // Nearest first. Buckets narrower than half the smallest radius keep every possible occluder
  // (centre nearer than the front point) in an earlier bucket; order inside a bucket is free.
  float lo = spheres[0].depth, hi = lo, minR = spheres[0].radius;
  for (const ScreenSphere& s : spheres) {
    lo = std::min(lo, s.depth);
    hi = std::max(hi, s.depth);
    minR = std::min(minR, s.radius);
  }
  const double range = static_cast<double>(hi) - static_cast<double>(lo);
  const double width1 = std::max(0.5 * static_cast<double>(minR), range / 65536.0);
  const std::size_t buckets = range > 0 ? static_cast<std::size_t>(range / width1) + 1 : 1;
  const double scale = range > 0 ? static_cast<double>(buckets - 1) / range : 0.0;
  count_.assign(buckets + 1, 0);
  auto bucketOf = [&](float depth) {
    return buckets - 1 - static_cast<std::size_t>((static_cast<double>(depth) - static_cast<double>(lo)) * scale);
  };
  for (const ScreenSphere& s : spheres) ++count_[bucketOf(s.depth) + 1];
  for (std::size_t b = 0; b < buckets; ++b) count_[b + 1] += count_[b];
  order_.resize(n);
  for (std::size_t k = 0; k < n; ++k) order_[count_[bucketOf(spheres[k].depth)]++] = static_cast<std::uint32_t>(k);

  // Bands of rows are independent: a sphere hidden within a band would write nothing new
  // there, so testing and occluding band by band keeps exactly the spheres the serial pass
  // keeps. Each band has its own flags; they are OR-ed in depth order afterwards.
  const int bands = n >= 4096 ? std::max(1, std::min(omp_get_max_threads(), height / 16)) : 1;
  flags_.assign(static_cast<std::size_t>(bands) * n, 0);
#pragma omp parallel for num_threads(bands) schedule(static, 1) if (bands > 1)
  for (int b = 0; b < bands; ++b) {
    const int rowLo = height * b / bands, rowHi = height * (b + 1) / bands - 1;
    std::uint8_t* flags = flags_.data() + static_cast<std::size_t>(b) * n;
    // Sphere c in the frame of sample k's points, which sit at (i + 0.5, j + 0.5).
    auto atSample = [&](ScreenSphere s, int k) {
      s.sx -= offsets[2 * k];
      s.sy -= offsets[2 * k + 1];
      return s;
    };
    for (std::size_t q = 0; q < n; ++q) {
      const ScreenSphere& c = spheres[order_[q]];
      bool visible = false;
      for (int k = 0; k < planes && !visible; ++k) {
        const ScreenSphere s = atSample(c, k);
        // Test: is some sample point of the disk not yet covered by a nearer surface?
        const float rt = s.rpx + kGrow + grow;
        const float front = s.depth + s.radius;
        const int j0 = std::max(rowLo, static_cast<int>(std::ceil(s.sy - rt - 0.5f)));
        const int j1 = std::min(rowHi, static_cast<int>(std::floor(s.sy + rt - 0.5f)));
        for (int j = j0; j <= j1 && !visible; ++j) {
          int i0, i1;
          if (!rowSpan(s, rt, j, width, i0, i1)) continue;
          const float* row = nearest_.data() + plane * k + static_cast<std::size_t>(j) * width;
          for (int i = i0; i <= i1; ++i)
            if (row[i] <= front) {
              visible = true;
              break;
            }
        }
      }
      if (!visible) continue;  // hidden here, or no sample point in this band
      flags[q] = 1;
      // Occlude: the disk's sample points are at least as near as the centre depth.
      const float r = c.rocc - kShrink;
      if (r <= 0) continue;
      for (int k = 0; k < planes; ++k) {
        const ScreenSphere s = atSample(c, k);
        const int o0 = std::max(rowLo, static_cast<int>(std::ceil(s.sy - r - 0.5f)));
        const int o1 = std::min(rowHi, static_cast<int>(std::floor(s.sy + r - 0.5f)));
        for (int j = o0; j <= o1; ++j) {
          int i0, i1;
          if (!rowSpan(s, r, j, width, i0, i1)) continue;
          float* row = nearest_.data() + plane * k + static_cast<std::size_t>(j) * width;
          for (int i = i0; i <= i1; ++i) row[i] = std::max(row[i], s.depth);
        }
      }
    }
  }
  for (std::size_t q = 0; q < n; ++q) {
    bool any = false;
    for (int b = 0; b < bands; ++b) any = any || flags_[static_cast<std::size_t>(b) * n + q];
    if (any) keep.push_back(order_[q]);
  }
}

}  // namespace dem::render
