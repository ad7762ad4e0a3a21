#pragma once
/// A bed's free surface seen along z (a drum's axis): its angle, sampled through a run. The
/// angle is the slope of a least-squares line through the tops of the bed's columns across x,
/// away from the walls, so a rotating drum's dynamic angle of repose can be read against its
/// speed (the Froude number).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/scenario/probe.hpp"

namespace dem {

/// The surface's line: its angle in degrees (positive when it rises towards +x; NaN with
/// fewer than 3 columns) and the columns it was fitted to.
struct SurfaceLine {
  double angleDeg;
  int columns = 0;
};

/// Grains (x, y centres, radii) cut into columns `column` wide in x; a column of at least 4
/// grains has its top at the highest grain top (y + r) with two more within 4 of the largest
/// radii below it, so grains in flight above the bed do not lift it. The line is fitted to the
/// middle `middle` share of the occupied columns, so the bed's ends, which curl along the
/// walls, are left out. A non-finite coordinate gives no line (NaN).
SurfaceLine fitSurface(std::span<const double> x, std::span<const double> y, std::span<const float> radius,
                       double column, double middle = 0.6);

/// One sample of the surface's angle.
struct SurfaceSample {
  double time;  ///< s
  SurfaceLine line;
};

class World;
struct SceneSpec;

/// The surface measure's column width: `column` (m), or for 0 two of the scene's largest grain
/// diameters.
double surfaceColumnOf(const SceneSpec& scene, double column);

/// Samples fitSurface every `every` seconds from `from` on, with columns surfaceColumnOf(scene,
/// column) wide. Checkpoints keep the schedule and the samples.
class SurfaceProbe : public SampledProbe {
 public:
  /// Throws dem::Error naming output.surface_every, _from or _column for a bad value.
  SurfaceProbe(const World& w, double every, double from, double column);
  const std::vector<SurfaceSample>& samples() const { return samples_; }
  /// The mean and standard deviation of the sampled angles (NaN without samples).
  double meanDeg() const;
  double spreadDeg() const;
  std::string stateName() const override { return "surface"; }
  std::vector<std::byte> saveState() const override;
  void restoreState(const std::vector<std::byte>& bytes) override;

 private:
  void sample(const World& w) override;
  double column_;
  std::vector<double> x_, y_;
  std::vector<float> r_;
  std::vector<SurfaceSample> samples_;
};

}  // namespace dem
