#pragma once
/// The read-only view of a World that the renderer draws (pointers into its SoA columns).
#include "core/world.hpp"
#include "render/frame_input.hpp"

namespace dem::app {

/// A frame of the world as it is now; valid until the world steps again.
inline render::FrameInput frameOf(const World& w) {
  const Particles& p = w.particles();
  render::FrameInput f;
  f.spheres.x = p.x.data();
  f.spheres.y = p.y.data();
  f.spheres.z = p.z.data();
  f.spheres.radius = p.rec.empty() ? nullptr : &p.rec[0].radius;  // radius lives in the packed records
  f.spheres.radiusStride = sizeof(PairRecord) / sizeof(float);
  f.spheres.tag = p.tag.data();
  f.spheres.id = p.id.data();
  f.spheres.vx = p.vx.data();
  f.spheres.vy = p.vy.data();
  f.spheres.vz = p.vz.data();
  f.spheres.count = p.size();
  f.walls = w.walls();
  f.bounds = w.bounds();
  f.time = w.time();
  f.releaseTime = w.releaseTime();
  f.batches = std::max(1, w.batchCount());
  return f;
}

}  // namespace dem::app
