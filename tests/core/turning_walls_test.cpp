// Turning walls and hollow cylinders in a running world: the surface velocity a contact sees
// (a turntable, a drum), a grain settling in a 2D drum, the rebuild trigger against a fast
// paddle, checkpoint restarts, and the scene fields.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"
#include "support/helpers.hpp"

using namespace dem;

namespace {

Eigen::Vector3d position(const World& w, std::size_t i) {
  const Particles& p = w.particles();
  return {p.px(i), p.py(i), p.pz(i)};
}
Eigen::Vector3d velocity(const World& w, std::size_t i) {
  const Particles& p = w.particles();
  return {p.vx[i], p.vy[i], p.vz[i]};
}
Eigen::Vector3d spin(const World& w, std::size_t i) {
  const SpinRecord& s = w.particles().spin[i];
  return {static_cast<double>(s.wx), static_cast<double>(s.wy), static_cast<double>(s.wz)};
}

// Velocity of grain i's material point at its contact with a surface whose normal (towards the
// grain) is n: v + w x (-r n).
Eigen::Vector3d contactPointVelocity(const World& w, std::size_t i, const Eigen::Vector3d& n) {
  const double r = static_cast<double>(w.particles().rec[i].radius);
  return velocity(w, i) + spin(w, i).cross(-r * n);
}

// Soft contacts (the wall contact lasts 0.7 ms, so a test takes a few hundred steps), with a
// tangential dashpot that damps the stuck contact's spring (damping ratio ~0.2).
const char* kSoftMaterial = R"(
[grain]
density = 1000.0
kn = 1e4
ks = 1e4
restitution = 0.5
friction = 0.8
[walls]
kn = 1e4
ks = 1e4
restitution = 0.5
friction = 0.8
tangential_damping = 1000.0
)";

}  // namespace

TEST_CASE("turntable: a frictional grain is carried along omega x r, at 2/7 of it once it rolls", "[turn][physics]") {
  // A plane y = 0 spinning at Omega about y under a sphere resting at radius r0 = 0.1 m: the
  // surface slides under it at Omega x r0 = (0, 0, -0.1) m/s. Friction drags the contact point
  // up to the surface speed; its velocity grows (7/2) F/m (translation plus the spin's r^2/I =
  // 5/2), so when slip stops the centre has 2/7 of it, and a rolling ball on a turntable then
  // circles the axis at 2/7 Omega (v = 2/7 Omega x r holds from then on).
  const double omega = 1.0, r0 = 0.1, r = 0.005;
  const std::string text = fmt::format(R"(
[simulation]
until = 1.0
gravity = [0, -9.81, 0]
{}
[[wall]]
name = "table"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
angular_velocity = [0, {}, 0]
[[particle]]
position = [{}, {}, 0]
radius = {}
)",
                                       kSoftMaterial, omega, r0, r, r);
  World w(parseScene(text, "turntable"));
  REQUIRE(w.effects().has(Effect::MovingWalls));
  const Eigen::Vector3d axis(0, omega, 0), n(0, 1, 0);
  // While it slips, the wall's tangential force on the grain points along the surface velocity
  // (-z); most of it is the tangential dashpot (Eq. 4's, not capped by Coulomb's limit).
  for (int k = 0; k < 5; ++k) w.step();
  const Diagnostics d = w.diagnostics();
  const double weight = 9.81 / static_cast<double>(w.particles().rec[0].invMass);
  INFO("wall force " << d.wallForce[0] << ", " << d.wallForce[1] << ", " << d.wallForce[2] << " N; weight " << weight);
  CHECK(d.wallForce[2] < 0.0);
  CHECK(std::abs(d.wallForce[0]) < 0.01 * std::abs(d.wallForce[2]));
  w.advanceTo(0.05);
  // Slip gone: the contact point moves with the table (within 1 % of Omega r0).
  const Eigen::Vector3d x = position(w, 0);
  const Eigen::Vector3d surface = axis.cross(x - r * n);
  const Eigen::Vector3d slip = contactPointVelocity(w, 0, n) - surface;
  INFO("slip " << slip.transpose() << " m/s");
  CHECK(slip.norm() < 0.01 * omega * r0);
  // The centre: 2/7 of Omega x r, within 3 %.
  const Eigen::Vector3d expected = 2.0 / 7.0 * axis.cross(x);
  INFO("v " << velocity(w, 0).transpose() << ", 2/7 Omega x r " << expected.transpose());
  CHECK((velocity(w, 0) - expected).norm() < 0.03 * expected.norm());
}

TEST_CASE("drum: the shell drags a resting grain towards its surface speed omega R", "[turn][drum][physics]") {
  // A sphere resting at the bottom of a drum (inside cylinder, R = 0.1 m, axis z) spinning at
  // Omega = 2 rad/s: the shell moves under it at Omega R = 0.2 m/s along +x. Friction pushes it
  // along +x until its contact point moves with the shell; its centre then has 2/7 of the speed
  // (as on the turntable; the bowl's curvature and gravity change that by ~1 % in 15 ms).
  const double omega = 2.0, R = 0.1, r = 0.005;
  const std::string text = fmt::format(R"(
[simulation]
until = 1.0
gravity = [0, -9.81, 0]
{}
[[wall]]
name = "drum"
type = "cylinder"
a = [0, 0, -0.02]
b = [0, 0, 0.02]
radius = {}
inside = true
angular_velocity = [0, 0, {}]
[[particle]]
position = [0, {}, 0]
radius = {}
)",
                                       kSoftMaterial, R, omega, -R + r, r);
  World w(parseScene(text, "drum"));
  for (int k = 0; k < 5; ++k) w.step();
  const Diagnostics d = w.diagnostics();
  INFO("wall force " << d.wallForce[0] << ", " << d.wallForce[1] << " N");
  CHECK(d.wallForce[0] > 0.0);
  CHECK(d.wallForce[1] > 0.0);  // and the shell holds it up
  w.advanceTo(0.015);
  const Eigen::Vector3d x = position(w, 0);
  const Eigen::Vector3d n = -Eigen::Vector3d(x.x(), x.y(), 0.0).normalized();  // towards the axis
  const Eigen::Vector3d surface = Eigen::Vector3d(0, 0, omega).cross(x - r * n);
  const Eigen::Vector3d slip = contactPointVelocity(w, 0, n) - surface;
  INFO("slip " << slip.transpose() << " m/s, surface " << surface.transpose());
  CHECK(surface.x() == Approx(omega * R).epsilon(0.01));
  CHECK(slip.norm() < 0.01 * omega * R);
  CHECK(velocity(w, 0).x() == Approx(2.0 / 7.0 * omega * R).epsilon(0.03));
  CHECK(std::abs(velocity(w, 0).z()) < 1e-9);
}

TEST_CASE("2D drum: a disk dropped inside a circle stays inside and settles at its bottom", "[drum][disks][physics]") {
  // A frictionless disk dropped from the axis height into a circle of R = 0.05 m: it must never
  // sink into the shell (overlap at most 10 % of r) and come to rest at y = -(R - r) - m g / k.
  const double R = 0.05, r = 0.005, kn = 3e6;
  const std::string text = fmt::format(R"(
[simulation]
dimension = 2
until = 1.0
gravity = [0, -9.81, 0]
[grain]
restitution = 0.5
[walls]
kn = {}
restitution = 0.5
[[wall]]
name = "drum"
type = "cylinder"
a = [0, 0, -0.01]
b = [0, 0, 0.01]
radius = {}
inside = true
[[particle]]
position = [0, 0.02, 0]
radius = {}
)",
                                       kn, R, r);
  World w(parseScene(text, "drum2d"));
  double deepest = 0.0;
  while (w.time() < 1.0) {
    REQUIRE_FALSE(any(w.step(), StepStatus::NonFinite));
    const Eigen::Vector3d x = position(w, 0);
    deepest = std::max(deepest, std::hypot(x.x(), x.y()) + r - R);
  }
  const double m = 1.0 / static_cast<double>(w.particles().rec[0].invMass);
  const double rest = -(R - r) - m * 9.81 / kn;
  INFO("deepest overlap " << deepest << " m; y " << position(w, 0).y() << ", expected " << rest);
  CHECK(deepest < 0.1 * r);
  CHECK(position(w, 0).y() == Approx(rest).margin(1e-7));
  CHECK(std::abs(position(w, 0).x()) < 1e-9);
}

TEST_CASE("rebuild trigger: a fast paddle turning onto a grain hits it, as with a rebuild every step",
          "[turn][physics]") {
  // A paddle 0.1 m long turning at 20 rad/s about its end (tip 2 m/s) sweeps onto a grain at
  // rest 0.06 m from the pivot, far beyond the skin when the list was built. Only the turn can
  // trigger a rebuild here (no gravity, the grain still): about arc / skin of them, each
  // putting the grain on the paddle's candidates in time. The hit must give the same grain
  // velocity as a run whose skin is so small that every step rebuilds, keep the overlap under
  // the undamped impact's v sqrt(m / k), and send the grain off at about (1 + e) of the face's
  // normal speed 1.2 m/s.
  auto run = [](double skin, double& deepest, std::uint64_t& early) {
    const std::string text = fmt::format(R"(
[simulation]
until = 0.1
gravity = [0, 0, 0]
{}
[grain]
restitution = 0.5
[walls]
restitution = 0.5
[[wall]]
name = "paddle"
type = "prism"
vertices = [[0, -0.005], [0.1, -0.005], [0.1, 0.005], [0, 0.005]]
z = [-0.01, 0.01]
pivot = [0, 0, 0]
angular_velocity = [0, 0, 20]
[[particle]]
position = [0, 0.06, 0]
radius = 0.005
)",
                                         skin > 0.0 ? fmt::format("skin = {}", skin) : "");
    World w(parseScene(text, "paddle"));
    deepest = 0.0;
    while (w.time() < 0.1) {
      REQUIRE_FALSE(any(w.step(), StepStatus::NonFinite));
      deepest = std::max(deepest, w.diagnostics().maxOverlap);
      if (w.time() < 0.06) early = w.rebuilds();
    }
    return w;
  };
  double deep = 0.0, deepEvery = 0.0;
  std::uint64_t early = 0, earlyEvery = 0;
  const World w = run(0.0, deep, early);
  const World every = run(5e-6, deepEvery, earlyEvery);  // the tip moves ~9e-6 m a step
  // Before the hit (at 0.07 s) the turn alone rebuilds: once per skin of the farthest corner's
  // arc, 1.2 rad x 0.10012 m by 0.06 s over a skin of 0.4 r = 2 mm, plus the first build.
  const double skin = 0.4 * 0.005, arc = 20.0 * 0.06 * std::hypot(0.1, 0.005);
  INFO("rebuilds to 0.06 s " << early << ", in all " << w.rebuilds() << " (every step: " << every.rebuilds() << " of "
                             << every.steps() << ")");
  CHECK(early >= static_cast<std::uint64_t>(arc / skin));
  CHECK(early <= static_cast<std::uint64_t>(arc / skin) + 2);
  CHECK(every.rebuilds() >= every.steps());
  const Eigen::Vector3d v = velocity(w, 0), ve = velocity(every, 0);
  INFO("v " << v.transpose() << ", every step " << ve.transpose());
  CHECK((v - ve).norm() < 1e-6 * ve.norm());
  CHECK(v.norm() == Approx(1.5 * 20.0 * 0.06).epsilon(0.1));
  const double m = 1.0 / static_cast<double>(w.particles().rec[0].invMass);
  const double bound = 20.0 * 0.065 * std::sqrt(m / 3e6);  // the face's speed at the grain's far side
  INFO("deepest overlap " << deep << " m, bound " << bound);
  CHECK(deep > 0.0);
  CHECK(deep < bound);
  CHECK(deep == Approx(deepEvery).epsilon(1e-6));
}

TEST_CASE("checkpoint: a drum with a turning paddle restarts bit for bit", "[turn][checkpoint]") {
  const std::string dir = dem::test::scratchDir("checkpoint-turn");
  const std::string text = R"(
name = "churn"
[simulation]
until = 1.0
gravity = [0, -9.81, 0]
[grain]
restitution = 0.5
friction = 0.4
kn = 1e4
ks = 1e4
[walls]
restitution = 0.5
friction = 0.4
kn = 1e4
ks = 1e4
[[wall]]
name = "drum"
type = "cylinder"
a = [0, 0, -0.01]
b = [0, 0, 0.01]
radius = 0.05
inside = true
angular_velocity = [0, 0, 3]
[[wall]]
name = "front"
type = "plane"
point = [0, 0, -0.01]
normal = [0, 0, 1]
[[wall]]
name = "back"
type = "plane"
point = [0, 0, 0.01]
normal = [0, 0, -1]
[[wall]]
name = "paddle"
type = "prism"
vertices = [[0.015, -0.002], [0.045, -0.002], [0.045, 0.002], [0.015, 0.002]]
z = [-0.01, 0.01]
pivot = [0, 0, 0]
angular_velocity = [0, 0, 3]
velocity = [0, 0.001, 0]
[[emitter]]
min = [-0.025, -0.04, -0.008]
max = [0.025, -0.005, 0.008]
radius = 0.003
batches = 1
)";
  World straight(parseScene(text, "churn"));
  REQUIRE(straight.particles().size() > 20);
  straight.advanceTo(0.1);
  World first(parseScene(text, "churn"));
  first.advanceTo(0.05);
  const std::string path = dir + "/churn.bin";
  first.writeCheckpoint(path);
  World resumed = World::readCheckpoint(path);
  CHECK(resumed.stateHash() == first.stateHash());
  CHECK(resumed.walls()[3].angle == first.walls()[3].angle);
  resumed.advanceTo(0.1);
  CHECK(resumed.steps() == straight.steps());
  CHECK(resumed.rebuilds() == straight.rebuilds());
  CHECK(resumed.stateHash() == straight.stateHash());
  CHECK(resumed.walls()[3].angle == straight.walls()[3].angle);
  // The angle is |omega| t from the step count.
  CHECK(straight.walls()[3].angle == 3.0 * (static_cast<double>(straight.steps()) * straight.timeStep().dt));
  CHECK(straight.walls()[0].angle == straight.walls()[3].angle);
}

TEST_CASE("turning and hollow walls: scene fields, --set and refusals", "[turn][input]") {
  const std::string base = R"(
[simulation]
until = 0.01
[[wall]]
name = "drum"
type = "cylinder"
a = [0, 0, -0.02]
b = [0, 0, 0.02]
radius = 0.1
inside = true
[[particle]]
position = [0, 0, 0]
radius = 0.005
)";
  SceneSpec s = parseScene(base, "drum");
  REQUIRE(s.walls.size() == 1);
  CHECK(std::get<Cylinder>(s.walls[0].shape).inside);
  CHECK(s.walls[0].angularVelocity.norm() == 0.0);
  CHECK_FALSE(s.walls[0].pivot.has_value());
  // --set reaches the new fields by the wall's name.
  SceneSpec set = parseScene(base, "drum",
                             {parseFieldOverride("wall.drum.angular_velocity=[0, 0, 1.5]"),
                              parseFieldOverride("wall.drum.pivot=[0, 0, 0.001]")});
  CHECK(set.walls[0].angularVelocity == Eigen::Vector3d(0, 0, 1.5));
  CHECK(*set.walls[0].pivot == Eigen::Vector3d(0, 0, 0.001));
  CHECK_NOTHROW(World(set));  // spins about its axis with the pivot on it
  CHECK_THROWS_WITH(World(parseScene(base, "drum",
                                     {parseFieldOverride("wall.drum.pivot=[0.01, 0, 0]"),
                                      parseFieldOverride("wall.drum.angular_velocity=[0, 0, 1]")})),
                    Catch::Contains("'drum'") && Catch::Contains("own axis"));
  // Refusals name the field.
  const std::string plane = R"(
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
)";
  CHECK_THROWS_WITH(parseScene(plane + "inside = true\n", "p"),
                    Catch::Contains("wall[0].inside") && Catch::Contains("cylinders and meshes only"));
  CHECK_THROWS_WITH(parseScene(plane + "angular_velocity = [0, nan, 0]\n", "p"),
                    Catch::Contains("wall[0].angular_velocity") && Catch::Contains("finite"));
  CHECK_THROWS_WITH(parseScene(plane + "angular_velocity = [0, 1]\n", "p"),
                    Catch::Contains("wall[0].angular_velocity"));
  const std::string disks = R"(
[simulation]
dimension = 2
[[particle]]
position = [0, 0.01, 0]
radius = 0.005
)";
  CHECK_THROWS_WITH(World(parseScene(disks + plane + "angular_velocity = [0, 1, 0]\n", "p")),
                    Catch::Contains("'floor'") && Catch::Contains("about z only"));
  CHECK_THROWS_WITH(World(parseScene(disks.substr(0, disks.find("dimension")) + disks.substr(disks.find("[[particle")) +
                                         plane + "angular_velocity = [1, 0, 0]\n",
                                     "p")),
                    Catch::Contains("'floor'") && Catch::Contains("other than its normal"));
  // A wall that turns and translates is fine.
  const std::string both = R"(
[simulation]
until = 0.01
[[particle]]
position = [0, 0.05, 0]
radius = 0.005
[[wall]]
name = "plate"
type = "box"
min = [-0.02, -0.01, -0.01]
max = [0.02, 0.0, 0.01]
angular_velocity = [0, 0, 2]
velocity = [0, 0.1, 0]
)";
  World w(parseScene(both, "both"));
  w.advanceTo(0.01);
  CHECK(w.walls()[0].angle > 0.0);
  CHECK(w.walls()[0].displacement.y() == Approx(0.001).epsilon(0.01));
}

TEST_CASE("the drum demo: a turning hollow shell in the rolling regime, its grains placed inside", "[drum][scene]") {
  const SceneSpec s = loadScene(std::string(DEM_SOURCE_DIR) + "/assets/scenes/demos/drum.toml");
  World w(s);
  const Wall& shell = w.walls()[0];
  const Cylinder& c = std::get<Cylinder>(shell.shape);
  REQUIRE(c.inside);
  // Froude number omega^2 R / g in the rolling range asked of the demo.
  const double froude = shell.angularVelocity.squaredNorm() * c.radius / 9.81;
  CHECK(froude >= 0.01);
  CHECK(froude <= 0.05);
  CHECK(w.plannedParticles() >= 1000);
  CHECK(w.plannedParticles() <= 6000);
  // Every grain of the first batch lies inside the shell, clear of it.
  REQUIRE(w.particles().size() > 0);
  for (std::size_t i = 0; i < w.particles().size(); ++i) {
    const Eigen::Vector3d x = position(w, i);
    CHECK(std::hypot(x.x(), x.y()) + static_cast<double>(w.particles().rec[i].radius) <= c.radius);
  }
}

TEST_CASE("turntable: rolling resistance brakes a grain's spin relative to the table, not to the ground",
          "[turn][rolling][physics]") {
  // A grain co-rotating with a turntable (v = Omega x r, w = Omega) is at rest on it: no
  // rolling torque may act. Braking its spin against the ground instead would stop its y spin
  // in ~2 ms (mu_r r m g / I = 490 rad/s^2 here).
  const double omega = 1.0, r0 = 0.1, r = 0.005;
  const std::string text = fmt::format(R"(
[simulation]
gravity = [0, -9.81, 0]
{}
rolling_friction = 0.1
[[wall]]
name = "table"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
angular_velocity = [0, {}, 0]
[[particle]]
position = [{}, {}, 0]
velocity = [0, 0, {}]
angular_velocity = [0, {}, 0]
radius = {}
)",
                                       kSoftMaterial, omega, r0, r, -omega * r0, omega, r, r);
  World w(parseScene(text, "turntable_rolling"));
  REQUIRE(w.effects().has(Effect::RollingResistance));
  w.advanceTo(0.3);
  INFO("spin " << spin(w, 0).transpose() << " rad/s");
  CHECK(spin(w, 0).y() == Approx(omega).epsilon(0.02));
  // Still carried round: 0.3 rad of the circle, within 2 %.
  const Eigen::Vector3d x = position(w, 0);
  CHECK(std::atan2(-x.z(), x.x()) == Approx(0.3 * omega).epsilon(0.02));
}
