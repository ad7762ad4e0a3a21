// History-free friction ([simulation] friction_history = "none", Effect::HistoryFree) against
// analytic answers and against friction with history: a sphere sliding until it rolls, a grain
// sliding down an incline too steep to roll on, one rolling down a gentler one (with the creep
// the viscous stick predicts), and a poured bed that comes to rest.
#include <algorithm>
#include <cmath>
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/integrate/kernels.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

using namespace dem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;

// Mass of a grain of radius r (density 1000): a sphere, or a disk 1 m thick in 2D.
double grainMass(int dim, double r) { return dim == 2 ? 1000.0 * kPi * r * r : 1000.0 * 4.0 / 3.0 * kPi * r * r * r; }

// One grain of radius r resting on a floor y = 0 under gravity tilted by theta (the incline's
// frame), friction mu against it, at the derived dt (a tenth of the contact time).
std::string inclineScene(int dim, const std::string& history, double mu, double theta, double v0 = 0.0) {
  const double r = 0.005, kw = 3e6, m = grainMass(dim, r);
  const double rest = r - m * kG * std::cos(theta) / kw;
  return fmt::format(R"(
[simulation]
dimension = {dim}
gravity = [{gx}, {gy}, 0]
friction_history = "{history}"
[grain]
friction = {mu}
[walls]
kn = {kw}
ks = {kw}
restitution = 0.3
friction = {mu}
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[particle]]
position = [0, {rest}, 0]
velocity = [{v0}, 0, 0]
radius = {r}
)",
                     fmt::arg("dim", dim), fmt::arg("gx", kG * std::sin(theta)), fmt::arg("gy", -kG * std::cos(theta)),
                     fmt::arg("history", history), fmt::arg("mu", mu), fmt::arg("kw", kw), fmt::arg("rest", rest),
                     fmt::arg("v0", v0), fmt::arg("r", r));
}

struct Motion {
  double v, spinR, dt;  // m/s, m/s (-omega_z r), s
};

Motion runTo(const std::string& scene, double t) {
  World w(parseScene(scene, "incline"));
  REQUIRE(w.particles().hasRotation());
  w.advanceTo(t);
  const Particles& p = w.particles();
  return {static_cast<double>(p.vx[0]), -static_cast<double>(p.spin[0].wz) * static_cast<double>(p.rec[0].radius),
          w.timeStep().dt};
}

}  // namespace

TEST_CASE("history-free friction: a sliding sphere decelerates at mu g and ends rolling at 5/7 of its speed",
          "[physics][friction]") {
  // v0 = 1 m/s, no spin, on a level floor, mu = 0.3: kinetic friction mu m g slows it and spins
  // it up until v = omega r at t* = 2 v0 / (7 mu g) = 0.097 s, v = 5/7 v0; then no force.
  const double mu = 0.3, v0 = 1.0, tStar = 2.0 * v0 / (7.0 * mu * kG);
  for (const char* history : {"full", "none"}) {
    const std::string scene = inclineScene(3, history, mu, 0.0, v0);
    const Motion sliding = runTo(scene, 0.05), rolling = runTo(scene, 0.25);
    INFO(fmt::format(
        "history {}: v(0.05 s) = {:.6f} m/s (v0 - mu g t = {:.6f}), omega r = {:.6f} (5/2 mu g t = {:.6f}); "
        "v(0.25 s) = {:.6f}, omega r = {:.6f}; t* = {:.4f} s",
        history, sliding.v, v0 - mu * kG * 0.05, sliding.spinR, 2.5 * mu * kG * 0.05, rolling.v, rolling.spinR, tStar));
    // 0.2 %: while sliding the force is the Coulomb cap, exact in both forms.
    CHECK(sliding.v == Approx(v0 - mu * kG * 0.05).epsilon(0.002));
    CHECK(sliding.spinR == Approx(2.5 * mu * kG * 0.05).epsilon(0.002));
    CHECK(rolling.v == Approx(5.0 / 7.0 * v0).epsilon(0.002));
    CHECK(rolling.spinR == Approx(rolling.v).epsilon(0.002));
  }
}

TEST_CASE("history-free friction: on an incline too steep to roll on, a grain slides at g (sin - mu cos)",
          "[physics][friction][disks]") {
  // mu = 0.1, theta = 30 degrees: rolling would need mu >= tan(theta) f / (1 + f) (0.192 disk,
  // 0.165 sphere), so the grain slides: a = g (sin theta - mu cos theta), and the friction
  // mu m g cos(theta) spins it up at omega r = mu g cos(theta) t / f.
  const double mu = 0.1, theta = 30.0 * kPi / 180.0, T = 0.1;
  for (int dim : {2, 3}) {
    const double f = dim == 2 ? 0.5 : 0.4;
    for (const char* history : {"full", "none"}) {
      const Motion m = runTo(inclineScene(dim, history, mu, theta), T);
      const double a = kG * (std::sin(theta) - mu * std::cos(theta)), spin = mu * kG * std::cos(theta) * T / f;
      INFO(fmt::format("{}D, history {}: v = {:.6f} m/s (a T = {:.6f}), omega r = {:.6f} ({:.6f})", dim, history, m.v,
                       a * T, m.spinR, spin));
      CHECK(m.v == Approx(a * T).epsilon(0.002));
      CHECK(m.spinR == Approx(spin).epsilon(0.002));
    }
  }
}

TEST_CASE("history-free friction: rolling down an incline at g sin / (1 + f), creeping as the stick predicts",
          "[physics][friction][disks]") {
  // mu = 0.5, theta = 20 degrees: the grain rolls, a = g sin(theta) / (1 + f). Rolling needs the
  // static force F = m g sin(theta) f / (1 + f); without history only a sliding contact point
  // pushes back, with eta = kStickRate m / dt (m_eff = m against a wall), so the contact point
  // the kernel sees creeps at u = F / eta, steady after a few steps. The kernel sees v predicted
  // at the new step but w half a step behind it (kickDrift), so the state's own v - w r is
  // u - (dt/2) r alpha, r alpha = F / (f m) = a: with history u is 0 and v - w r = -a dt/2.
  const double mu = 0.5, theta = 20.0 * kPi / 180.0, T = 0.2;
  for (int dim : {2, 3}) {
    const double f = dim == 2 ? 0.5 : 0.4, a = kG * std::sin(theta) / (1.0 + f), force = a * f;  // F / m
    const Motion full = runTo(inclineScene(dim, "full", mu, theta), T);
    const Motion none = runTo(inclineScene(dim, "none", mu, theta), T);
    const double creep = force * none.dt / static_cast<double>(kStickRate);
    const double seenFull = full.v - full.spinR + 0.5 * full.dt * a, seenNone = none.v - none.spinR + 0.5 * none.dt * a;
    INFO(fmt::format(
        "{}D: v = {:.6f} (full) {:.6f} (none) m/s, a T = {:.6f}; contact point seen at {:.4g} (full) {:.4g} "
        "(none) m/s, predicted creep {:.4g}",
        dim, full.v, none.v, a * T, seenFull, seenNone, creep));
    CHECK(full.v == Approx(a * T).epsilon(0.001));
    CHECK(none.v == Approx(a * T).epsilon(0.001));
    // With history the contact point sticks (the spring holds it); without, it creeps.
    CHECK(std::abs(seenFull) < 0.02 * creep);
    CHECK(seenNone == Approx(creep).epsilon(0.01));
  }
}

TEST_CASE("history-free friction: a poured frictional bed comes to rest as the one with history does",
          "[physics][friction]") {
  // 600 spheres (r = 2 mm, mu = 0.5) poured into a 4 cm square box: each grain of the bed has
  // several touching neighbours, whose viscous sticks add up (the stick's fraction is chosen
  // for up to 8). Both beds settle: kinetic energy below 1e-5 of the pour's potential energy
  // scale (about 0.1 of it while grains fall), and bed tops within two grain radii of each other.
  const std::string base = R"(
[simulation]
until = 0.6
friction_history = "{}"
[grain]
density = 2500
kn = 2e4
ks = 2e4
restitution = 0.5
friction = 0.5
[walls]
kn = 2e4
ks = 2e4
restitution = 0.5
friction = 0.5
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[wall]]
name = "left"
type = "plane"
point = [-0.02, 0, 0]
normal = [1, 0, 0]
[[wall]]
name = "right"
type = "plane"
point = [0.02, 0, 0]
normal = [-1, 0, 0]
[[wall]]
name = "back"
type = "plane"
point = [0, 0, -0.02]
normal = [0, 0, 1]
[[wall]]
name = "front"
type = "plane"
point = [0, 0, 0.02]
normal = [0, 0, -1]
[[emitter]]
min = [-0.018, 0.003, -0.018]
max = [0.018, 0.06, 0.018]
radius = 0.002
batches = 2
interval = 0.1
per_batch = 300
)";
  double top[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    World w(parseScene(fmt::format(fmt::runtime(base), k == 0 ? "full" : "none"), "bed"));
    w.advanceTo(0.6);
    const Particles& p = w.particles();
    REQUIRE(p.size() == 600);
    double ke = w.diagnostics().kineticEnergy, m = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      top[k] = std::max(top[k], p.py(i) + static_cast<double>(p.rec[i].radius));
      m += 1.0 / static_cast<double>(p.rec[i].invMass);
    }
    const double scale = m * kG * 0.06;  // J: the pour's potential energy scale
    INFO(fmt::format("history {}: kinetic energy {:.3g} J ({:.3g} of m g h), top {:.5f} m", k == 0 ? "full" : "none",
                     ke, ke / scale, top[k]));
    CHECK(std::isfinite(ke));
    CHECK(ke < 1e-5 * scale);
  }
  CHECK(std::abs(top[0] - top[1]) < 2.0 * 0.002);
}
