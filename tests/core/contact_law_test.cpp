// The paper's contact law (Eqs. 3-5) against analytic solutions.
#include <cmath>
#include <cstdio>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/scenes/packing.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/simd/records.hpp"
#include "core/world.hpp"

using namespace dem;

namespace {

constexpr double kPi = 3.14159265358979323846;
double mass(double r) { return 1000.0 * 4.0 / 3.0 * kPi * r * r * r; }

// Two grains approaching head-on along x, no gravity (sim: more [simulation] fields).
std::string collisionScene(double r1, double r2, double v, double restitution, double dt, const std::string& sim = "") {
  return fmt::format(R"(
[simulation]
gravity = [0, 0, 0]
dt = {dt}
{sim}
[grain]
kn = 5.5e5
restitution = {e}
[[particle]]
position = [0, 0, 0]
velocity = [{v}, 0, 0]
radius = {r1}
[[particle]]
position = [{gap}, 0, 0]
velocity = [{mv}, 0, 0]
radius = {r2}
)",
                     fmt::arg("dt", dt), fmt::arg("e", restitution), fmt::arg("v", v), fmt::arg("mv", -v),
                     fmt::arg("r1", r1), fmt::arg("r2", r2), fmt::arg("gap", r1 + r2 + 2e-4), fmt::arg("sim", sim));
}

struct Collision {
  double contactTime, restitution, momentumBefore, momentumAfter;
};

Collision collide(double r1, double r2, double v, double e, double dt, const std::string& sim = "") {
  World w(parseScene(collisionScene(r1, r2, v, e, dt, sim), "collision"));
  const Particles& p = w.particles();
  auto byId = [&](std::uint32_t id) { return p.id[0] == id ? 0u : 1u; };
  auto overlap = [&]() { return static_cast<double>(p.rec[0].radius + p.rec[1].radius) - std::abs(p.px(1) - p.px(0)); };
  auto relV = [&]() { return p.vx[byId(0)] - p.vx[byId(1)]; };
  auto momentum = [&]() { return p.vx[0] / double(p.rec[0].invMass) + p.vx[1] / double(p.rec[1].invMass); };
  Collision c{};
  c.momentumBefore = momentum();
  double v0 = relV();
  double tIn = -1, tOut = -1, prev = overlap(), prevT = w.time();
  while (tOut < 0 && w.time() < 0.5) {
    w.step();
    double o = overlap();
    // Interpolate the zero crossings of the overlap: O(dt^2) contact times.
    if (prev <= 0 && o > 0) tIn = prevT + (w.time() - prevT) * (-prev) / (o - prev);
    if (prev > 0 && o <= 0 && tIn >= 0) tOut = prevT + (w.time() - prevT) * prev / (prev - o);
    prev = o;
    prevT = w.time();
  }
  REQUIRE(tOut > 0);
  c.contactTime = tOut - tIn;
  c.restitution = -relV() / v0;
  c.momentumAfter = momentum();
  return c;
}

}  // namespace

TEST_CASE("binary collision: restitution and contact time match Eq. 3 within 1 % at dt = t_c/50", "[physics]") {
  double r = 0.005;
  double mEff = 0.5 * mass(r);
  for (double e : {0.9, 0.5, 0.2}) {
    double muN = muNFromRestitution(e, 5.5e5, mEff);
    double tc = contactTime(5.5e5, muN, mEff);
    Collision c = collide(r, r, 0.5, e, tc / 50.0);
    INFO(fmt::format("e = {}: measured e = {:.5f}, t_c = {:.5e} s (analytic {:.5e})", e, c.restitution, c.contactTime,
                     tc));
    CHECK(c.restitution == Approx(e).epsilon(0.01));
    CHECK(c.contactTime == Approx(tc).epsilon(0.01));
    CHECK(restitutionOf(5.5e5, muN, mEff) == Approx(e).epsilon(1e-12));
  }
}

TEST_CASE("binary collision of unequal grains conserves momentum to round-off", "[physics]") {
  double r1 = 0.005, r2 = 0.008;
  double mEff = mass(r1) * mass(r2) / (mass(r1) + mass(r2));
  // Grains of different mass: the dashpot follows this pair's effective mass (LinearPairLaw),
  // so the pair gets the asked restitution, not the lightest pair's.
  double muN = muNFromRestitution(0.6, 5.5e5, mEff);
  double tc = contactTime(5.5e5, muN, mEff);
  Collision c = collide(r1, r2, 0.7, 0.6, tc / 50.0);
  double scale = 0.7 * (mass(r1) + mass(r2));
  // Forces are fp32 and equal and opposite by construction; velocities are double.
  CHECK(std::abs(c.momentumAfter - c.momentumBefore) < 1e-7 * scale);
  CHECK(c.restitution == Approx(restitutionOf(5.5e5, muN, mEff)).epsilon(0.01));
  CHECK(c.contactTime == Approx(tc).epsilon(0.01));
}

TEST_CASE("2D binary collision: contact time and restitution of disks within 1 % at dt = t_c/50", "[physics][disks]") {
  // Disks of mass rho pi r^2 t: t_c = pi / sqrt(k / m_eff - mu_n^2 / 4) with m_eff = m / 2 (equal
  // disks) or m1 m2 / (m1 + m2), at 1 m (PFC2D's thickness, the default) and 5 mm.
  for (double t : {1.0, 0.005})
    for (double r2 : {0.005, 0.008}) {
      const double r1 = 0.005;
      const double m1 = 1000.0 * kPi * r1 * r1 * t, m2 = 1000.0 * kPi * r2 * r2 * t;
      const double mEff = m1 * m2 / (m1 + m2);
      const double muN = muNFromRestitution(0.5, 5.5e5, mEff);
      const double tc = contactTime(5.5e5, muN, mEff);
      Collision c = collide(r1, r2, 0.5, 0.5, tc / 50.0, fmt::format("dimension = 2\nthickness = {}", t));
      INFO(fmt::format("t = {} m, r2 = {} m: t_c = {:.5e} s (analytic {:.5e}), e = {:.5f}", t, r2, c.contactTime, tc,
                       c.restitution));
      CHECK(c.contactTime == Approx(tc).epsilon(0.01));
      CHECK(c.restitution == Approx(0.5).epsilon(0.01));
      CHECK(std::abs(c.momentumAfter - c.momentumBefore) < 1e-7 * 0.5 * (m1 + m2));
    }
}

TEST_CASE("free fall follows the exact parabola", "[physics]") {
  World w(parseScene(R"(
[simulation]
dt = 1e-5
[[particle]]
position = [0, 1.0, 0]
velocity = [0.3, 2.0, 0]
radius = 0.005
)",
                     "fall"));
  w.advanceTo(0.3);
  const Particles& p = w.particles();
  double t = w.time();
  double y = 1.0 + 2.0 * t - 0.5 * 9.81 * t * t;
  double x = 0.3 * t;
  // Velocity Verlet is exact for constant acceleration; what is left is double round-off.
  CHECK(std::abs(p.py(0) - y) < 1e-10);
  CHECK(std::abs(p.px(0) - x) < 1e-10);
  CHECK(p.vy[0] == Approx(2.0 - 9.81 * t).margin(1e-10));
}

TEST_CASE("a sliding sphere on a frictional floor ends up rolling at 5/7 of its speed", "[physics][friction]") {
  double r = 0.005, m = mass(r), kw = 3e6;
  double rest = r - m * 9.81 / kw;  // centre height of a grain resting on the floor
  World w(parseScene(fmt::format(R"(
[simulation]
dt = 2e-6
[grain]
friction = 0.3
[walls]
kn = 3e6
ks = 3e6
restitution = 0.3
friction = 0.3
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[particle]]
position = [0, {}, 0]
velocity = [1.0, 0, 0]
radius = {}
)",
                                 rest, r),
                     "rolling"));
  REQUIRE(w.particles().hasRotation());
  w.advanceTo(0.25);  // sliding stops after 2 v0 / (7 mu g) = 0.097 s
  const Particles& p = w.particles();
  double v = p.vx[0];  // m/s
  INFO(fmt::format("v = {:.5f} m/s, omega r = {:.5f} m/s", v, -double(p.spin[0].wz) * r));
  CHECK(v == Approx(5.0 / 7.0).epsilon(0.01));
  CHECK(-double(p.spin[0].wz) * r == Approx(v).epsilon(0.01));  // rolling without slip
}

TEST_CASE("a resting bed: the floor carries the total weight within 0.5 %", "[physics]") {
  // The benchmark's packing at small size: a touching fcc bed in a walled box, restitution 0.5.
  PackingOptions po;
  po.particles = 250;
  World w(packingScene(po));
  w.advanceTo(0.05);
  INFO(fmt::format("kinetic energy after settling {:.3g} J", w.diagnostics().kineticEnergy));
  double weight = 0.0;
  for (std::size_t i = 0; i < w.particles().size(); ++i) weight += 9.81 / double(w.particles().rec[i].invMass);
  // Average the floor force over 0.02 s so the remaining elastic ringing cancels.
  double sum = 0;
  int n = 0;
  for (; n < 4000; ++n) {
    w.step();
    sum += w.diagnostics().wallForce[1];
  }
  double floor = sum / n;
  INFO(fmt::format("{} grains: floor force {:.5f} N, weight {:.5f} N", w.particles().size(), floor, weight));
  CHECK(w.particles().size() == 250);
  CHECK(floor == Approx(weight).epsilon(0.005));

  // Precision: the same bed lifted to y = 1 m (a tower). Overlaps from fp32 absolute
  // coordinates, from double coordinates with an fp32 difference, and from what the kernels do:
  // fixed-point coordinates in a frame covering a 1.2 m tower (PositionFrame), whose exact
  // integer difference is rounded once to fp32.
  const Particles& p = w.particles();
  const double lo[3] = {-0.1, 0.0, -0.1}, hi[3] = {0.1, 1.2, 0.1};
  const PositionFrame frame = PositionFrame::covering(lo, hi, 0.0);
  double errF = 0, errD = 0, errK = 0, overlapSum = 0;
  int pairs = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      double rs = double(p.rec[i].radius) + double(p.rec[j].radius);
      auto dist = [](double ax, double ay, double az, double bx, double by, double bz) {
        return std::sqrt((ax - bx) * (ax - bx) + (ay - by) * (ay - by) + (az - bz) * (az - bz));
      };
      double exact = rs - dist(p.px(i), p.py(i), p.pz(i), p.px(j), p.py(j), p.pz(j));
      if (exact <= 0) continue;
      auto f = [](double v) { return static_cast<double>(static_cast<float>(v)); };
      double lifted = rs - dist(f(p.px(i)), f(p.py(i) + 1.0), f(p.pz(i)), f(p.px(j)), f(p.py(j) + 1.0), f(p.pz(j)));
      float dx = static_cast<float>(p.px(i) - p.px(j)), dy = static_cast<float>((p.py(i) + 1.0) - (p.py(j) + 1.0)),
            dz = static_cast<float>(p.pz(i) - p.pz(j));
      double viaDouble = rs - double(std::sqrt(dx * dx + dy * dy + dz * dz));
      float kx = fixedDifference(frame.quanta(p.px(i), 0), frame.quanta(p.px(j), 0), frame.quantum);
      float ky = fixedDifference(frame.quanta(p.py(i) + 1.0, 1), frame.quanta(p.py(j) + 1.0, 1), frame.quantum);
      float kz = fixedDifference(frame.quanta(p.pz(i), 2), frame.quanta(p.pz(j), 2), frame.quantum);
      double kernel = rs - double(std::sqrt(kx * kx + ky * ky + kz * kz));
      errF += std::abs(lifted - exact);
      errD += std::abs(viaDouble - exact);
      errK += std::abs(kernel - exact);
      overlapSum += exact;
      ++pairs;
    }
  double meanF = errF / pairs, meanD = errD / pairs, meanK = errK / pairs;
  std::printf(
      "precision (%d contacts, bed lifted to y = 1 m): mean overlap error %.2g m from fp32 absolute positions, "
      "%.2g m from double positions with an fp32 difference, %.2g m from the kernels' fixed point (quantum %.2g m); "
      "%.1f %%, %.3f %% and %.3f %% of a deep bed's 1e-6 m overlap\n",
      pairs, meanF, meanD, meanK, double(frame.quantum), 100 * meanF / 1e-6, 100 * meanD / 1e-6, 100 * meanK / 1e-6);
  CHECK(meanD < 1e-9);          // < 0.1 % of a deep bed's overlap
  CHECK(meanK < 1e-9);          // the kernels: as good, to within the quantum
  CHECK(meanF > 10.0 * meanK);  // what fp32 absolute coordinates would cost
}

TEST_CASE("rolling down an incline: a disk accelerates at 2/3 g sin(theta), a sphere at 5/7",
          "[physics][friction][disks]") {
  // A floor y = 0 under gravity tilted by theta = 20 degrees (the incline's frame). Rolling
  // without slip needs mu >= tan(theta) f/(1 + f), f = I/(m r^2): 0.121 (disk), 0.104 (sphere);
  // mu = 0.5. From rest, a = g sin(theta) / (1 + f); after 0.2 s v = a t, omega r = v, and the
  // kinetic energy (rotation included) is the potential energy lost, m g sin(theta) x.
  const double theta = 20.0 * kPi / 180.0, g = 9.81, r = 0.005, kw = 3e6, T = 0.2;
  for (int dim : {2, 3}) {
    const double m = dim == 2 ? 1000.0 * kPi * r * r : mass(r), f = dim == 2 ? 0.5 : 0.4;
    const double rest = r - m * g * std::cos(theta) / kw;  // resting on the floor
    World w(parseScene(fmt::format(R"(
[simulation]
dimension = {}
gravity = [{}, {}, 0]
[grain]
friction = 0.5
[walls]
kn = 3e6
ks = 3e6
restitution = 0.3
friction = 0.5
[[wall]]
name = "incline"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[particle]]
position = [0, {}, 0]
radius = {}
)",
                                   dim, g * std::sin(theta), -g * std::cos(theta), rest, r),
                       "incline"));
    REQUIRE(w.particles().hasRotation());
    w.advanceTo(T);
    const Particles& p = w.particles();
    const double a = g * std::sin(theta) / (1.0 + f);
    const double v = p.vx[0], x = p.px(0), spin = -static_cast<double>(p.spin[0].wz) * r;
    INFO(fmt::format("{}D: v = {:.6f} m/s (a t = {:.6f}), omega r = {:.6f} m/s, x = {:.6f} m (a t^2 / 2 = {:.6f})", dim,
                     v, a * w.time(), spin, x, 0.5 * a * w.time() * w.time()));
    // 0.1 % (measured: 4e-5 for the disk, 1e-5 for the sphere): the tangential spring starts
    // unstretched and rings for a few contact times before the grain rolls.
    CHECK(v == Approx(a * w.time()).epsilon(0.001));
    CHECK(x == Approx(0.5 * a * w.time() * w.time()).epsilon(0.001));
    CHECK(spin == Approx(v).epsilon(0.001));
    CHECK(w.diagnostics().kineticEnergy == Approx(m * g * std::sin(theta) * x).epsilon(0.001));
    // Rolling, the sphere is faster than the disk: 5/7 against 2/3 of g sin(theta).
    CHECK(a == Approx(g * std::sin(theta) * (dim == 2 ? 2.0 / 3.0 : 5.0 / 7.0)).epsilon(1e-12));
  }
}
