// The energy account (World::energies, series.csv) against what mechanics says it must be:
// springs that hold the impact's energy at its peak, a bounce that loses 1 - e^2 of it, a
// wall's work from the impulse it gave, an outlet that takes away what its grains carried,
// and EnergyWatch's warning when a step too coarse creates energy.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/analysis/energy.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"
#include "support/helpers.hpp"

using namespace dem;
using Catch::Matchers::Contains;

namespace {

World make(const std::string& toml) { return World(parseScene(toml, "energy")); }

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

double massOf(const World& w, std::size_t i) { return 1.0 / static_cast<double>(w.particles().rec[i].invMass); }

/// Two equal grains (r 5 mm, 1000 kg/m^3) meeting head-on at 1 m/s, no gravity, a contact
/// phase that dt does not divide (the gap 0.2 mm is not a whole number of steps).
std::string impact(const std::string& grain, double dtSafety) {
  return fmt::format(
      "[simulation]\ngravity = [0, 0, 0]\ndt_safety = {}\n[grain]\n{}\n"
      "[[particle]]\nposition = [0, 0, 0]\nvelocity = [0.5, 0, 0]\nradius = 0.005\n"
      "[[particle]]\nposition = [0.0102, 0, 0]\nvelocity = [-0.5, 0, 0]\nradius = 0.005\n",
      dtSafety, grain);
}

}  // namespace

TEST_CASE("energy: an elastic impact's springs hold its energy at the peak, the account within (pi dt / t_c)^2 / 4",
          "[energy]") {
  // Restitution 1: the account's dissipated share is the integrator's error alone. At the peak
  // of a head-on impact of equal grains both are at rest: the springs hold all of it.
  for (const char* grain : {"kn = 5.5e5\nrestitution = 1.0",
                            "model = \"hertz_mindlin\"\nyoung_modulus = 5e7\npoisson_ratio = 0.3\nrestitution = 1.0"}) {
    for (double safety : {0.02, 0.05}) {
      INFO(grain << ", dt = " << safety << " t_c");
      World w = make(impact(grain, safety));
      const double e0 = w.energies().kinetic;
      REQUIRE(e0 == Approx(2 * 0.5 * massOf(w, 0) * 0.25).epsilon(1e-6));
      double peak = 0.0, worst = 0.0;
      // The 0.2 mm gap closes in 0.2 ms; then the contact, and as long again apart.
      const auto steps = static_cast<int>(std::ceil((0.0002 + 2.0 * w.timeStep().contactTime) / w.timeStep().dt));
      for (int k = 0; k < steps; ++k) {
        w.step();
        const EnergyBudget b = w.energies();
        peak = std::max(peak, b.elastic);
        worst = std::max(worst, std::abs(b.dissipated()));
      }
      CHECK(peak > 0.97 * e0);  // the step nearest the peak: within (pi safety)^2 / 2 of it
      CHECK(peak < 1.002 * e0);
      // At the step points velocity Verlet's energy is off by about (omega dt)^2 / 8 of the
      // contact's, omega dt = pi dt / t_c: 0.05 % at t_c / 50, 0.3 % at t_c / 20 (measured
      // up to twice that); it returns when the grains part.
      const double bound = std::pow(std::numbers::pi * safety, 2) / 4.0;
      CHECK(worst < bound * e0);
      CHECK(w.energies().elastic == 0.0);  // apart again
      CHECK(std::abs(w.energies().dissipated()) < 2e-3 * e0);
    }
  }
}

TEST_CASE("energy: a damped impact dissipates 1 - e^2 of its energy, at a phase dt does not divide", "[energy]") {
  // e = 0.5: 3/4 of the kinetic energy goes to the dashpot; the scheme is first order in the
  // contact's start and end within a step (a few per cent at t_c / 50), so 3 %.
  World w = make(impact("kn = 5.5e5\nrestitution = 0.5", 0.02));
  const double e0 = w.energies().kinetic;
  double highest = 0.0;
  bool falls = false;
  for (int k = 0; k < 200; ++k) {
    w.step();
    const double d = w.energies().dissipated();
    falls = falls || d < highest - 1e-3 * e0;
    highest = std::max(highest, d);
  }
  CHECK_FALSE(falls);
  CHECK(w.energies().dissipated() == Approx(0.75 * e0).epsilon(0.03));
  CHECK(w.energies().kinetic == Approx(0.25 * e0).epsilon(0.1));
}

TEST_CASE("energy: a rising floor's work is its speed times the impulse it gave", "[energy]") {
  // A grain at rest on a floor that rises at V: the floor's force integrates to
  // m (v_end - v_0) + m g T (the grain's momentum and gravity's impulse), so its work is
  // V m (v_end + g T) whatever the contact dissipated on the way (e = 0.3: it bounces first).
  const double V = 0.1, T = 0.3;
  World w = make(fmt::format(
      "[simulation]\ndt_safety = 0.02\n[grain]\nkn = 5.5e5\nrestitution = 0.3\n[walls]\nkn = 5.5e5\nrestitution = 0.3\n"
      "[[wall]]\ntype = \"plane\"\nname = \"lift\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\nvelocity = [0, {}, 0]\n"
      "[[particle]]\nposition = [0, 0.005, 0]\nradius = 0.005\n",
      V));
  const double m = massOf(w, 0), g = 9.81;
  const double t0 = w.time();
  while (w.time() < T) w.step();
  const EnergyBudget b = w.energies();
  const double expected = V * m * (w.particles().vy[0] + g * (w.time() - t0));
  CHECK(b.wallWork == Approx(expected).epsilon(0.005));
  // Lifted by V T, carried at V: what the floor did went to height, motion and the dashpot.
  CHECK(w.particles().py(0) == Approx(0.005 + V * w.time()).margin(2e-4));
  CHECK(b.dissipated() > 0.0);
  CHECK(b.dissipated() < 0.6 * m * V * V);  // at most the impact's 1/2 m V^2 (1 - e^2), and the bounces'
}

TEST_CASE("energy: the outlet takes away what its grains carried, free fall keeps the account", "[energy]") {
  // A column of grains falling through an outlet with no contacts: velocity Verlet is exact for
  // a constant force, so the dissipated share stays at rounding while the outlet removes them.
  // dt = 2e-5 s: under the pairs' stable limit (4.4e-5 s), which holds whether they touch or not.
  World w = make(
      "[simulation]\ndt = 2e-5\n[grain]\nkn = 5.5e5\nrestitution = 0.5\n"
      "[outlet]\ny = 0.0\nremove_below = -0.05\n"
      "[[particle]]\nposition = [0, 0.02, 0]\nradius = 0.005\n"
      "[[particle]]\nposition = [0, 0.05, 0]\nradius = 0.005\n"
      "[[particle]]\nposition = [0, 0.08, 0]\nvelocity = [0, 1, 0]\nradius = 0.005\n");
  const double start = w.energies().inserted;
  double worst = 0.0;
  while (w.time() < 0.4) {
    w.step();
    worst = std::max(worst, std::abs(w.energies().dissipated()));
  }
  const EnergyBudget b = w.energies();
  CHECK(w.grainCount() == 0);
  CHECK(b.inserted == start);
  CHECK(b.kinetic == 0.0);
  CHECK(b.removed < start);  // they fell: potential became motion, taken away at y < -0.05
  CHECK(worst < 1e-12 * std::abs(start) + 1e-15);
}

TEST_CASE("energy: a drum's shell lifts its grains: the work shows, nothing is created", "[energy]") {
  // Grains in a turning drum with friction: the shell's work is what lifts and tumbles them,
  // and every bit of it ends dissipated or held; the dissipated share never falls.
  World w = make(
      "[simulation]\ngravity = [0, -9.81, 0]\ndt_safety = 0.05\n[grain]\nkn = 2e5\nrestitution = 0.5\nfriction = 0.5\n"
      "[walls]\nkn = 2e5\nrestitution = 0.5\nfriction = 0.5\n"
      "[[wall]]\ntype = \"cylinder\"\nname = \"drum\"\na = [0, 0, -0.02]\nb = [0, 0, 0.02]\nradius = 0.05\ninside = "
      "true\n"
      "angular_velocity = [0, 0, 3]\n"
      "[[wall]]\ntype = \"plane\"\nname = \"front\"\npoint = [0, 0, -0.02]\nnormal = [0, 0, 1]\nangular_velocity = [0, "
      "0, 3]\n"
      "[[wall]]\ntype = \"plane\"\nname = \"back\"\npoint = [0, 0, 0.02]\nnormal = [0, 0, -1]\nangular_velocity = [0, "
      "0, 3]\n"
      "[[emitter]]\nmin = [-0.03, -0.03, -0.015]\nmax = [0.03, 0.0, 0.015]\nradius = 0.004\n");
  REQUIRE(w.grainCount() > 20);
  double highest = 0.0, fall = 0.0;
  while (w.time() < 0.5) {
    for (int k = 0; k < 50; ++k) w.step();
    const double d = w.energies().dissipated();
    highest = std::max(highest, d);
    fall = std::max(fall, highest - d);
  }
  const EnergyBudget b = w.energies();
  CHECK(b.wallWork > 0.0);
  CHECK(fall <= 1e-3 * (b.wallWork + highest));
  CHECK(b.dissipated() > 0.0);
}

TEST_CASE("energy: EnergyWatch warns once when the account creates energy, naming the share", "[energy]") {
  EnergyWatch watch;
  EnergyBudget b;
  b.inserted = 1.0;
  b.kinetic = 1.0;
  CHECK_FALSE(watch.observe(0.0, b));
  b.kinetic = 0.5;
  b.elastic = 0.1;  // 0.4 J dissipated
  CHECK_FALSE(watch.observe(0.1, b));
  b.kinetic = 0.505;  // 0.005 J created: 0.36 % of the 1.4 J that moved
  CHECK_FALSE(watch.observe(0.2, b));
  b.kinetic = 0.6;  // 0.1 J created: 7.1 %
  const auto warning = watch.observe(0.3, b);
  REQUIRE(warning);
  CHECK_THAT(*warning, Contains("0.1 J created by t = 0.3 s") && Contains("7.1 %") && Contains("simulation.dt"));
  CHECK(watch.createdShare() == Approx(0.1 / 1.4));
  b.kinetic = 0.9;
  CHECK_FALSE(watch.observe(0.4, b));  // once a run
}

TEST_CASE("energy: dem run writes the account and warns when a coarse step creates energy", "[energy][app]") {
  const std::string dir = dem::test::scratchDir("energy-run");
  const std::string scene = dir + "/impact.toml";
  { std::ofstream(scene) << impact("kn = 5.5e5\nrestitution = 0.5", 0.1) << "[output]\nseries_every = 0.0005\n"; }
  // At 0.92 of the stable limit (4.4e-5 s: the damped limit is lower) the impact gains energy.
  dem::test::RunResult coarse = dem::test::runDem("run " + scene + " --out " + dir + "/coarse --until 0.005 --dt 4e-5");
  CHECK(coarse.exitCode == 0);
  CHECK_THAT(coarse.output, Contains("warning: energy balance:") && Contains("J created by t ="));
  dem::test::RunResult fine = dem::test::runDem("run " + scene + " --out " + dir + "/fine --until 0.005");
  CHECK(fine.exitCode == 0);
  CHECK_THAT(fine.output, !Contains("energy balance"));
  const std::string series = readFile(dir + "/fine/series.csv");
  CHECK_THAT(
      series,
      Contains(
          "potential_energy_J,elastic_energy_J,wall_work_J,inserted_energy_J,removed_energy_J,dissipated_energy_J"));
  CHECK_THAT(readFile(dir + "/fine/run.json"), Contains("\"energy_created_share\": 0,"));
}
