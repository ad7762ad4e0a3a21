// Grain bodies: a 3D grain is a solid sphere, a 2D grain a disk of the scene's thickness.
#include <cmath>
#include <numbers>
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

using namespace dem;
using Catch::Matchers::Contains;

namespace {

// One frictional grain (so the inertia column exists), no gravity.
World oneGrain(int dimension, const std::string& extra, double r) {
  return World(parseScene(fmt::format(R"(
[simulation]
dimension = {}
gravity = [0, 0, 0]
{}
[grain]
density = 2500
friction = 0.5
[[particle]]
position = [0, 0, 0]
radius = {}
)",
                                      dimension, extra, r),
                          "one grain"));
}

}  // namespace

TEST_CASE("a disk has mass rho pi r^2 t and inertia m r^2 / 2, a sphere rho 4/3 pi r^3 and 2/5 m r^2", "[particles]") {
  constexpr double kPi = std::numbers::pi, rho = 2500.0;
  // The radius as the state holds it (fp32); the kernels hold 1/m and 1/I in fp32 too: compared
  // at fp32's resolution.
  const double r = static_cast<double>(0.004f);
  auto check = [&](const World& w, double m, double inertia) {
    const Particles& p = w.particles();
    REQUIRE(p.hasRotation());
    CHECK(static_cast<double>(p.rec[0].invMass) == Approx(1.0 / m).epsilon(1e-7));
    CHECK(static_cast<double>(p.spin[0].invInertia) == Approx(1.0 / inertia).epsilon(1e-7));
  };
  SECTION("2D, the default thickness of 1 m") {
    const double m = rho * kPi * r * r * 1.0;
    check(oneGrain(2, "", r), m, 0.5 * m * r * r);
  }
  SECTION("2D, 5 mm thick") {
    const double m = rho * kPi * r * r * 0.005;
    check(oneGrain(2, "thickness = 0.005", r), m, 0.5 * m * r * r);
  }
  SECTION("3D: a sphere, as before disks existed") {
    const double m = rho * 4.0 / 3.0 * kPi * r * r * r;
    check(oneGrain(3, "", r), m, 0.4 * m * r * r);
  }
  // The body alone: a disk 4/3 r thick weighs what the sphere of its radius does.
  GrainBody disk{GrainBody::Kind::Disk, 4.0 / 3.0 * r};
  CHECK(disk.mass(rho, r) == Approx(sphereMass(rho, r)).epsilon(1e-14));
  CHECK(disk.inertiaFactor() == 0.5);
  CHECK(GrainBody{}.inertiaFactor() == 0.4);
  CHECK(disk.massExponent() == 2);
  CHECK(GrainBody{}.massExponent() == 3);
}

TEST_CASE("simulation.thickness: > 0, and 2D only", "[particles][input]") {
  CHECK_THROWS_WITH(oneGrain(2, "thickness = 0", 0.005),
                    Contains("simulation.thickness") && Contains("must be > 0, got 0"));
  CHECK_THROWS_WITH(oneGrain(2, "thickness = -1", 0.005), Contains("simulation.thickness"));
  CHECK_THROWS_WITH(oneGrain(3, "thickness = 0.01", 0.005),
                    Contains("simulation.thickness") && Contains("0.01") && Contains("2D disks only"));
}

TEST_CASE("2D: the contact time and stable step follow the disk's mass", "[particles]") {
  // The same grain pair and walls-free scene in 3D and in 2D at two thicknesses: t_c grows as
  // sqrt(m), so a 1 m disk (150 sphere masses at r = 5 mm) contacts sqrt(150) times longer.
  auto tc = [](int dim, const std::string& extra) {
    World w(parseScene(fmt::format(R"(
[simulation]
dimension = {}
gravity = [0, 0, 0]
{}
[grain]
restitution = 0.5
[[particle]]
position = [0, 0, 0]
radius = 0.005
[[particle]]
position = [0.02, 0, 0]
radius = 0.005
)",
                                   dim, extra),
                       "pair"));
    return w.timeStep();
  };
  const double r = 0.005, sphere = sphereMass(1000.0, r), disk = 1000.0 * std::numbers::pi * r * r;
  const TimeStepInfo a = tc(3, ""), b = tc(2, ""), c = tc(2, "thickness = 0.01");
  CHECK(b.contactTime / a.contactTime == Approx(std::sqrt(disk / sphere)).epsilon(1e-6));
  CHECK(c.contactTime / b.contactTime == Approx(std::sqrt(0.01)).epsilon(1e-6));
  CHECK(b.dtStable / a.dtStable == Approx(std::sqrt(disk / sphere)).epsilon(1e-6));
  CHECK(b.dtStable == Approx(2.0 * std::sqrt(0.5 * disk / 5.5e5)).epsilon(1e-6));
}
