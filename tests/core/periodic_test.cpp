// Periodic boundaries: a grain leaves at one end and comes back at the other; a collision
// across the seam is the collision away from it (friction, history carried through rebuilds
// while the pair straddles the seam); a periodic gas conserves momentum, keeps every grain in
// the period and gives the same bits for any thread count and through a restart; bad periods
// are refused by name.
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"
#include "support/helpers.hpp"

using namespace dem;

namespace {

// Two frictional grains (r = 4 mm) meeting obliquely at `at` on x, each 0.5 m/s along x
// towards the other and offset by `side` in y: a glancing contact that spins them. A skin of
// 0.1 mm rebuilds the list every few steps of the contact, so the tangential slip is carried
// through rebuilds.
std::string glancingPair(double at, const std::string& periodic) {
  const double r = 0.004, gap = 0.0005, side = 0.003;
  const double xa = at - r - gap, xb = at + r + gap;
  return fmt::format(R"(
[simulation]
gravity = [0, 0, 0]
skin = 0.0001
{}
[grain]
friction = 0.5
restitution = 0.6
[[particle]]
position = [{}, {}, 0]
velocity = [0.5, 0, 0]
radius = {}
[[particle]]
position = [{}, {}, 0]
velocity = [-0.5, 0, 0]
radius = {}
)",
                     periodic, xa, -0.5 * side, r, xb, 0.5 * side, r);
}

// The grain of id `id`'s storage index.
std::size_t indexOf(const Particles& p, std::uint32_t id) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  FAIL("no grain " << id);
  return 0;
}

// n grains on a jittered lattice filling the periodic cube [0, L)^3 (a cell of L / m each, the
// grains a radius inside it), with random velocities of zero sum.
std::string periodicGas(int m, double L, double radius, double friction, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = L / m;
  std::string body;
  std::vector<std::array<double, 6>> g;
  double sum[3] = {0, 0, 0};
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) {
        const double room = 0.5 * h - radius;
        std::array<double, 6> q = {(i + 0.5) * h + 0.9 * room * u(rng),
                                   (j + 0.5) * h + 0.9 * room * u(rng),
                                   (k + 0.5) * h + 0.9 * room * u(rng),
                                   u(rng),
                                   u(rng),
                                   u(rng)};
        for (int a = 0; a < 3; ++a) sum[a] += q[3 + a];
        g.push_back(q);
      }
  for (auto& q : g) {
    for (int a = 0; a < 3; ++a) q[3 + a] -= sum[a] / static_cast<double>(g.size());
    body += fmt::format("[[particle]]\nposition = [{}, {}, {}]\nvelocity = [{}, {}, {}]\nradius = {}\n", q[0], q[1],
                        q[2], q[3], q[4], q[5], radius);
  }
  return fmt::format(R"(
[simulation]
gravity = [0, 0, 0]
periodic_x = [0, {0}]
periodic_y = [0, {0}]
periodic_z = [0, {0}]
[grain]
friction = {1}
restitution = 0.8
{2})",
                     L, friction, body);
}

}  // namespace

TEST_CASE("a grain leaving at one end of a period comes back at the other", "[periodic]") {
  World w(parseScene(R"(
[simulation]
gravity = [0, 0, 0]
periodic_x = [0, 0.1]
[[particle]]
position = [0.09, 0.02, 0.03]
velocity = [1.0, 0, 0]
radius = 0.004
[[particle]]
position = [0.05, 0.08, 0.03]
velocity = [-0.3, 0, 0]
radius = 0.004
)",
                     "drift"));
  w.advanceTo(0.25);
  const Particles& p = w.particles();
  const std::size_t a = indexOf(p, 0), b = indexOf(p, 1);
  // 0.09 + 0.25 = 0.34, i.e. 0.04 after three periods; 0.05 - 0.075 = -0.025, i.e. 0.075.
  const double t = w.time();
  CHECK(p.px(a) == Approx(std::fmod(0.09 + 1.0 * t, 0.1)).margin(1e-9));
  CHECK(p.px(b) == Approx(std::fmod(0.05 - 0.3 * t + 0.1, 0.1)).margin(1e-9));
  for (std::size_t i : {a, b}) {
    CHECK(p.px(i) >= 0.0);
    CHECK(p.px(i) < 0.1);
  }
  CHECK(p.vx[a] == 1.0);
  CHECK(p.py(a) == Approx(0.02).margin(1e-12));
}

TEST_CASE("a glancing frictional collision across the seam is the collision away from it", "[periodic]") {
  // The pair meeting at the seam of a period [-0.05, 0.05) (the grains start at either end, 0.1 m
  // apart as stored), in the middle of the same period, and in free space.
  World seam(parseScene(glancingPair(0.05, "periodic_x = [-0.05, 0.05]"), "seam"));
  World middle(parseScene(glancingPair(0.0, "periodic_x = [-0.05, 0.05]"), "middle"));
  World free(parseScene(glancingPair(0.0, ""), "free"));
  for (World* w : {&seam, &middle, &free}) w->advanceTo(0.01);
  REQUIRE(seam.steps() == free.steps());
  CHECK(seam.rebuilds() > 20);  // every few steps of the contact
  const Particles& s = seam.particles();
  const Particles& m = middle.particles();
  const Particles& f = free.particles();
  for (std::uint32_t id : {0u, 1u}) {
    const std::size_t k = indexOf(s, id), c = indexOf(m, id), i = indexOf(f, id);
    INFO("grain " << id);
    // Bounced (restitution 0.6 along the line of centres), and spun by friction.
    CHECK(std::abs(f.vx[i]) < 0.5);
    CHECK(std::abs(f.spin[i].wz) > 1.0f);
    // At the seam and away from it in the period: the same integer differences, the same bits.
    CHECK(s.vx[k] == m.vx[c]);
    CHECK(s.vy[k] == m.vy[c]);
    CHECK(s.spin[k].wz == m.spin[c].wz);
    // Against free space, to fp32 rounding: the periodic axis's quantum is period / 2^32, not
    // the free frame's power of two. This glancing contact is sensitive: moving a grain 1e-9 m
    // at the start (about the fp32 rounding of the 1 cm centre distance) changes vy by 1e-5 of
    // it and the spin by 1e-4.
    CHECK(s.vx[k] == Approx(f.vx[i]).margin(2e-5));
    CHECK(s.vy[k] == Approx(f.vy[i]).margin(2e-5));
    CHECK(static_cast<double>(s.spin[k].wz) == Approx(static_cast<double>(f.spin[i].wz)).epsilon(5e-4));
    // Where the free pair is, the periodic one is too, 0.05 m on and wrapped into the period.
    double x = f.px(i) + 0.05;
    x -= 0.1 * std::floor((x + 0.05) / 0.1);
    CHECK(s.px(k) == Approx(x).margin(1e-7));
    CHECK(s.py(k) == Approx(f.py(i)).margin(1e-7));
  }
}

TEST_CASE("a periodic gas conserves momentum, stays in its box, and runs the same on 1 and 2 threads",
          "[periodic][threads]") {
  // 19^3 = 6859 grains (two threads are used), friction 0.5, in a cube periodic on every axis.
  const std::string text = periodicGas(19, 0.19, 0.003, 0.5, 7);
  std::uint64_t hash[2];
  for (int t = 1; t <= 2; ++t) {
    World w(parseScene(text, "gas"));
    w.setThreads(t);
    REQUIRE(w.threadsUsed() == t);
    const double e0 = w.diagnostics().kineticEnergy;
    for (int k = 0; k < 2000; ++k) w.step();
    hash[t - 1] = w.stateHash();
    const Particles& p = w.particles();
    double momentum[3] = {0, 0, 0}, scale = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double m = 1.0 / static_cast<double>(p.rec[i].invMass);
      const double v[3] = {p.vx[i], p.vy[i], p.vz[i]};
      for (int a = 0; a < 3; ++a) momentum[a] += m * v[a];
      scale += m * std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      for (double x : {p.px(i), p.py(i), p.pz(i)}) {
        CHECK(x >= 0.0);
        CHECK(x < 0.19);
      }
    }
    INFO(t << " threads: momentum " << momentum[0] << ", " << momentum[1] << ", " << momentum[2] << " of " << scale);
    for (double m : momentum) CHECK(std::abs(m) < 1e-6 * scale);
    // The gas cools (restitution 0.8, friction): collisions happened, many across the seams.
    CHECK(w.diagnostics().kineticEnergy < 0.97 * e0);
  }
  CHECK(hash[0] == hash[1]);
}

TEST_CASE("a periodic run restarts from its checkpoint bit for bit", "[periodic][checkpoint]") {
  const std::string text = periodicGas(8, 0.08, 0.003, 0.5, 3);
  const std::string dir = dem::test::scratchDir("periodic-checkpoint");
  World straight(parseScene(text, "gas"));
  for (int k = 0; k < 300; ++k) straight.step();
  World first(parseScene(text, "gas"));
  for (int k = 0; k < 150; ++k) first.step();
  first.writeCheckpoint(dir + "/gas.bin");
  World resumed = World::readCheckpoint(dir + "/gas.bin");
  CHECK(resumed.stateHash() == first.stateHash());
  for (int k = 0; k < 150; ++k) resumed.step();
  CHECK(resumed.stateHash() == straight.stateHash());
}

TEST_CASE("periods too short, inverted or on a 2D scene's depth are refused by name", "[periodic][input]") {
  const std::string pair = R"(
[grain]
[[particle]]
position = [0.01, 0, 0]
radius = 0.005
)";
  // Cutoff 2 r + skin = 0.01 + 0.002 = 0.012 m: a period of 0.02 m is below twice it, 0.03 m is not.
  CHECK_THROWS_WITH(World(parseScene("[simulation]\nperiodic_x = [0, 0.02]\n" + pair, "short")),
                    Catch::Contains("simulation.periodic_x") && Catch::Contains("twice the neighbour cutoff"));
  CHECK_THROWS_WITH(parseScene("[simulation]\nperiodic_y = [0.1, 0.0]\n" + pair, "inverted"),
                    Catch::Contains("simulation.periodic_y") && Catch::Contains("hi must exceed lo"));
  CHECK_THROWS_WITH(parseScene("[simulation]\ndimension = 2\nperiodic_z = [-1, 1]\n" + pair, "flat"),
                    Catch::Contains("simulation.periodic_z") && Catch::Contains("2D"));
  CHECK_THROWS_WITH(parseScene("[simulation]\nperiodic_x = [0]\n" + pair, "one number"),
                    Catch::Contains("simulation.periodic_x") && Catch::Contains("2 numbers"));
  CHECK_THROWS_WITH(parseScene("[simulation]\nperiodic_w = [0, 1]\n" + pair, "axis"),
                    Catch::Contains("simulation.periodic_w") && Catch::Contains("unknown field"));
  CHECK_NOTHROW(World(parseScene("[simulation]\nperiodic_x = [0, 0.03]\n" + pair, "long enough")));
}
