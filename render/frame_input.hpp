#pragma once
/// What the renderer reads from the core: plain pointers into the core's SoA columns, filled by
/// the caller each frame. The renderer never writes through them.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include <Eigen/Geometry>

#include "core/geometry/shapes.hpp"

namespace dem::render {

/// Read-only view of the particle columns. Arrays may be padded beyond `count`; only
/// [0, count) is read. `tag`, `id` and the velocities may be null when the colour scheme
/// does not need them (layers needs tag, halves and age need id, speed needs velocities).
struct SphereView {
  const double* x = nullptr;          // m
  const double* y = nullptr;          // m
  const double* z = nullptr;          // m
  const float* radius = nullptr;      // m
  const std::int16_t* tag = nullptr;  // fill batch, 0-based
  const std::uint32_t* id = nullptr;  // stable particle id (ParticleId)
  const double* vx = nullptr;         // m/s
  const double* vy = nullptr;         // m/s
  const double* vz = nullptr;         // m/s
  std::size_t count = 0;
};

/// The few scene numbers the plot panel needs (render/panel.hpp), copied from the scene by the
/// caller. Zero bins: the scene has no histogram.
struct PanelSpec {
  double histogramX0 = 0.0, histogramX1 = 0.0;  // m, the scene's [output] histogram range
  int histogramBins = 0;
  bool outlet = false;         // the scene has an outlet
  bool weightless = false;     // the scene has no gravity (a gas: the mean speed is the measure)
  double surfaceColumn = 0.0;  // m, > 0: the scene samples its surface's angle in columns this wide
  double froude = std::numeric_limits<double>::quiet_NaN();  // a turning drum's omega^2 R / g
};

/// One frame's worth of state.
struct FrameInput {
  SphereView spheres;
  std::span<const Wall> walls;  // inactive walls are skipped
  Eigen::AlignedBox3d bounds;   // m, the scene box; frames the camera, clamps infinite walls
  double time = 0.0;            // s, simulated time
  double releaseTime = 0.0;     // s, when discharge starts
  int batches = 1;              // number of fill batches (legend entries for layers)
  PanelSpec panel;              // scene numbers for the plot panel
  long exited = 0;              // grains that crossed the outlet so far (World::exits().size())
};

}  // namespace dem::render
