// Rolling resistance (Effect::RollingResistance, docs/MODEL.md) against analytic answers: a
// sphere and a disk rolling to a stop on a flat wall, two pressed spheres whose relative spin
// is braked, the incline a sphere holds or rolls down, and a small heap's angle of repose.
#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

using namespace dem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;

// Mass of a grain of radius r (density 1000): a sphere, or a disk 1 m thick in 2D.
double grainMass(int dim, double r) { return dim == 2 ? 1000.0 * kPi * r * r : 1000.0 * 4.0 / 3.0 * kPi * r * r * r; }

// One grain on a floor y = 0 (or a plane of normal n through the origin), friction 0.5 against
// it, the floor's rolling friction mu_r; dt = t_c / 50 of the grain-wall contact.
std::string floorScene(int dim, double muR, double x, double y, double v0, double w0, double nx = 0.0,
                       double ny = 1.0) {
  return fmt::format(R"(
[simulation]
dimension = {dim}
dt_safety = 0.02
[grain]
friction = 0.5
[walls]
kn = 3e6
ks = 3e6
restitution = 0.3
friction = 0.5
rolling_friction = {muR}
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [{nx}, {ny}, 0]
[[particle]]
position = [{x}, {y}, 0]
velocity = [{v0}, 0, 0]
angular_velocity = [0, 0, {w0}]
radius = 0.005
)",
                     fmt::arg("dim", dim), fmt::arg("muR", muR), fmt::arg("x", x), fmt::arg("y", y), fmt::arg("v0", v0),
                     fmt::arg("w0", w0), fmt::arg("nx", nx), fmt::arg("ny", ny));
}

}  // namespace

TEST_CASE("rolling resistance: a sphere rolling on a wall stops after v0^2 / (2a), a = 5/7 mu_r g (disk: 2/3)",
          "[physics][rolling][disks]") {
  // Rolling without slip under a resisting torque M = mu_r r m g: (I/r + m r) dv/dt = -M / r, so
  // a = mu_r g / (1 + f), f = I / (m r^2): 5/7 mu_r g for a sphere, 2/3 for a disk. From v0 =
  // 0.1 m/s with omega r = v0 (no slip), mu_r = 0.1: 7.1 mm (sphere), 7.6 mm (disk), in 0.14 s.
  const double r = 0.005, v0 = 0.1, muR = 0.1, kw = 3e6;
  for (int dim : {3, 2}) {
    const double f = dim == 2 ? 0.5 : 0.4, m = grainMass(dim, r);
    const double rest = r - m * kG / kw;
    World w(parseScene(floorScene(dim, muR, 0.0, rest, v0, -v0 / r), "roll"));
    REQUIRE(w.effects().has(Effect::RollingResistance));
    const double a = muR * kG / (1.0 + f), stop = v0 * v0 / (2.0 * a);
    w.advanceTo(0.3);  // stopped at v0 / a = 0.14 s (sphere), 0.15 s (disk)
    const double x1 = w.particles().px(0);
    w.advanceTo(1.3);  // and it stays: a second at rest
    const Particles& p = w.particles();
    const double x2 = p.px(0);
    INFO(
        fmt::format("{}D: stopped after {:.6f} m (v0^2 / 2a = {:.6f} m), crept {:.3g} m in 1 s, v = {:.3g} m/s, "
                    "omega = {:.3g} rad/s",
                    dim, x1, stop, x2 - x1, p.vx[0], double(p.spin[0].wz)));
    // 3 % (measured: 2e-6 sphere, 2.5e-5 disk): the last steps, at the one-step cap, brake
    // less than mu_r r |F_n|, and the tangential spring rings for a few contact times.
    CHECK(x1 == Approx(stop).epsilon(0.03));
    // At rest: no creep beyond 1e-7 m in a second (2e-5 of the radius), the torque capped so it
    // does not chatter.
    CHECK(std::abs(x2 - x1) < 1e-7);
    CHECK(std::abs(p.vx[0]) < 1e-6);
    CHECK(std::abs(double(p.spin[0].wz)) * r < 1e-6);
  }
}

TEST_CASE("rolling resistance: a grain pair's relative spin stops at 2 mu_r R_eff |F_n| / I, the torque opposing it",
          "[physics][rolling]") {
  // Two equal spheres pressed together between two frictionless walls, no gravity; sphere A
  // spins at w0 about z, B not. Friction's torques on equal spheres are equal (-r n x F_t on
  // both), so only rolling resistance changes w_A - w_B: M = -mu_r R_eff |F_n| on A, +M on B,
  // R_eff = r/2, and d(w_A - w_B)/dt = -2 M / I until it stops at t = w0 I / (2 mu_r R_eff F_n).
  const double r = 0.005, kn = 5.5e5, kw = 3e6, dp = 1e-5, muR = 0.01, w0 = 50.0;
  const double fn = kn * dp, dw = fn / kw;  // pair force, wall overlap
  const double xa = r - 0.5 * dp, wall = 2.0 * r - 0.5 * dp - dw;
  auto scene = [&](double mu) {
    return fmt::format(R"(
[simulation]
gravity = [0, 0, 0]
dt_safety = 0.02
[grain]
kn = {kn}
ks = {kn}
restitution = 0.5
friction = 0.5
rolling_friction = {mu}
[walls]
kn = {kw}
restitution = 0.5
[[wall]]
name = "left"
type = "plane"
point = [{mw}, 0, 0]
normal = [1, 0, 0]
[[wall]]
name = "right"
type = "plane"
point = [{w}, 0, 0]
normal = [-1, 0, 0]
[[particle]]
position = [{mxa}, 0, 0]
angular_velocity = [0, 0, {w0}]
radius = {r}
[[particle]]
position = [{xa}, 0, 0]
radius = {r}
)",
                       fmt::arg("kn", kn), fmt::arg("mu", mu), fmt::arg("kw", kw), fmt::arg("mw", -wall),
                       fmt::arg("w", wall), fmt::arg("mxa", -xa), fmt::arg("xa", xa), fmt::arg("w0", w0),
                       fmt::arg("r", r));
  };
  World with(parseScene(scene(muR), "pair")), without(parseScene(scene(0.0), "pair"));
  REQUIRE(with.effects().has(Effect::RollingResistance));
  REQUIRE_FALSE(without.effects().has(Effect::RollingResistance));
  auto byId = [](const Particles& p, std::uint32_t id) { return p.id[0] == id ? 0u : 1u; };
  // The first forces: the same state, so the torques differ by the rolling torque alone.
  with.step();
  without.step();
  const Particles& p = with.particles();
  const Particles& q = without.particles();
  const double ma = double(p.tz[byId(p, 0)]) - double(q.tz[byId(q, 0)]);
  const double mb = double(p.tz[byId(p, 1)]) - double(q.tz[byId(q, 1)]);
  const double expected = muR * 0.5 * r * fn;
  INFO(fmt::format("M_A = {:.6g} N m, M_B = {:.6g} N m, mu_r R_eff F_n = {:.6g} N m", ma, mb, expected));
  CHECK(ma < 0.0);  // against w_A - w_B > 0
  CHECK(-ma == Approx(expected).epsilon(0.01));
  CHECK(mb == Approx(-ma).epsilon(1e-5));
  // The relative spin then falls linearly to zero and stays there.
  const double inertia = 0.4 * grainMass(3, r) * r * r;
  const double tStop = w0 * inertia / (2.0 * expected);  // 9.5e-4 s
  auto relSpin = [&] {
    const Particles& s = with.particles();
    return double(s.spin[byId(s, 0)].wz) - double(s.spin[byId(s, 1)].wz);
  };
  double tCross = -1.0, prev = relSpin(), prevT = with.time();
  while (with.time() < 2.0 * tStop) {
    with.step();
    const double now = relSpin();
    if (tCross < 0.0 && now <= 0.01 * w0) tCross = prevT + (with.time() - prevT) * (prev - 0.01 * w0) / (prev - now);
    prev = now;
    prevT = with.time();
  }
  // The time it falls to 1 % of w0: 0.99 tStop, within 2 % (measured: 0.8 %).
  INFO(fmt::format("w_rel fell to 1 % at {:.6g} s (0.99 t_stop = {:.6g} s)", tCross, 0.99 * tStop));
  CHECK(tCross == Approx(0.99 * tStop).epsilon(0.02));
  double worst = 0.0;
  while (with.time() < 0.05) {
    with.step();
    worst = std::max(worst, std::abs(relSpin()));
  }
  INFO(fmt::format("largest |w_A - w_B| from 2 t_stop to 0.05 s: {:.3g} rad/s", worst));
  CHECK(worst < 1e-3 * w0);
}

TEST_CASE(
    "rolling resistance: a sphere holds on an incline with tan(theta) < mu_r, rolls at 5/7 g (sin - mu_r cos) past it",
    "[physics][rolling]") {
  // A plane of normal (sin theta, cos theta, 0): downhill is +x. At rest the friction force m g
  // sin(theta) acts at the contact, and holding needs its torque r m g sin(theta) <= mu_r r m g
  // cos(theta): tan(theta) <= mu_r (model A's criterion, here too). Past it, the sphere rolls
  // at a = g (sin(theta) - mu_r cos(theta)) / (1 + 2/5). mu_r = 0.1.
  const double r = 0.005, kw = 3e6, muR = 0.1, m = grainMass(3, r);
  for (double slope : {0.08, 0.12}) {
    const double theta = std::atan(slope), s = std::sin(theta), c = std::cos(theta);
    const double d = r - m * kG * c / kw;  // centre distance from the plane at rest
    World w(parseScene(floorScene(3, muR, d * s, d * c, 0.0, 0.0, s, c), "incline"));
    w.advanceTo(0.05);  // the tangential spring settles
    const double x0 = w.particles().px(0), t0 = w.time();
    w.advanceTo(1.05);
    const Particles& p = w.particles();
    const double along = (p.px(0) - x0) / c;  // distance down the slope
    const double T = w.time() - t0;
    INFO(fmt::format("tan(theta) = {}: moved {:.4g} m down the slope in {:.3f} s, v = {:.4g} m/s", slope, along, T,
                     p.vx[0] / c));
    if (slope < muR) {
      // Holds, but creeps: at rest the capped torque is viscous, c = kRollingStop I / dt, so
      // it carries the friction force's torque m g sin(theta) r at w = m g sin(theta) r dt /
      // (kRollingStop I), i.e. v = g sin(theta) dt / (kRollingStop f), f = 2/5 (docs/MODEL.md):
      // 7.0e-6 m/s here, 1.4e-3 of the radius in a second. Within 10 % of that (measured 0.005 %).
      const double creep = kG * s * w.timeStep().dt / (0.25 * 0.4);
      CHECK(along / T == Approx(creep).epsilon(0.1));
    } else {
      // Rolls: v = a t from rest, distance a (t^2 - t0^2) / 2, within 3 % (measured 1e-4, 2e-4).
      const double a = kG * (s - muR * c) / 1.4;
      CHECK(p.vx[0] / c == Approx(a * w.time()).epsilon(0.03));
      CHECK(along == Approx(0.5 * a * (w.time() * w.time() - t0 * t0)).epsilon(0.03));
    }
  }
}

TEST_CASE("rolling_friction > 0 without friction anywhere is refused by field name", "[rolling][input]") {
  const std::string base = R"(
[grain]
rolling_friction = 0.1
[[particle]]
position = [0, 0.1, 0]
radius = 0.005
)";
  CHECK_THROWS_WITH(World(parseScene(base, "s")), Catch::Contains("grain.rolling_friction = 0.1 needs friction"));
  CHECK_THROWS_WITH(parseScene("[grain]\nrolling_friction = -1\n[[particle]]\nposition = [0, 0, 0]\n", "s"),
                    Catch::Contains("rolling_friction"));
  CHECK_THROWS_WITH(World(parseScene(R"(
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
rolling_friction = 0.2
[[particle]]
position = [0, 0.1, 0]
radius = 0.005
)",
                                     "s")),
                    Catch::Contains("wall 'floor' rolling_friction = 0.2 needs friction"));
}

namespace {

// A heap's angle as a cone's: atan(H / R), H the highest grain top above the plate, R the
// outer edge of the last ring (width r, about the y axis) whose highest top is above 2.5 r, i.e.
// where more than one layer lies (the single layer grains roll out into is no heap). Degrees;
// NaN where no ring holds more than one layer. Also returns H.
double heapAngle(const Particles& p, double r, double& height) {
  std::vector<double> top;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto ring = static_cast<std::size_t>(std::hypot(p.px(i), p.pz(i)) / r);
    if (ring >= top.size()) top.resize(ring + 1, 0.0);
    top[ring] = std::max(top[ring], p.py(i) + r);
  }
  height = top.empty() ? 0.0 : *std::max_element(top.begin(), top.end());
  double edge = 0.0;
  for (std::size_t k = 0; k < top.size(); ++k)
    if (top[k] > 2.5 * r) edge = (static_cast<double>(k) + 1.0) * r;
  if (edge == 0.0) return std::nan("");
  return std::atan(height / edge) * 180.0 / kPi;
}

std::string heapScene(double muR) {
  // 25 batches of 3 x 2 x 3 grains (d = 10 mm) from a 36 mm wide emitter 6-8.5 cm above the
  // plate, one every 0.04 s: 234 grains poured in 1 s. The heap stands by 1.3 s; small slips
  // on its flanks go on for a while (kinetic energy up to 3e-5 m g r a grain until 2.15 s,
  // 3.5e-8 from 2.2 s on, as measured).
  return fmt::format(R"(
[simulation]
[grain]
kn = 5.5e5
ks = 5.5e5
restitution = 0.3
friction = 0.5
rolling_friction = {0}
[walls]
kn = 5.5e5
ks = 5.5e5
restitution = 0.3
friction = 0.5
rolling_friction = {0}
[[wall]]
name = "plate"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[emitter]]
min = [-0.018, 0.06, -0.018]
max = [0.018, 0.085, 0.018]
radius = 0.005
batches = 25
interval = 0.04
spacing = 1.2
jitter = 0.1
)",
                     muR);
}

}  // namespace

TEST_CASE("rolling resistance: poured grains stand in a heap at rest, without it they spread",
          "[physics][rolling][heap]") {
  const double r = 0.005, T = 2.4;
  World with(parseScene(heapScene(0.1), "heap")), without(parseScene(heapScene(0.0), "heap"));
  with.advanceTo(T);
  without.advanceTo(T);
  double h1 = 0.0, h0 = 0.0;
  const double a1 = heapAngle(with.particles(), r, h1), a0 = heapAngle(without.particles(), r, h0);
  const double n = static_cast<double>(with.particles().size());
  const double ke1 = with.diagnostics().kineticEnergy / n, ke0 = without.diagnostics().kineticEnergy / n;
  const double mgr = grainMass(3, r) * kG * r;  // 2.6e-5 J
  INFO(
      fmt::format("mu_r 0.1: angle {:.1f} deg, height {:.4f} m, KE {:.3g} J a grain; mu_r 0: angle {:.1f} deg, "
                  "height {:.4f} m, KE {:.3g} J a grain ({} grains)",
                  a1, h1, ke1, a0, h0, ke0, n));
  REQUIRE(n > 200);
  // A heap of repose angle 20-35 degrees (measured 28.2), at rest: kinetic energy below 1e-5 of
  // m g r a grain (a grain at ~1 mm/s; measured 3.5e-8, what is left is the creep of the
  // capped torque, docs/MODEL.md).
  CHECK(a1 > 20.0);
  CHECK(a1 < 35.0);
  CHECK(h1 > 5.0 * r);
  CHECK(ke1 < 1e-5 * mgr);
  // Without rolling resistance the same pour spreads into a layer about one grain deep (no
  // heap to fit, or a lower one), still rolling outwards.
  CHECK((std::isnan(a0) || a0 < a1 - 10.0));
  CHECK(h0 < 0.5 * h1);
  CHECK(ke0 > 100.0 * ke1);
}
