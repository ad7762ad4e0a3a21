/// libFuzzer target: bytes as a TOML scene. Parsing and World set-up must either succeed or
/// throw dem::Error, and the world must then step (tests/fuzz/step_briefly.hpp); a crash, a
/// sanitizer report or a hang is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "core/scenario/emitters.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"
#include "step_briefly.hpp"

namespace {

// Grains a fuzzed World may place, and lattice sites its emitters may test against the walls
// (every site of a batch where walls exclude most of them, whatever per_batch caps): set-up of a
// few thousand grains takes milliseconds; the parser and World::setup accept up to kMaxGrains
// and kMaxSites, far too slow for a fuzz input.
constexpr double kFuzzMaxGrains = 5000;
constexpr double kFuzzMaxSites = 100000;

// Upper bounds on the grains the scene places and on the sites it tests, from the spec alone
// (before World places any).
bool smallEnough(const dem::SceneSpec& spec) {
  const bool planar = spec.simulation.dimension == dem::Dimension::Two;
  double n = static_cast<double>(spec.particles.size()), tested = 0.0;
  for (const dem::EmitterSpec& em : spec.emitters) {
    if (dem::sizeProblem(em) || !(em.spacing >= 1.0) || em.batches < 1) continue;  // setup refuses these
    n += dem::Emitters::grainBound(em, planar);
    tested += dem::Emitters::latticeSites(em, planar) * em.batches;
  }
  return n <= kFuzzMaxGrains && tested <= kFuzzMaxSites;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    dem::SceneSpec spec = dem::parseScene(text, "<fuzz>");
    if (!smallEnough(spec)) return 0;
    dem::World world(std::move(spec));
    dem::fuzz::stepBriefly(world);
  } catch (const dem::Error&) {
    // A refusal by name is the expected outcome for most inputs.
  }
  return 0;
}
