#include "core/scenes/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace dem {

GrainBody grainBody(const SimulationSpec& s) {
  GrainBody b;
  b.kind = s.dimension == Dimension::Two ? GrainBody::Kind::Disk : GrainBody::Kind::Sphere;
  b.thickness = s.thickness;
  return b;
}

double largestRadius(const EmitterSpec& e) {
  switch (e.sizes) {
    case EmitterSpec::Sizes::One:
      return e.radius;
    case EmitterSpec::Sizes::Uniform:
    case EmitterSpec::Sizes::UniformVolume:
      return e.radiusMax;
    case EmitterSpec::Sizes::Discrete:
      break;
  }
  double r = 0.0;
  for (double v : e.radii) r = std::max(r, v);
  return r;
}

double smallestRadius(const EmitterSpec& e) {
  switch (e.sizes) {
    case EmitterSpec::Sizes::One:
      return e.radius;
    case EmitterSpec::Sizes::Uniform:
    case EmitterSpec::Sizes::UniformVolume:
      return e.radiusMin;
    case EmitterSpec::Sizes::Discrete:
      break;
  }
  double r = std::numeric_limits<double>::infinity();
  for (double v : e.radii) r = std::min(r, v);
  return r;
}

std::optional<FieldProblem> sizeProblem(const EmitterSpec& e) {
  auto bad = [](double r) { return !(std::isfinite(r) && r > 0.0); };
  switch (e.sizes) {
    case EmitterSpec::Sizes::One:
      if (bad(e.radius)) return FieldProblem{"radius", fmt::format("must be > 0, got {}", e.radius)};
      return std::nullopt;
    case EmitterSpec::Sizes::Uniform:
    case EmitterSpec::Sizes::UniformVolume:
      if (bad(e.radiusMin)) return FieldProblem{"radius_min", fmt::format("must be > 0, got {}", e.radiusMin)};
      if (!(std::isfinite(e.radiusMax) && e.radiusMax >= e.radiusMin))
        return FieldProblem{"radius_max", fmt::format("must be >= radius_min = {}, got {}", e.radiusMin, e.radiusMax)};
      return std::nullopt;
    case EmitterSpec::Sizes::Discrete:
      break;
  }
  if (e.radii.empty()) return FieldProblem{"radii", "must list at least one radius"};
  for (std::size_t k = 0; k < e.radii.size(); ++k)
    if (bad(e.radii[k])) return FieldProblem{"radii", fmt::format("radii[{}] must be > 0, got {}", k, e.radii[k])};
  if (e.fractions.size() != e.radii.size())
    return FieldProblem{"fractions", fmt::format("has {} entries for {} radii: give one fraction per radius",
                                                 e.fractions.size(), e.radii.size())};
  double sum = 0.0;
  for (std::size_t k = 0; k < e.fractions.size(); ++k) {
    // A size of fraction 0 is never drawn, yet would set the smallest radius and with it dt.
    if (!(std::isfinite(e.fractions[k]) && e.fractions[k] > 0.0))
      return FieldProblem{"fractions", fmt::format("fractions[{}] must be > 0, got {} (leave the size out instead)", k,
                                                   e.fractions[k])};
    sum += e.fractions[k];
  }
  if (!(std::abs(sum - 1.0) <= 1e-6))
    return FieldProblem{"fractions", fmt::format("sum to {}, not 1 (within 1e-6)", sum)};
  return std::nullopt;
}

double largestRadius(const SceneSpec& s) {
  double r = 0.0;
  for (const EmitterSpec& e : s.emitters) r = std::max(r, largestRadius(e));
  for (const ParticleInit& p : s.particles) r = std::max(r, static_cast<double>(p.radius));
  return r;
}

bool hasFriction(const SceneSpec& s) {
  if (s.grain.friction > 0.0) return true;
  for (const Wall& w : s.walls)
    if (w.material.friction > 0.0) return true;
  return false;
}

double smallestRadius(const SceneSpec& s) {
  double r = std::numeric_limits<double>::infinity();
  for (const EmitterSpec& e : s.emitters) r = std::min(r, smallestRadius(e));
  for (const ParticleInit& p : s.particles) r = std::min(r, static_cast<double>(p.radius));
  return r;
}

}  // namespace dem
