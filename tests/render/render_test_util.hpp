#pragma once
// Helpers shared by the render tests: tiny scenes, pixel access, baseline comparison.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "render/frame_input.hpp"
#include "render/image.hpp"

namespace dem::render::test {

/// A handful of spheres with every column filled, kept alive for a FrameInput.
struct TinyScene {
  std::vector<double> x, y, z;
  std::vector<float> radius;
  std::vector<double> vx, vy, vz;
  std::vector<std::int16_t> tag;
  std::vector<std::uint32_t> id;
  std::vector<Wall> walls;
  Eigen::AlignedBox3d bounds{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.4, 0.3, 0.1)};

  void add(double px, double py, double pz, float r, int t) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
    radius.push_back(r);
    tag.push_back(t);
    id.push_back(static_cast<std::uint32_t>(id.size()));
    vx.push_back(0);
    vy.push_back(0);
    vz.push_back(0);
  }
  FrameInput frame(double time = 0.0) const {
    FrameInput f;
    f.spheres = {x.data(),  y.data(),  z.data(),  radius.data(), tag.data(),
                 id.data(), vx.data(), vy.data(), vz.data(),     x.size()};
    f.walls = walls;
    f.bounds = bounds;
    f.time = time;
    f.batches = 3;
    return f;
  }
};

inline const std::uint8_t* px(const Image& image, int x, int y) { return image.at(x, y); }
inline bool isWhite(const std::uint8_t* p) { return p[0] == 255 && p[1] == 255 && p[2] == 255; }

/// Folder for images written by failing tests.
inline std::string outputDir() { return std::string(DEM_BINARY_DIR) + "/render-test-output"; }

/// Compares with assets/baselines/NAME.png: passes when the mean absolute channel difference
/// is <= 1.5 and <= 0.5 % of pixels differ by more than 48 in some channel. On failure, or
/// when the baseline is missing, writes the actual image and returns a message with its path.
/// DEM_UPDATE_BASELINES=1 rewrites the baseline instead.
std::string compareWithBaseline(const Image& actual, const std::string& name);

}  // namespace dem::render::test
