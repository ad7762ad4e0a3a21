// The free-surface measure: a bed cut at a known angle gives that angle (grains in flight and
// the walls' curl left out), the probe's state survives a checkpoint, and bad fields are
// refused by name.
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "core/analysis/surface.hpp"
#include "core/error.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

using namespace dem;

namespace {

// A bed of grains (r = 1 mm) on a square lattice of pitch 2 mm over x in [-0.1, 0.1], every
// site under the line y = tan(angle) x, and in a band 20 mm wide of each end the bed rising
// steeply (the drum's wall), plus `flying` grains well above the surface.
struct Bed {
  std::vector<double> x, y;
  std::vector<float> r;
  Bed(double angleDeg, int flying) {
    const double t = std::tan(angleDeg * M_PI / 180.0), pitch = 0.002;
    for (double px = -0.1; px <= 0.1 + 1e-12; px += pitch) {
      const double wallRise = std::max(0.0, std::abs(px) - 0.08) * 3.0;
      for (double py = -0.15; py <= t * px + wallRise - 0.001; py += pitch) add(px, py);
    }
    for (int k = 0; k < flying; ++k) add(-0.05 + 0.02 * k, t * (-0.05 + 0.02 * k) + 0.05);
  }
  void add(double px, double py) {
    x.push_back(px);
    y.push_back(py);
    r.push_back(0.001f);
  }
};

}  // namespace

TEST_CASE("a bed cut at a known angle gives that angle within a degree", "[surface]") {
  for (double angle : {0.0, 20.0, 35.0, -25.0, 45.0}) {
    for (int flying : {0, 3}) {
      Bed bed(angle, flying);
      const SurfaceLine line = fitSurface(bed.x, bed.y, bed.r, 0.016);
      INFO("angle " << angle << ", " << flying << " grains in flight: fitted " << line.angleDeg << " over "
                    << line.columns << " columns");
      CHECK(line.columns >= 5);
      // Each column's top is its highest lattice row under the line: within a pitch of it.
      CHECK(line.angleDeg == Approx(angle).margin(1.0));
    }
  }
  // Too few columns: no angle.
  Bed one(10.0, 0);
  std::vector<double> x(one.x.begin(), one.x.begin() + 3), y(one.y.begin(), one.y.begin() + 3);
  std::vector<float> r(one.r.begin(), one.r.begin() + 3);
  CHECK(std::isnan(fitSurface(x, y, r, 0.016).angleDeg));
}

TEST_CASE("the surface probe samples on its schedule and its state survives a checkpoint", "[surface][checkpoint]") {
  const std::string text = R"(
[simulation]
until = 0.3
[grain]
restitution = 0.5
friction = 0.5
[[wall]]
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[wall]]
type = "plane"
point = [-0.05, 0, 0]
normal = [1, 0, 0]
[[wall]]
type = "plane"
point = [0.05, 0, 0]
normal = [-1, 0, 0]
[[wall]]
type = "plane"
point = [0, 0, -0.01]
normal = [0, 0, 1]
[[wall]]
type = "plane"
point = [0, 0, 0.01]
normal = [0, 0, -1]
[[emitter]]
min = [-0.05, 0.0, -0.01]
max = [0.0, 0.06, 0.01]
radius = 0.003
[output]
measures = true
surface_every = 0.05
surface_from = 0.1
)";
  World w(parseScene(text, "slump"));
  SurfaceProbe probe(w, 0.05, 0.1, 0.0);
  w.addProbe(probe);
  w.advanceTo(0.3);
  w.removeProbe(probe);
  REQUIRE(probe.samples().size() == 5);  // 0.1, 0.15, ..., 0.3
  CHECK(probe.samples().front().time == Approx(0.1).margin(w.timeStep().dt));
  // A column slumping to the right: while it slumps its surface falls towards +x (by 0.3 s
  // spheres without rolling resistance have spread flat).
  double steepest = 0.0;
  for (const SurfaceSample& q : probe.samples()) steepest = std::min(steepest, q.line.angleDeg);
  CHECK(steepest < -10.0);
  SurfaceProbe copy(w, 0.05, 0.1, 0.0);
  copy.restoreState(probe.saveState());
  REQUIRE(copy.samples().size() == probe.samples().size());
  for (std::size_t k = 0; k < copy.samples().size(); ++k) {
    CHECK(copy.samples()[k].time == probe.samples()[k].time);
    CHECK(copy.samples()[k].line.angleDeg == probe.samples()[k].line.angleDeg);
  }
  CHECK(copy.meanDeg() == probe.meanDeg());
  std::vector<std::byte> cut = probe.saveState();
  cut.resize(cut.size() - 3);
  CHECK_THROWS_WITH(copy.restoreState(cut), Catch::Contains("surface measure"));
}

TEST_CASE("surface fields are refused by name", "[surface][input]") {
  const std::string base = "[[particle]]\nposition = [0, 0, 0]\nradius = 0.003\n[output]\n";
  CHECK_THROWS_WITH(parseScene(base + "surface_every = 0.1\n", "s"),
                    Catch::Contains("output.surface_every") && Catch::Contains("measures = true"));
  CHECK_THROWS_WITH(parseScene(base + "measures = true\nsurface_every = -1\n", "s"),
                    Catch::Contains("surface_every") && Catch::Contains("-1"));
  World w(parseScene(base + "measures = true\n", "s"));
  CHECK_THROWS_WITH(SurfaceProbe(w, 0.0, 0.0, 0.0), Catch::Contains("output.surface_every"));
}
