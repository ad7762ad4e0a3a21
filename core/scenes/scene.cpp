#include "core/scenes/scene.hpp"

#include <algorithm>
#include <limits>

namespace dem {

GrainBody grainBody(const SimulationSpec& s) {
  GrainBody b;
  b.kind = s.dimension == Dimension::Two ? GrainBody::Kind::Disk : GrainBody::Kind::Sphere;
  b.thickness = s.thickness;
  return b;
}

double largestRadius(const SceneSpec& s) {
  double r = 0.0;
  for (const EmitterSpec& e : s.emitters) r = std::max(r, e.radius);
  for (const ParticleInit& p : s.particles) r = std::max(r, static_cast<double>(p.radius));
  return r;
}

double smallestRadius(const SceneSpec& s) {
  double r = std::numeric_limits<double>::infinity();
  for (const EmitterSpec& e : s.emitters) r = std::min(r, e.radius);
  for (const ParticleInit& p : s.particles) r = std::min(r, static_cast<double>(p.radius));
  return r;
}

}  // namespace dem
