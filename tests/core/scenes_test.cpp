// Every shipped scene loads, validates and picks the effects its parameters call for.
#include <filesystem>

#include <catch2/catch.hpp>

#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

using namespace dem;

TEST_CASE("every scene in assets/scenes loads and builds a world", "[scene]") {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(DEM_SOURCE_DIR) + "/assets/scenes")) {
    if (entry.path().extension() != ".toml") continue;
    INFO(entry.path().string());
    SceneSpec s = loadScene(entry.path().string());
    World w(s);
    CHECK(w.plannedParticles() > 0);
    CHECK(w.timeStep().dt < w.timeStep().dtStable);
    // The paper's scenes are frictionless: no rotation columns, no history.
    CHECK(w.effects().has(Effect::Friction) == (s.grain.friction > 0.0));
    CHECK(w.particles().hasRotation() == (s.grain.friction > 0.0));
    CHECK(w.effects().has(Effect::Planar2D) == (s.simulation.dimension == Dimension::Two));
    ++count;
  }
  CHECK(count >= 5);
}
