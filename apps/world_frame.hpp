#pragma once
/// The read-only view of a World that the renderer draws: pointers into its SoA columns, and
/// the positions (decoded from fixed point) and radii (from the packed records) copied into
/// buffers this object owns.
#include <vector>

#include "core/world.hpp"
#include "render/frame_input.hpp"

namespace dem::app {

/// A frame of the world as it is now; valid while this object lives and the world does not step.
class WorldFrame {
 public:
  explicit WorldFrame(const World& w) {
    const Particles& p = w.particles();
    const std::size_t n = p.size();
    x_.resize(n); y_.resize(n); z_.resize(n); radius_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      x_[i] = p.px(i); y_[i] = p.py(i); z_[i] = p.pz(i);
      radius_[i] = p.rec[i].radius;
    }
    f_.spheres.x = x_.data();
    f_.spheres.y = y_.data();
    f_.spheres.z = z_.data();
    f_.spheres.radius = radius_.data();
    f_.spheres.tag = p.tag.data();
    f_.spheres.id = p.id.data();
    f_.spheres.vx = p.vx.data();
    f_.spheres.vy = p.vy.data();
    f_.spheres.vz = p.vz.data();
    f_.spheres.count = n;
    f_.walls = w.walls();
    f_.bounds = w.bounds();
    f_.time = w.time();
    f_.releaseTime = w.releaseTime();
    f_.batches = std::max(1, w.batchCount());
  }
  WorldFrame(const WorldFrame&) = delete;
  WorldFrame& operator=(const WorldFrame&) = delete;
  const render::FrameInput& input() const { return f_; }

 private:
  std::vector<double> x_, y_, z_;
  std::vector<float> radius_;
  render::FrameInput f_;
};

}  // namespace dem::app
