// Emitters: the scene's seed drives the fill's random draws.
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

using namespace dem;
using Catch::Matchers::Contains;

namespace {

// A box of grains, no walls and no gravity: the fill as placed, nothing moves it.
std::string fillScene(const std::string& simulation, const std::string& emitter) {
  return fmt::format(R"(
[simulation]
gravity = [0, 0, 0]
{}
[[emitter]]
min = [0, 0, 0]
max = [0.1, 0.1, 0.1]
spacing = 1.1
jitter = 0.05
{}
)", simulation, emitter);
}

World fill(const std::string& simulation, const std::string& emitter = "radius = 0.005") {
  return World(parseScene(fillScene(simulation, emitter), "fill"));
}

}  // namespace

TEST_CASE("simulation.seed: 0 is the default fill, another seed another fill of as many grains", "[emitters]") {
  World none = fill(""), zero = fill("seed = 0"), one = fill("seed = 1"), big = fill("seed = 9223372036854775807");
  REQUIRE(none.particles().size() > 500);
  CHECK(zero.stateHash() == none.stateHash());
  CHECK(one.stateHash() != none.stateHash());
  CHECK(big.stateHash() != one.stateHash());
  // The jitter moves grains, it does not remove sites: every seed fills every site.
  CHECK(one.particles().size() == none.particles().size());
  CHECK(big.particles().size() == none.particles().size());
  // The same seed, the same fill.
  CHECK(fill("seed = 1").stateHash() == one.stateHash());
}

TEST_CASE("simulation.seed must be a non-negative integer", "[emitters][input]") {
  auto parse = [](const std::string& sim) { return parseScene(fillScene(sim, "radius = 0.005"), "fill"); };
  CHECK_THROWS_WITH(parse("seed = -1"), Contains("simulation.seed") && Contains("must be >= 0, got -1"));
  CHECK_THROWS_WITH(parse("seed = 1.5"), Contains("simulation.seed") && Contains("non-negative integer"));
  CHECK_THROWS_WITH(parse("seed = \"a\""), Contains("simulation.seed"));
  CHECK(parse("seed = 42").simulation.seed == 42u);
}
