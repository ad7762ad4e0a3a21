#pragma once
/// The benchmark scene: N grains with the paper's parameters dropped into a walled box
/// (square base, 16 fcc layers deep), to be settled and then timed.
#include <cstddef>
#include <string>

#include "core/scenes/scene.hpp"

namespace dem {

/// Options of the packing scene.
struct PackingOptions {
  std::size_t particles = 20000;
  double friction = 0.0;         // Coulomb mu between grains and against walls
  double rollingFriction = 0.0;  // rolling friction mu_r, grains and walls (needs friction > 0)
  bool frictionHistory = true;   // false: friction_history = "none" (needs friction > 0)
  double diameter = 0.01;        // m (paper: maize, 10 mm)
  double restitution = 0.5;      // sets mu_n (the paper gives no value)
  double dt = 5e-6;              // s (paper Table 1)
  Dimension dimension = Dimension::Three;
};

/// TOML text of the packing scene (so it goes through the same parser and can be checkpointed).
std::string packingSceneText(const PackingOptions& o);
/// The parsed packing scene.
SceneSpec packingScene(const PackingOptions& o);

}  // namespace dem
