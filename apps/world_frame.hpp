#pragma once
/// A copy of what the renderer draws of a World: positions (decoded from fixed point), radii
/// (from the packed records), tags, ids, velocities and the walls, owned by this object, so a
/// frame can be drawn on another thread while the world steps on.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/analysis/surface.hpp"
#include "core/world.hpp"
#include "render/frame_input.hpp"

namespace dem::app {

/// The world as it was when this was made; movable, independent of the world afterwards.
class WorldFrame {
 public:
  explicit WorldFrame(const World& w) {
    const Particles& p = w.particles();
    const std::size_t n = p.size();
    x_.resize(n);
    y_.resize(n);
    z_.resize(n);
    radius_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      x_[i] = p.px(i);
      y_[i] = p.py(i);
      z_[i] = p.pz(i);
      radius_[i] = p.rec[i].radius;
    }
    tag_.assign(p.tag.begin(), p.tag.begin() + static_cast<std::ptrdiff_t>(n));
    id_.assign(p.id.begin(), p.id.begin() + static_cast<std::ptrdiff_t>(n));
    vx_.assign(p.vx.begin(), p.vx.begin() + static_cast<std::ptrdiff_t>(n));
    vy_.assign(p.vy.begin(), p.vy.begin() + static_cast<std::ptrdiff_t>(n));
    vz_.assign(p.vz.begin(), p.vz.begin() + static_cast<std::ptrdiff_t>(n));
    walls_.assign(w.walls().begin(), w.walls().end());
    bounds_ = w.bounds();
    time_ = w.time();
    releaseTime_ = w.releaseTime();
    batches_ = std::max(1, w.batchCount());
    const OutputSpec& out = w.spec().output;
    panel_.histogramX0 = out.histogramX0;
    panel_.histogramX1 = out.histogramX1;
    panel_.histogramBins = out.histogramBins;
    panel_.outlet = w.spec().outlet.enabled;
    panel_.weightless = w.spec().simulation.gravity.isZero(0.0);
    if (out.measures && out.surfaceEvery > 0.0) panel_.surfaceColumn = surfaceColumnOf(w.spec(), out.surfaceColumn);
    // A drum: a turning hollow cylinder's Froude number omega^2 R / g.
    const double g = w.spec().simulation.gravity.norm();
    for (const Wall& wall : w.walls())
      if (const auto* c = std::get_if<Cylinder>(&wall.shape);
          c && c->inside && g > 0.0 && !wall.angularVelocity.isZero(0.0))
        panel_.froude = wall.angularVelocity.squaredNorm() * c->radius / g;
    exited_ = static_cast<long>(w.exits().size());
  }
  WorldFrame(WorldFrame&&) = default;
  WorldFrame& operator=(WorldFrame&&) = default;

  /// The renderer's view of this copy (valid while it lives and is not moved).
  render::FrameInput input() const {
    render::FrameInput f;
    f.spheres.x = x_.data();
    f.spheres.y = y_.data();
    f.spheres.z = z_.data();
    f.spheres.radius = radius_.data();
    f.spheres.tag = tag_.data();
    f.spheres.id = id_.data();
    f.spheres.vx = vx_.data();
    f.spheres.vy = vy_.data();
    f.spheres.vz = vz_.data();
    f.spheres.count = x_.size();
    f.walls = walls_;
    f.bounds = bounds_;
    f.time = time_;
    f.releaseTime = releaseTime_;
    f.batches = batches_;
    f.panel = panel_;
    f.exited = exited_;
    return f;
  }
  /// s, the simulated time of the copy.
  double time() const { return time_; }

 private:
  std::vector<double> x_, y_, z_, vx_, vy_, vz_;
  std::vector<float> radius_;
  std::vector<std::int16_t> tag_;
  std::vector<std::uint32_t> id_;
  std::vector<Wall> walls_;
  Eigen::AlignedBox3d bounds_;
  double time_ = 0.0, releaseTime_ = 0.0;
  int batches_ = 1;
  render::PanelSpec panel_;
  long exited_ = 0;
};

}  // namespace dem::app
