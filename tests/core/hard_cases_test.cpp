// Hard cases a user could plausibly write: each scene states its pass criterion (no NaN, energy
// bounded by the work put in, overlap bounded, or the expected refusal or warning by name).
// Each runs in under half a second (the 1e5-step resting bed: 0.17 s), so all are in the suite.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"
#include "support/helpers.hpp"

using namespace dem;
using Catch::Matchers::Contains;

namespace {

World make(const std::string& toml) { return World(parseScene(toml, "hard")); }

double massOf(const Particles& p, std::size_t i) { return 1.0 / static_cast<double>(p.rec[i].invMass); }

/// Kinetic plus gravitational potential energy (J), -sum m g . x: what a passive scene can
/// only lose (spring energy stored in contacts is not counted, so it is a lower bound of the
/// total while contacts are compressed).
double mechanicalEnergy(const World& w) {
  const Particles& p = w.particles();
  const Eigen::Vector3d& g = w.spec().simulation.gravity;
  double e = w.diagnostics().kineticEnergy;
  for (std::size_t i = 0; i < p.size(); ++i) e -= massOf(p, i) * (g.x() * p.px(i) + g.y() * p.py(i) + g.z() * p.pz(i));
  return e;
}

/// What a run saw: the largest overlap, mechanical energy and kinetic energy, and whether a
/// step reported a non-finite state.
struct Run {
  double maxOverlap = 0.0, maxEnergy = -1e300, maxKinetic = 0.0;
  bool nonFinite = false;
  std::uint64_t steps = 0;
};

/// Steps w for `steps` steps (stopping at a non-finite state) and records the extremes; every
/// position and velocity is checked finite at the end.
Run advance(World& w, std::uint64_t steps) {
  Run r;
  for (std::uint64_t k = 0; k < steps; ++k) {
    if (any(w.step(), StepStatus::NonFinite)) {
      r.nonFinite = true;
      break;
    }
    ++r.steps;
    Diagnostics d = w.diagnostics();
    r.maxOverlap = std::max(r.maxOverlap, d.maxOverlap);
    r.maxKinetic = std::max(r.maxKinetic, d.kineticEnergy);
    r.maxEnergy = std::max(r.maxEnergy, mechanicalEnergy(w));
  }
  const Particles& p = w.particles();
  for (std::size_t i = 0; i < p.size() && !r.nonFinite; ++i)
    r.nonFinite = !std::isfinite(p.px(i) + p.py(i) + p.pz(i) + p.vx[i] + p.vy[i] + p.vz[i]);
  return r;
}

/// Steps until time t.
Run advanceFor(World& w, double t) { return advance(w, static_cast<std::uint64_t>(std::ceil(t / w.timeStep().dt))); }

bool warned(const World& w, const std::string& what) {
  return std::any_of(w.warnings().begin(), w.warnings().end(),
                     [&](const std::string& s) { return s.find(what) != std::string::npos; });
}

const char* kFloor = "[[wall]]\ntype = \"plane\"\nname = \"floor\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n";
// A box of side walls around x, z in [0, 0.05].
const char* kSides =
    "[[wall]]\ntype = \"plane\"\nname = \"left\"\npoint = [0, 0, 0]\nnormal = [1, 0, 0]\n"
    "[[wall]]\ntype = \"plane\"\nname = \"right\"\npoint = [0.05, 0, 0]\nnormal = [-1, 0, 0]\n"
    "[[wall]]\ntype = \"plane\"\nname = \"back\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\n"
    "[[wall]]\ntype = \"plane\"\nname = \"front\"\npoint = [0, 0, 0.05]\nnormal = [0, 0, -1]\n";
// A bed at rest from the start: columns of 5 mm grains on a cubic lattice, each touching the one
// below and the floor (measured: kinetic energy ~1e-13 J over 0.2 s). An fcc bed in this box
// rearranges for ~0.2 s first (kinetic energy up to 3e-4 J at 0.05 s), too long for the suite.
const char* kBed =
    "[[emitter]]\nmin = [0, 0, 0]\nmax = [0.05, 0.03, 0.05]\nradius = 0.005\nspacing = 1.0\njitter = 0\n";
// The same box filled as fcc layers: grains that slide into each other's hollows.
const char* kFccBed =
    "[[emitter]]\nmin = [0, 0.001, 0]\nmax = [0.05, 0.031, 0.05]\nradius = 0.005\nlattice = \"fcc\"\nspacing = "
    "1.0\njitter = 0\n";
constexpr double kR = 0.005;                                                // m, the grains' radius
const double kMass = 1000.0 * 4.0 / 3.0 * 3.14159265358979 * kR * kR * kR;  // kg

}  // namespace

TEST_CASE("hard: a 20 m/s grain into a damped bed", "[hard]") {
  // Pass: no NaN; KE + PE never above its initial value (the bed and the walls are passive);
  // the impact overlap stays below v sqrt(m_eff / k) of a grain pair (4.4e-4 m) with 20 % to spare.
  World w = make(std::string("[simulation]\nuntil = 1\n[grain]\nrestitution = 0.5\n") + kFloor + kSides + kBed +
                 "[[particle]]\nposition = [0.025, 0.045, 0.025]\nvelocity = [0, -20, 0]\nradius = 0.005\n");
  const double e0 = mechanicalEnergy(w);
  Run r = advanceFor(w, 0.004);
  CHECK_FALSE(r.nonFinite);
  CHECK(r.maxEnergy <= e0 * (1.0 + 1e-9));
  CHECK(r.maxOverlap < 1.2 * 20.0 * std::sqrt(0.5 * kMass / 5.5e5));
}

TEST_CASE("hard: head-on elastic impact at 50 m/s", "[hard]") {
  // Pass: the kinetic energy after the contact is the initial one within 0.5 % (no damping), and
  // the peak overlap is v sqrt(m_eff / k) within 2 % (v = 50 m/s each way: 100 m/s closing).
  World w = make(std::string("[simulation]\ngravity = [0, 0, 0]\n") +
                 "[[particle]]\nposition = [0, 0, 0]\nvelocity = [50, 0, 0]\nradius = 0.005\n"
                 "[[particle]]\nposition = [0.0105, 0, 0]\nvelocity = [-50, 0, 0]\nradius = 0.005\n");
  const double ke0 = w.diagnostics().kineticEnergy;
  Run r = advanceFor(w, 1e-4);
  REQUIRE_FALSE(r.nonFinite);
  CHECK(w.diagnostics().contacts == 0);
  CHECK(w.diagnostics().kineticEnergy == Approx(ke0).epsilon(0.005));
  CHECK(r.maxOverlap == Approx(100.0 * std::sqrt(0.5 * kMass / 5.5e5)).epsilon(0.02));
}

TEST_CASE("hard: size ratio 10, a big grain dropped on a layer of small ones", "[hard]") {
  // Pass: no NaN; KE + PE never above its start; the largest overlap stays under 5 % of the
  // small radius (the big grain's impact at 0.1 m/s: v sqrt(m_big / k) = 8.7e-6 m, 0.9 %).
  World w = make(std::string("[simulation]\nuntil = 1\n[walls]\nkn = 5.5e5\n[grain]\nrestitution = 0.3\n") + kFloor +
                 "[[wall]]\ntype = \"plane\"\nname = \"left\"\npoint = [0, 0, 0]\nnormal = [1, 0, 0]\n"
                 "[[wall]]\ntype = \"plane\"\nname = \"right\"\npoint = [0.03, 0, 0]\nnormal = [-1, 0, 0]\n"
                 "[[wall]]\ntype = \"plane\"\nname = \"back\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\n"
                 "[[wall]]\ntype = \"plane\"\nname = \"front\"\npoint = [0, 0, 0.03]\nnormal = [0, 0, -1]\n"
                 "[[emitter]]\nmin = [0, 0, 0]\nmax = [0.03, 0.002, 0.03]\nradius = 0.001\nspacing = 1.0\njitter = 0\n"
                 "[[particle]]\nposition = [0.015, 0.0125, 0.015]\nradius = 0.01\n");
  REQUIRE(w.particles().size() > 150);  // 14 x 14 small grains and the big one
  const double e0 = mechanicalEnergy(w);
  Run r = advanceFor(w, 0.01);
  CHECK_FALSE(r.nonFinite);
  CHECK(r.maxEnergy <= e0 * (1.0 + 1e-7));  // the fp32 forces' rounding of 226 grains' sums
  CHECK(r.maxOverlap < 0.05 * 0.001);
  CHECK(r.maxOverlap > 0.0);
}

TEST_CASE("hard: 30 % and 60 % overlaps at insertion", "[hard]") {
  // Pass: the pair separates with no more kinetic energy than the spring held at insertion,
  // 1/2 k delta^2, and no less than 97 % of it (elastic; velocity Verlet started at the
  // turning point loses (omega dt)^2 / 4 = 2.5 % at 10 steps per contact), and no NaN.
  for (double depth : {0.3, 0.6}) {
    const double delta = depth * kR;
    World w =
        make(fmt::format("[simulation]\ngravity = [0, 0, 0]\n[[particle]]\nposition = [0, 0, 0]\nradius = 0.005\n"
                         "[[particle]]\nposition = [{}, 0, 0]\nradius = 0.005\n",
                         2.0 * kR - delta));
    Run r = advanceFor(w, 2e-4);
    REQUIRE_FALSE(r.nonFinite);
    const double stored = 0.5 * 5.5e5 * delta * delta;
    CHECK(r.maxKinetic <= stored * 1.001);
    CHECK(w.diagnostics().kineticEnergy > 0.97 * stored);
  }
}

TEST_CASE("hard: a packed bed at 0.9x the single-contact limit is warned about", "[hard]") {
  // Pass: at 0.9 x 2 sqrt(m_eff / k) the packed-bed guideline warning names itself; at the
  // guideline (0.17 sqrt(m / k)) nothing is said, and an fcc bed rearranging under gravity
  // there stays finite with no energy gain (KE + PE below its start) over 0.02 s.
  const std::string scene =
      std::string("[simulation]\nuntil = 1\ndt = {}\n[walls]\nkn = 5.5e5\n[grain]\nrestitution = 0.5\n") + kFloor +
      kSides + kFccBed;
  const double limit = 2.0 * std::sqrt(0.5 * kMass / 5.5e5), guideline = 0.17 * std::sqrt(kMass / 5.5e5);
  World fast = make(fmt::format(fmt::runtime(scene), 0.9 * limit));
  CHECK(fast.timeStep().dtStable == Approx(limit).epsilon(1e-6));
  CHECK(fast.timeStep().dtPacked == Approx(guideline).epsilon(1e-6));
  CHECK(warned(fast, "exceeds the packed-bed guideline"));
  World calm = make(fmt::format(fmt::runtime(scene), guideline));
  CHECK(calm.warnings().empty());
  const double e0 = mechanicalEnergy(calm);
  Run r = advanceFor(calm, 0.02);
  CHECK_FALSE(r.nonFinite);
  CHECK(r.maxEnergy <= e0 * (1.0 + 1e-9));
}

TEST_CASE("hard: very stiff walls under soft grains, and soft walls under stiff grains", "[hard]") {
  // Pass (stiff floor 1e9 N/m, grain 1e3 N/m): dt follows the floor; a grain dropped 2 cm
  // bounces no higher than it fell (KE + PE never above its start) and no NaN.
  {
    World w = make(std::string("[simulation]\nuntil = 1\n[grain]\nkn = 1e3\n[walls]\nkn = 1e9\n") + kFloor +
                   "[[particle]]\nposition = [0, 0.025, 0]\nradius = 0.005\n");
    CHECK(w.timeStep().stableBy == "wall 'floor'");
    const double e0 = mechanicalEnergy(w);
    Run r = advanceFor(w, 0.1);
    CHECK_FALSE(r.nonFinite);
    CHECK(r.maxEnergy <= e0 * (1.0 + 1e-6));
  }
  // Pass (soft floor 100 N/m, stiff grains 1e8 N/m, restitution 0.3): a grain settles on the
  // floor at the static overlap m g / k within 2 %.
  {
    World w = make(std::string("[simulation]\nuntil = 1\n[grain]\nkn = 1e8\n[walls]\nkn = 100\nrestitution = 0.3\n") +
                   kFloor + "[[particle]]\nposition = [0, 0.005, 0]\nradius = 0.005\n");
    Run r = advanceFor(w, 0.2);
    REQUIRE_FALSE(r.nonFinite);
    const double sag = kR - w.particles().py(0);
    CHECK(sag == Approx(kMass * 9.81 / 100.0).epsilon(0.02));
  }
}

TEST_CASE("hard: a resting bed stays at rest, 2e4 steps", "[hard]") {
  // Pass: after 0.02 s the bed's centre of mass moves less than 1e-9 m over the next 2e4 steps
  // (the drift of its potential energy) and its kinetic energy stays below 1e-9 J: no creeping
  // energy gain at rest.
  World w = make(std::string("[simulation]\nuntil = 1\n[grain]\nrestitution = 0.3\n") + kFloor + kSides + kBed);
  REQUIRE_FALSE(advanceFor(w, 0.02).nonFinite);
  auto comY = [&] {
    double s = 0.0;
    for (std::size_t i = 0; i < w.particles().size(); ++i) s += w.particles().py(i);
    return s / static_cast<double>(w.particles().size());
  };
  const double y0 = comY();
  Run r = advance(w, 20000);
  REQUIRE_FALSE(r.nonFinite);
  CHECK(std::abs(comY() - y0) < 1e-9);
  CHECK(r.maxKinetic < 1e-9);
}

TEST_CASE("hard: a resting bed's energy drift per 1e5 steps", "[hard]") {
  // Pass: over 1e5 steps after settling, KE + PE changes by less than 1e-6 of the bed's
  // m g d per grain, and never grows beyond its value at the start of the window.
  World w = make(std::string("[simulation]\nuntil = 1\n[grain]\nrestitution = 0.3\n") + kFloor + kSides + kBed);
  REQUIRE_FALSE(advanceFor(w, 0.05).nonFinite);
  const double e0 = mechanicalEnergy(w);
  Run r = advance(w, 100000);
  REQUIRE_FALSE(r.nonFinite);
  const double scale = kMass * 9.81 * 2.0 * kR * static_cast<double>(w.particles().size());
  CHECK(std::abs(mechanicalEnergy(w) - e0) < 1e-6 * scale);
  CHECK(r.maxEnergy <= e0 + 1e-6 * scale);
}

TEST_CASE("hard: a wall squeezing grains against the floor", "[hard]") {
  // Pass: a lid moving down at 0.05 m/s onto a row of grains for 2 ms (0.1 mm of travel) gives
  // no NaN and no overlap beyond the lid's travel (plus the weight's 1e-5 m).
  World w =
      make(std::string("[simulation]\nuntil = 1\n[grain]\nrestitution = 0.5\n") + kFloor +
           "[[wall]]\ntype = \"plane\"\nname = \"lid\"\npoint = [0, 0.0101, 0]\nnormal = [0, -1, 0]\nvelocity = [0, "
           "-0.05, 0]\n"
           "[[emitter]]\nmin = [0, 0, 0]\nmax = [0.1, 0.0101, 0.0101]\nradius = 0.005\nspacing = 1.0\njitter = 0\n");
  REQUIRE(w.particles().size() == 10);
  Run r = advanceFor(w, 0.002);
  CHECK_FALSE(r.nonFinite);
  CHECK(r.maxOverlap < 0.05 * 0.002 + 1e-5);
  CHECK(r.maxOverlap > 0.0);
}

TEST_CASE("hard: grains dropped onto a prism's edge and vertex", "[hard]") {
  // Pass: grains landing exactly on a lozenge's top vertex and on a box's edge slide off with
  // no NaN, no energy gain (KE + PE below its start) and an overlap under 5 % of a radius.
  World w = make(
      std::string("[simulation]\nuntil = 1\n[grain]\nrestitution = 0.5\n") + kFloor +
      "[[wall]]\ntype = \"prism\"\nname = \"lozenge\"\nvertices = [[0, 0.02], [0.02, 0.04], [0, 0.06], [-0.02, 0.04]]\n"
      "[[wall]]\ntype = \"box\"\nname = \"block\"\nmin = [0.05, 0, -0.02]\nmax = [0.07, 0.03, 0.02]\n"
      "[[particle]]\nposition = [0, 0.08, 0]\nradius = 0.005\n"
      "[[particle]]\nposition = [0.05, 0.05, 0]\nradius = 0.005\n"
      "[[particle]]\nposition = [0.07, 0.05, 0.02]\nradius = 0.005\n");
  const double e0 = mechanicalEnergy(w);
  Run r = advanceFor(w, 0.1);
  CHECK_FALSE(r.nonFinite);
  CHECK(r.maxEnergy <= e0 * (1.0 + 1e-9));
  CHECK(r.maxOverlap < 0.05 * kR);
  CHECK(r.maxOverlap > 0.0);
}

TEST_CASE("hard: a grain 1000 m from the rest is warned about by its quantum", "[hard]") {
  // Pass: the warning names the span and the position quantum; the bed near the origin still
  // runs without NaN.
  World w = make(std::string("[simulation]\nuntil = 1\n[grain]\nrestitution = 0.5\n") + kFloor + kBed +
                 "[[particle]]\nposition = [1000, 0.5, 0]\nradius = 0.005\n");
  CHECK(warned(w, "the grains span 1e+03 m: the position quantum"));
  CHECK_FALSE(advance(w, 500).nonFinite);
}

TEST_CASE("hard: coincident grains are refused by id", "[hard]") {
  // Pass: two grains at one point (no contact normal exists) are refused naming both.
  CHECK_THROWS_WITH(
      make("[[particle]]\nposition = [0, 0, 0]\nradius = 0.005\n[[particle]]\nposition = [0, 0, 0]\nradius = 0.005\n"),
      Contains("grains 0 and 1 are at the same position") || Contains("grains 1 and 0 are at the same position"));
}

TEST_CASE("hard: overdamped contacts are refused, just underdamped ones run", "[hard]") {
  // Pass: zeta >= 1 is refused naming the field and its bound; zeta = 0.98 (the normal dashpot
  // just under critical) runs a bed drop with no NaN and no energy gain.
  const std::string base = std::string("[simulation]\nuntil = 1\n") + kFloor + kSides + kBed;
  CHECK_THROWS_WITH(make(base + "[grain]\ndamping = 1e7\n"),
                    Contains("grain.damping = 10000000 1/s overdamps the normal contact"));
  CHECK_THROWS_WITH(make(base + "[walls]\ndamping = 1e6\n"), Contains("wall 'floor' damping = 1000000 1/s overdamps"));
  CHECK_THROWS_WITH(make(base + "[grain]\nfriction = 1\ntangential_damping = 1e6\n"),
                    Contains("grain.tangential_damping"));
  World w = make(base + fmt::format("[grain]\ndamping = {}\n", 0.98 * 2.0 * std::sqrt(5.5e5 / (0.5 * kMass))));
  const double e0 = mechanicalEnergy(w);
  Run r = advanceFor(w, 0.01);
  CHECK_FALSE(r.nonFinite);
  CHECK(r.maxEnergy <= e0 * (1.0 + 1e-9));
}

TEST_CASE("hard: friction 1 with heavy tangential damping", "[hard]") {
  // Pass: a grain thrown along the floor at 1 m/s with friction 1 and tangential damping at
  // zeta_t = 0.9 never speeds up (KE + PE below its start), ends rolling at 5/7 of its speed or
  // slower, and stays finite.
  const double muS = 0.9 * 2.0 * std::sqrt(3e6 * 2.0 / 7.0 / kMass);
  World w =
      make(fmt::format("[simulation]\nuntil = 1\n[walls]\nfriction = 1\ntangential_damping = {}\nrestitution = "
                       "0.5\n[grain]\nfriction = 1\n{}"
                       "[[particle]]\nposition = [0, 0.0049999983, 0]\nvelocity = [1, 0, 0]\nradius = 0.005\n",
                       muS, kFloor));  // resting: m g / k down
  const double e0 = mechanicalEnergy(w);
  Run r = advanceFor(w, 0.05);
  REQUIRE_FALSE(r.nonFinite);
  CHECK(r.maxEnergy <= e0 * (1.0 + 1e-9));
  CHECK(w.particles().vx[0] <= 5.0 / 7.0 + 0.01);
  CHECK(w.particles().vx[0] > 0.0);
}

TEST_CASE("hard: friction 0 leaves a sliding grain's speed alone", "[hard]") {
  // Pass: on a frictionless floor a grain sliding at 1 m/s keeps vx = 1 exactly (no tangential
  // force exists) while it rests on the floor.
  World w = make(
      std::string("[simulation]\nuntil = 1\n[walls]\nrestitution = 0.5\n") + kFloor +
      "[[particle]]\nposition = [0, 0.0049999983, 0]\nvelocity = [1, 0, 0]\nradius = 0.005\n");  // resting: m g / k down
  REQUIRE_FALSE(advanceFor(w, 0.05).nonFinite);
  CHECK(w.particles().vx[0] == 1.0);
  CHECK(w.diagnostics().wallContacts == 1);
}

TEST_CASE("hard: 2D scenes refuse z input and settle a pile of disks", "[hard]") {
  // Pass: z or vz given to a 2D grain is refused by particle index; a 2D pile dropped in a box
  // loses energy (KE + PE below its start) and stays finite.
  CHECK_THROWS_WITH(make("[simulation]\ndimension = 2\n[[particle]]\nposition = [0, 0, 0.01]\nradius = 0.005\n"),
                    Contains("particle[0]: a 2D scene needs z = 0"));
  CHECK_THROWS_WITH(
      make("[simulation]\ndimension = 2\n[[particle]]\nposition = [0, 0, 0]\nvelocity = [0, 0, 1]\nradius = 0.005\n"),
      Contains("particle[0]"));
  World w = make(
      std::string("[simulation]\ndimension = 2\nuntil = 1\n[grain]\nrestitution = 0.5\n[walls]\nrestitution = 0.5\n") +
      kFloor +
      "[[wall]]\ntype = \"plane\"\nname = \"left\"\npoint = [0, 0, 0]\nnormal = [1, 0, 0]\n"
      "[[wall]]\ntype = \"plane\"\nname = \"right\"\npoint = [0.1, 0, 0]\nnormal = [-1, 0, 0]\n"
      "[[emitter]]\nmin = [0.001, 0.01, 0]\nmax = [0.099, 0.1, 0]\nradius = 0.005\n");  // clear of the walls with jitter
  REQUIRE(w.particles().size() > 50);
  const double e0 = mechanicalEnergy(w);
  Run r = advanceFor(w, 0.1);
  CHECK_FALSE(r.nonFinite);
  CHECK(r.maxEnergy <= e0 * (1.0 + 1e-9));
  CHECK(mechanicalEnergy(w) < e0);
}

TEST_CASE("hard: empty and degenerate scenes", "[hard]") {
  // Pass: a scene with nothing is refused; an emitter wholly inside a wall, or smaller than its
  // grains, warns that no grain can be placed (a 0-grain run said nothing).
  CHECK_THROWS_WITH(make("[simulation]\nuntil = 1\n"), Contains("nothing to simulate"));
  World inside = make(std::string("[[wall]]\ntype = \"box\"\nname = \"block\"\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n") +
                      "[[emitter]]\nmin = [0, 0, 0]\nmax = [0.05, 0.05, 0.05]\nradius = 0.005\n");
  CHECK(inside.particles().size() == 0);
  CHECK(warned(inside, "no grain can be placed"));
  World tiny = make("[[emitter]]\nmin = [0, 0, 0]\nmax = [0.001, 0.001, 0.001]\nradius = 0.005\n");
  CHECK(warned(tiny, "no grain can be placed"));
}

TEST_CASE("hard: extreme numbers are refused by field, never run as NaN or hang", "[hard]") {
  // Pass: each value is refused naming its field (or, for a 1e30 m/s grain, the step names the
  // grain and the cause), before any step can hang or write NaN.
  const std::string bed = std::string("[simulation]\nuntil = 0.001\n") + kBed;
  CHECK_THROWS_WITH(make(bed + "[grain]\ndensity = 1e300\n"), Contains("grain.density = 1e+300"));
  CHECK_THROWS_WITH(make(bed + "[grain]\nkn = 1e39\n"), Contains("grain.kn = 1e+39 is beyond the kernels' fp32 range"));
  CHECK_THROWS_WITH(make(bed + "[grain]\nkn = 1e30\n"), Contains("steps, more than 1e+12"));
  CHECK_THROWS_WITH(make("[simulation]\nuntil = 1e300\n" + std::string(kBed)), Contains("simulation.until = 1e+300 s"));
  CHECK_THROWS_WITH(make(bed + "[[particle]]\nposition = [0, 1e300, 0]\nradius = 0.005\n"),
                    Contains("is beyond 1e+06 m"));
  CHECK_THROWS_WITH(make("[[emitter]]\nmin = [0, 0, 0]\nmax = [100, 100, 100]\nradius = 0.0005\n"),
                    Contains("more than 1e+09"));
  CHECK_THROWS_WITH(
      make("[[emitter]]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\nradius = 0.005\nbatches = 30000\n[simulation]\nuntil = 1\n"),
      Contains("more than 1e+09"));
  // per_batch caps the grains, not the sites a batch tests: a region 3 km wide (a mistyped
  // 3 m) holds 1.09e8 of them.
  CHECK_THROWS_WITH(make("[[emitter]]\nmin = [0, 0, 0]\nmax = [3000, 1, 0.05]\nradius = 0.005\nper_batch = 10\n"),
                    Contains("emitter[0]") && Contains("1.09e+08 lattice sites a batch") && Contains("mistyped"));
  World w = make(bed + "[[particle]]\nposition = [0.2, 0.2, 0.2]\nvelocity = [0, 1e30, 0]\nradius = 0.005\n");
  CHECK_THROWS_WITH(w.advanceTo(1e-4), Contains("grain id 0 ") && Contains("more than twice the skin"));
}

TEST_CASE("hard: a grain placed inside a wall or a pipe is named", "[hard]") {
  // Pass: the refusal names the particle and the wall, not the time step.
  CHECK_THROWS_WITH(
      make("[[wall]]\ntype = \"lozenge_array\"\nname = \"pipes\"\norigin = [0, 0]\nhalf_diagonal = 0.025\ngap = 0.04\n"
           "rows = 1\ncolumns = 1\n[[particle]]\nposition = [0.0533, 0, 0]\nradius = 0.005\n"),
      Contains("particle[0]") && Contains("inside wall 'pipes[0,0]'"));
}

TEST_CASE("hard: a lone grain with no walls is not limited by contacts that cannot occur", "[hard]") {
  // Pass: dt = 1e-4 s (above a grain pair's 4.4e-5 s) is accepted and the grain falls as
  // v = g t exactly enough (1e-9 relative).
  World w = make("[simulation]\ndt = 1e-4\n[[particle]]\nposition = [0, 0, 0]\nradius = 0.005\n");
  CHECK(std::isinf(w.timeStep().dtStable));
  REQUIRE_FALSE(advance(w, 100).nonFinite);
  CHECK(w.particles().vy[0] == Approx(-9.81 * w.time()).epsilon(1e-9));
}

TEST_CASE("hard: dt past the damped limit warns with the damping ratio", "[hard]") {
  // Pass: restitution 0.1 (zeta 0.59) lowers a grain pair's 4.36e-5 s to 2.49e-5 s; dt = 3e-5 s
  // is accepted with the warning naming both.
  World w = make(std::string("[simulation]\ndt = 3e-5\n[grain]\nrestitution = 0.1\n") + kBed);
  CHECK(w.timeStep().dtDamped ==
        Approx(w.timeStep().dtStable * (std::sqrt(1.0 + 0.591 * 0.591) - 0.591)).epsilon(0.002));
  CHECK(warned(w, "exceeds the limit 2.489e-05 s that damping (ratio 0.591)"));
}

TEST_CASE("hard: Hertz-Mindlin grains bounce at the asked restitution and a bed stays finite", "[hard]") {
  // Pass: a grain hitting a rigid floor at 1 m/s rebounds at e = 0.5 within 2 % at 50 steps per
  // contact (dt_safety 0.02; at the default 10 it measured 0.477, -4.5 %); a Hertz bed
  // with friction 0.5 drops without NaN or energy gain.
  World w = make(
      "[simulation]\ngravity = [0, 0, 0]\ndt_safety = 0.02\n[grain]\nmodel = \"hertz_mindlin\"\nyoung_modulus = "
      "1e7\nrestitution = 0.5\n"
      "[walls]\nyoung_modulus = 0\nrestitution = 0.5\n" +
      std::string(kFloor) + "[[particle]]\nposition = [0, 0.0051, 0]\nvelocity = [0, -1, 0]\nradius = 0.005\n");
  REQUIRE_FALSE(advanceFor(w, 0.002).nonFinite);
  CHECK(w.particles().vy[0] == Approx(0.5).epsilon(0.02));
  World bed = make(std::string("[simulation]\nuntil = 1\n[grain]\nmodel = \"hertz_mindlin\"\nyoung_modulus = "
                               "1e7\nrestitution = 0.5\nfriction = 0.5\n") +
                   kFloor + kSides + kBed);
  const double e0 = mechanicalEnergy(bed);
  Run r = advanceFor(bed, 0.01);
  CHECK_FALSE(r.nonFinite);
  CHECK(r.maxEnergy <= e0 * (1.0 + 1e-9));
}

TEST_CASE("hard: a softened bed (softening 1000) settles with bounded overlap", "[hard]") {
  // Pass: every stiffness / 1000 keeps the restitution; the bed's largest overlap stays under
  // 5 % of a radius (three layers' weight on 550 N/m: 2.8e-5 m, 0.6 %; the first compression
  // overshoots) and it settles (kinetic energy below 1e-3 of the bed's m g d at 0.15 s).
  World w = make(std::string("[simulation]\nuntil = 1\nsoftening = 1000\n[grain]\nrestitution = 0.5\n") + kFloor +
                 kSides + kBed);
  Run r = advanceFor(w, 0.15);
  REQUIRE_FALSE(r.nonFinite);
  CHECK(r.maxOverlap < 0.05 * kR);
  CHECK(w.diagnostics().kineticEnergy < 1e-3 * kMass * 9.81 * 2.0 * kR * static_cast<double>(w.particles().size()));
}

TEST_CASE("hard: docs/HARD_CASES.md lists every hard case", "[hard][docs]") {
  // Pass: every TEST_CASE of this file named "hard: ..." (but this one) has a row in
  // docs/HARD_CASES.md whose first cell is its name without the prefix.
  const std::string source = dem::test::sourceFile("tests/core/hard_cases_test.cpp");
  const std::string doc = dem::test::sourceFile("docs/HARD_CASES.md");
  REQUIRE_FALSE(doc.empty());
  const std::string self = "docs/HARD_CASES.md lists every hard case";
  const std::string opening = std::string("TEST_CASE(\"") + "hard: ";  // built so this line does not match
  std::vector<std::string> names;
  std::istringstream lines(source);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(opening, 0) != 0) continue;  // only lines that start with the opening
    const std::size_t begin = opening.size(), end = line.find('"', begin);
    if (end == std::string::npos) continue;
    const std::string name = line.substr(begin, end - begin);
    if (name != self) names.push_back(name);
  }
  REQUIRE(names.size() >= 20);
  for (const std::string& name : names) {
    INFO(name);
    CHECK(doc.find("| " + name + " |") != std::string::npos);
  }
}
