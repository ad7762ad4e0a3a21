// Sphere against prisms, planes and cylinders: face, edge and vertex contacts.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "core/geometry/wall_bins.hpp"
#include "core/geometry/wall_kernel.hpp"
#include "core/scenes/scene_file.hpp"

using namespace dem;

namespace {

WallKernel lozenge(double a) {
  Wall w;
  w.name = "pipe";
  w.shape = Prism{{{0, -a}, {a, 0}, {0, a}, {-a, 0}}, 0.0, 0.04};
  return makeWallKernel(w, {});
}

void checkNormal(const SurfaceDistance& d, double nx, double ny, double nz, double margin = 1e-12) {
  CHECK(d.nx == Approx(nx).margin(margin));
  CHECK(d.ny == Approx(ny).margin(margin));
  CHECK(d.nz == Approx(nz).margin(margin));
}

}  // namespace

TEST_CASE("sphere vs lozenge prism: face contact", "[geometry]") {
  double a = 0.025, s = 0.004, k = 1.0 / std::sqrt(2.0);
  WallKernel w = lozenge(a);
  // Centre of the face x + y = a, pushed out along its normal by s.
  SurfaceDistance d = surfaceDistance(w, a / 2 + s * k, a / 2 + s * k, 0.02, DepthMode::Use);
  CHECK(d.dist == Approx(s).epsilon(1e-12));
  checkNormal(d, k, k, 0);
}

TEST_CASE("sphere vs lozenge prism: edge (the pipe's corner line) contact", "[geometry]") {
  double a = 0.025, s = 0.003;
  WallKernel w = lozenge(a);
  SurfaceDistance d = surfaceDistance(w, a + s, 0.0, 0.02, DepthMode::Use);
  CHECK(d.dist == Approx(s).epsilon(1e-12));
  checkNormal(d, 1, 0, 0);
  // Edge between a side face and the z = 0 cap.
  d = surfaceDistance(w, a / 2 + 0.002, a / 2 + 0.002, -0.003, DepthMode::Use);
  double side = 0.004 / std::sqrt(2.0);
  CHECK(d.dist == Approx(std::hypot(side, 0.003)).epsilon(1e-12));
}

TEST_CASE("sphere vs lozenge prism: vertex contact", "[geometry]") {
  double a = 0.025;
  WallKernel w = lozenge(a);
  SurfaceDistance d = surfaceDistance(w, a + 0.003, 0.0, 0.04 + 0.004, DepthMode::Use);
  CHECK(d.dist == Approx(0.005).epsilon(1e-12));
  checkNormal(d, 0.6, 0, 0.8);
}

TEST_CASE("sphere vs prism: cap face, inside, and 2D depth mode", "[geometry]") {
  double a = 0.025;
  WallKernel w = lozenge(a);
  SurfaceDistance cap = surfaceDistance(w, 0.001, 0.002, -0.003, DepthMode::Use);
  CHECK(cap.dist == Approx(0.003).epsilon(1e-12));
  checkNormal(cap, 0, 0, -1);
  // A centre inside the pipe leaves through the nearest face.
  SurfaceDistance in = surfaceDistance(w, 0.001, 0.0, 0.02, DepthMode::Use);
  CHECK(in.dist == Approx(-(a - 0.001) / std::sqrt(2.0)).epsilon(1e-12));
  CHECK(in.nx > 0.0);
  // 2D disks ignore the depth: a point beyond the caps still sees the side face.
  SurfaceDistance flat = surfaceDistance(w, a + 0.002, 0.0, 5.0, DepthMode::Ignore);
  CHECK(flat.dist == Approx(0.002).epsilon(1e-12));
}

TEST_CASE("moving wall: distance follows its displacement", "[geometry]") {
  Wall floor;
  floor.name = "bottom";
  floor.shape = Plane{};
  floor.displacement = {0, -0.01, 0};
  WallKernel w = makeWallKernel(floor, {});
  CHECK(surfaceDistance(w, 0.3, 0.004, 0.1, DepthMode::Use).dist == Approx(0.014).epsilon(1e-12));
}

TEST_CASE("bounded plane: rim contact beyond its edge", "[geometry]") {
  Wall plate;
  plate.name = "guide";
  Plane pl;
  pl.point = {0, 0, 0};
  pl.normal = {0, 1, 0};
  pl.u = {1, 0, 0};
  pl.halfU = 0.05;
  pl.halfV = 0.02;
  plate.shape = pl;
  WallKernel w = makeWallKernel(plate, {});
  SurfaceDistance d = surfaceDistance(w, 0.053, 0.004, 0.0, DepthMode::Use);
  CHECK(d.dist == Approx(0.005).epsilon(1e-12));
  checkNormal(d, 0.6, 0.8, 0);
}

TEST_CASE("cylinder: side, cap and rim", "[geometry]") {
  Wall c;
  c.name = "rod";
  c.shape = Cylinder{{0, 0, 0}, {0, 0, 0.1}, 0.01};
  WallKernel w = makeWallKernel(c, {});
  CHECK(surfaceDistance(w, 0.013, 0, 0.05, DepthMode::Use).dist == Approx(0.003).epsilon(1e-12));
  CHECK(surfaceDistance(w, 0.0, 0.005, 0.104, DepthMode::Use).dist == Approx(0.004).epsilon(1e-12));
  CHECK(surfaceDistance(w, 0.013, 0, 0.104, DepthMode::Use).dist == Approx(0.005).epsilon(1e-12));
}

TEST_CASE("bad shapes are refused with the wall named", "[geometry]") {
  Wall w;
  w.name = "twisted";
  w.shape = Prism{{{0, 0}, {0, 1}, {1, 0}}, 0, 1};  // clockwise
  CHECK_THROWS_WITH(makeWallKernel(w, {}), Catch::Contains("twisted") && Catch::Contains("counter-clockwise"));
  w.shape = Cylinder{{0, 0, 0}, {0, 0, 1}, -0.1};
  CHECK_THROWS_WITH(makeWallKernel(w, {}), Catch::Contains("twisted") && Catch::Contains("radius"));
}

TEST_CASE("lozenge array: staggered pitch from the gap, half pipes clipped at the walls", "[geometry]") {
  SceneSpec s = parseScene(R"(
[[wall]]
name = "pipe"
type = "lozenge_array"
origin = [0, 0.1]
half_diagonal = 0.025
gap = 0.04
rows = 2
columns = 3
clip_x = [0, 0.319706]
[[particle]]
position = [0.1, 0.5, 0.0]
radius = 0.005
)",
                           "array");
  REQUIRE(s.walls.size() == 7);  // 3 + 4, the outer two of row 1 halved
  const auto& full = std::get<Prism>(s.walls[0].shape).polygon;
  const auto& half = std::get<Prism>(s.walls[3].shape).polygon;
  CHECK(full.size() == 4);
  CHECK(half.size() == 3);
  for (const auto& v : half) CHECK(v.x() >= 0.0);
  // Facing sides of diagonal neighbours are the gap L apart.
  WallKernel a = makeWallKernel(s.walls[0], {});
  const auto& up = std::get<Prism>(s.walls[4].shape).polygon;  // row 1, column 1: up and right
  double minGap = 1e9;
  for (const auto& v : up) minGap = std::min(minGap, surfaceDistance(a, v.x(), v.y(), 0.0, DepthMode::Ignore).dist);
  CHECK(minGap == Approx(0.04).epsilon(1e-9));
}

TEST_CASE("wall culls are exact: the box gap bounds the distance, the cutoff keeps every distance below it",
          "[geometry]") {
  // Random points around every shape kind, in 3D and 2D depth modes, with the walls displaced:
  // the rebuild skips a wall when the box gap exceeds the reach, the step passes r as cutoff,
  // so both must agree with the exact distance wherever it decides a contact.
  std::vector<WallKernel> walls;
  walls.push_back(lozenge(0.025));
  Wall column;  // a prism through all z
  column.name = "column";
  column.shape = Prism{{{-0.01, -0.02}, {0.02, -0.01}, {0.01, 0.02}}};
  walls.push_back(makeWallKernel(column, {}));
  Wall rim;
  rim.name = "shelf";
  rim.shape = Plane{{0.01, 0.02, 0.0}, Eigen::Vector3d(0.3, 1.0, 0.2), Eigen::Vector3d(1, 0, 0), 0.02, 0.01};
  walls.push_back(makeWallKernel(rim, {}));
  Wall side;
  side.name = "side";
  side.shape = Plane{{0.0, 0.0, 0.0}, Eigen::Vector3d(1.0, 0.5, 0.0)};
  walls.push_back(makeWallKernel(side, {}));
  Wall rod;
  rod.name = "rod";
  rod.shape = Cylinder{{-0.01, 0.0, 0.0}, {0.02, 0.01, 0.03}, 0.008};
  walls.push_back(makeWallKernel(rod, {}));
  Wall post;
  post.name = "post";
  post.shape = Cylinder{{0.0, 0.0, 0.0}, {0.0, 0.0, 0.04}, 0.01};
  walls.push_back(makeWallKernel(post, {}));
  // Hollow drums (their solid reaches out without end) and turning walls (their box holds every
  // orientation), about z and about a tilted axis (3D only: in 2D walls turn about z).
  Wall drum;
  drum.name = "drum";
  drum.shape = Cylinder{{0.0, 0.0, -0.03}, {0.0, 0.0, 0.03}, 0.04, true};
  walls.push_back(makeWallKernel(drum, {}));
  Wall slantedDrum;
  slantedDrum.name = "slanted drum";
  slantedDrum.shape = Cylinder{{-0.01, 0.0, -0.03}, {0.01, 0.01, 0.03}, 0.03, true};
  walls.push_back(makeWallKernel(slantedDrum, {}));
  Wall paddle;
  paddle.name = "paddle";
  paddle.shape = Prism{{{-0.01, -0.002}, {0.03, -0.002}, {0.03, 0.003}, {-0.01, 0.003}}, -0.01, 0.01};
  paddle.angularVelocity = {0.0, 0.0, 3.0};
  paddle.pivot = Eigen::Vector3d(0.0, 0.001, 0.0);
  paddle.angle = 0.7;
  walls.push_back(makeWallKernel(paddle, {}));
  Wall tumbler = paddle;
  tumbler.name = "tumbler";
  tumbler.angularVelocity = {0.3, -0.5, 2.0};
  tumbler.angle = 2.1;
  walls.push_back(makeWallKernel(tumbler, {}));
  Wall flap = rim;
  flap.name = "flap";
  flap.angularVelocity = {1.0, 0.0, 0.2};
  flap.angle = 0.9;
  walls.push_back(makeWallKernel(flap, {}));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.06, 0.06);
  int culled[2] = {0, 0}, early = 0;
  for (WallKernel& w : walls) {
    w.disp[0] = 0.003;
    w.disp[1] = -0.002;
    w.disp[2] = 0.001;
    for (DepthMode depth : {DepthMode::Use, DepthMode::Ignore}) {
      if (depth == DepthMode::Ignore && w.depthFree && w.rotating && (w.axis[0] != 0.0 || w.axis[1] != 0.0)) continue;
      for (int k = 0; k < 4000; ++k) {
        double x = u(rng), y = u(rng), z = u(rng);
        SurfaceDistance exact = surfaceDistance(w, x, y, z, depth);
        double gap = boxGap(w, x, y, z, depth);
        // Outside, the gap is a lower bound; inside the solid, the point is inside the box.
        if (exact.dist > 0.0)
          CHECK(gap <= exact.dist + 1e-15);
        else
          CHECK(gap == 0.0);
        if (gap > 0.007) ++culled[depth == DepthMode::Use ? 0 : 1];
        const double cutoff = 0.005;
        SurfaceDistance cut = surfaceDistance(w, x, y, z, depth, cutoff);
        if (exact.dist < cutoff) {
          CHECK(cut.dist == exact.dist);
          CHECK(cut.nx == exact.nx);
          CHECK(cut.ny == exact.ny);
          CHECK(cut.nz == exact.nz);
        } else {
          CHECK(cut.dist >= cutoff);
          CHECK(cut.dist <= exact.dist + 1e-15);  // an early answer is a lower bound
          if (cut.dist != exact.dist) ++early;
        }
      }
    }
  }
  // Both shortcuts are taken (the test would pass vacuously otherwise).
  CHECK(culled[0] > 1000);
  CHECK(culled[1] > 1000);
  CHECK(early > 100);
}

TEST_CASE("box axes: what the box bounds per shape and depth mode", "[geometry]") {
  auto kernel = [](Shape shape) {
    Wall w;
    w.name = "wall";
    w.shape = std::move(shape);
    return makeWallKernel(w, {});
  };
  const WallKernel prism = lozenge(0.025);
  const WallKernel zAxis = kernel(Cylinder{{0.0, 0.0, 0.0}, {0.0, 0.0, 0.04}, 0.01});
  const WallKernel slanted = kernel(Cylinder{{0.0, 0.0, 0.0}, {0.02, 0.01, 0.03}, 0.01});
  const WallKernel plane = kernel(Plane{{0.0, 0.0, 0.0}, Eigen::Vector3d(0.0, 1.0, 0.0)});
  for (const WallKernel* w : {&prism, &zAxis, &slanted, &plane}) CHECK(boxAxes(*w, DepthMode::Use) == 3);
  CHECK(boxAxes(prism, DepthMode::Ignore) == 2);
  CHECK(boxAxes(zAxis, DepthMode::Ignore) == 2);
  CHECK(boxAxes(slanted, DepthMode::Ignore) == 0);
  CHECK(boxAxes(plane, DepthMode::Ignore) == 3);
  // Off the box in z only: measured in 3D, not in 2D; no axis at all gives 0 anywhere.
  CHECK(boxGap(prism, 0.0, 0.0, 0.1, DepthMode::Use) == Approx(0.06));
  CHECK(boxGap(prism, 0.0, 0.0, 0.1, DepthMode::Ignore) == 0.0);
  CHECK(boxGap(slanted, 1.0, 1.0, 0.0, DepthMode::Ignore) == 0.0);
  CHECK(boxGap(plane, 1.0, -1.0, 1.0, DepthMode::Use) == 0.0);
}

TEST_CASE("wall bins: a grain's bin keeps every wall candidate of the full search, in order", "[geometry]") {
  // The rebuild's wall search (box cull, then the exact distance against r + skin) over every
  // wall and over the walls of the grain's bin must give the same candidates in the same order,
  // for points inside the binned box and outside it, with walls displaced since (or at) the
  // rebuild, in 3D and 2D depth modes.
  std::vector<Wall> shapes(13);
  shapes[0].shape = Prism{{{0, -0.025}, {0.025, 0}, {0, 0.025}, {-0.025, 0}}, 0.0, 0.04};
  shapes[1].shape = Prism{{{-0.01, -0.02}, {0.02, -0.01}, {0.01, 0.02}}};  // through all z
  shapes[2].shape = Plane{{0.01, 0.02, 0.0}, Eigen::Vector3d(0.3, 1.0, 0.2), Eigen::Vector3d(1, 0, 0), 0.02, 0.01};
  shapes[3].shape = Plane{{-0.05, 0.0, 0.0}, Eigen::Vector3d(1.0, 0.0, 0.0)};
  shapes[4].shape = Plane{{0.0, 0.05, 0.0}, Eigen::Vector3d(0.2, -1.0, 0.1)};
  shapes[5].shape = Plane{{0.0, 0.0, 0.03}, Eigen::Vector3d(0.0, 0.0, -1.0)};
  shapes[6].shape = Cylinder{{-0.01, 0.0, 0.0}, {0.02, 0.01, 0.03}, 0.008};
  shapes[7].shape = Cylinder{{0.03, -0.03, 0.0}, {0.03, -0.03, 0.04}, 0.01};
  shapes[8].shape = Prism{{{0.04, 0.04}, {0.05, 0.04}, {0.05, 0.05}}, -0.01, 0.01};
  shapes[9].shape = Prism{{{-0.04, -0.05}, {-0.03, -0.05}, {-0.03, -0.04}}, 0.0, 0.01};
  shapes[9].active = false;
  // A drum, and turning walls (about z: the one turn 2D allows; a plate about a tilted axis).
  shapes[10].shape = Cylinder{{0.0, 0.0, -0.03}, {0.0, 0.0, 0.03}, 0.045, true};
  shapes[11].shape = Prism{{{-0.01, -0.002}, {0.04, -0.002}, {0.04, 0.003}, {-0.01, 0.003}}, -0.02, 0.02};
  shapes[11].angularVelocity = {0.0, 0.0, -4.0};
  shapes[11].angle = 1.3;
  shapes[12].shape = Plane{{0.02, -0.02, 0.0}, Eigen::Vector3d(0.0, 1.0, 0.0), Eigen::Vector3d(1, 0, 0), 0.02, 0.01};
  shapes[12].angularVelocity = {2.0, 0.0, 1.0};
  shapes[12].angle = 0.4;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.08, 0.08), s(-0.004, 0.004), f(0.4, 1.0);
  const double reach = 0.007;
  std::size_t kept = 0, tested = 0, full = 0;
  for (DepthMode depth : {DepthMode::Use, DepthMode::Ignore}) {
    for (int trial = 0; trial < 4; ++trial) {
      std::vector<WallKernel> walls;
      std::vector<double> shift;
      for (std::size_t w = 0; w < shapes.size(); ++w) {
        shapes[w].name = "wall" + std::to_string(w);
        walls.push_back(makeWallKernel(shapes[w], {}));
        for (int a = 0; a < 3; ++a) {
          walls.back().disp[a] = s(rng);
          shift.push_back(trial % 2 == 0 ? walls.back().disp[a]
                                         : walls.back().disp[a] + s(rng));  // moved since, or not
        }
      }
      const bool flat = depth == DepthMode::Ignore;
      const double lo[3] = {-0.06, -0.06, flat ? 0.0 : -0.06}, hi[3] = {0.06, 0.05, flat ? 0.0 : 0.06};
      WallBins bins;
      bins.build(walls, shift.data(), lo, hi, reach, trial < 2 ? 0.012 : 0.03, 400, depth);
      for (std::size_t b = 0; b < bins.bins(); ++b) {
        const auto list = bins.walls(static_cast<std::uint32_t>(b));
        CHECK(std::is_sorted(list.begin(), list.end()));
        CHECK(std::adjacent_find(list.begin(), list.end()) == list.end());
      }
      for (int k = 0; k < 20000; ++k) {
        const double bx = u(rng), by = u(rng), bz = flat ? 0.0 : u(rng), r = reach * f(rng);
        // The rebuild's test of wall w, as in World::rebuild.
        auto candidate = [&](std::size_t w, bool cull) {
          const WallKernel& kw = walls[w];
          const double x = bx + (kw.disp[0] - shift[3 * w]), y = by + (kw.disp[1] - shift[3 * w + 1]),
                       z = bz + (kw.disp[2] - shift[3 * w + 2]);
          const double margin = 1e-12 * (1.0 + std::abs(x) + std::abs(y) + std::abs(z));
          if (cull && boxGap(kw, x, y, z, depth) > r * (1.0 + 1e-9) + margin) return false;
          return surfaceDistance(kw, x, y, z, depth).dist < r;
        };
        std::vector<std::size_t> all, binned;
        for (std::size_t w = 0; w < walls.size(); ++w)
          if (walls[w].active && candidate(w, true)) all.push_back(w);
        const auto list = bins.walls(bins.binOf(bx, by, bz));
        for (const std::uint16_t w : list)
          if (candidate(w, !bins.boxless(w))) binned.push_back(w);
        CHECK(binned == all);
        kept += all.size();
        tested += list.size();
        full += walls.size();
      }
    }
  }
  // Not vacuous: candidates were found, and the bins spared most of the tests.
  CHECK(kept > 10000);
  CHECK(tested < full / 2);
}

namespace {

WallKernel kernelOf(const Wall& w) { return makeWallKernel(w, {}); }

// A triangle prism's polygon turned by theta about (px, py) in the xy plane.
std::vector<Eigen::Vector2d> turned(const std::vector<Eigen::Vector2d>& poly, double theta, double px, double py) {
  std::vector<Eigen::Vector2d> out;
  const double c = std::cos(theta), s = std::sin(theta);
  for (const Eigen::Vector2d& v : poly) {
    const double dx = v.x() - px, dy = v.y() - py;
    out.emplace_back(px + c * dx - s * dy, py + s * dx + c * dy);
  }
  return out;
}

}  // namespace

TEST_CASE("turning prism: its distance at an angle is the hand-turned prism's, normal turned", "[geometry][turn]") {
  // About z: a prism turned about z is a prism of the turned polygon. Checked over random points
  // near it (faces, edges, vertices, inside), with a translation on top of the turn.
  const std::vector<Eigen::Vector2d> poly = {{-0.01, -0.004}, {0.03, -0.002}, {0.01, 0.012}};
  const double theta = 0.83, px = 0.004, py = -0.001;
  Wall paddle;
  paddle.name = "paddle";
  paddle.shape = Prism{poly, -0.01, 0.015};
  paddle.angularVelocity = {0.0, 0.0, 5.0};
  paddle.pivot = Eigen::Vector3d(px, py, 0.002);
  paddle.angle = theta;
  paddle.displacement = {0.003, -0.002, 0.001};
  Wall hand;
  hand.name = "hand";
  hand.shape = Prism{turned(poly, theta, px, py), -0.01, 0.015};
  hand.displacement = paddle.displacement;
  const WallKernel w = kernelOf(paddle), h = kernelOf(hand);
  REQUIRE(w.turns);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.04, 0.05);
  double worst = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const double x = u(rng), y = u(rng), z = u(rng);
    for (DepthMode depth : {DepthMode::Use, DepthMode::Ignore}) {
      const SurfaceDistance a = surfaceDistance(w, x, y, z, depth), b = surfaceDistance(h, x, y, z, depth);
      worst = std::max(worst, std::abs(a.dist - b.dist));
      REQUIRE(a.dist == Approx(b.dist).margin(1e-12));
      // The normal of a point 1e-5 m off the surface carries the turn's rounding (~1e-18 m) / 1e-5 m.
      checkNormal(a, b.nx, b.ny, b.nz, 1e-9);
    }
  }
  CHECK(worst < 1e-12);
  // About x by a quarter turn: a box's image is the box with (y, z) - pivot sent to (-z, y).
  Wall block;
  block.name = "block";
  block.shape = Prism{{{0.0, 0.0}, {0.02, 0.0}, {0.02, 0.01}, {0.0, 0.01}}, 0.0, 0.03};
  block.angularVelocity = {-2.0, 0.0, 0.0};  // about -x: the angle turns the other way
  block.pivot = Eigen::Vector3d(0.0, 0.005, 0.01);
  block.angle = -std::numbers::pi / 2;  // a quarter turn about +x
  const WallKernel b = kernelOf(block);
  // y in [0, 0.01], z in [0, 0.03] -> y' = 0.005 - (z - 0.01) in [-0.015, 0.015], z' = 0.01 + (y - 0.005) in [0.005, 0.015].
  Wall image;
  image.name = "image";
  image.shape = Prism{{{0.0, -0.015}, {0.02, -0.015}, {0.02, 0.015}, {0.0, 0.015}}, 0.005, 0.015};
  const WallKernel im = kernelOf(image);
  for (int k = 0; k < 5000; ++k) {
    const double x = u(rng), y = u(rng), z = u(rng);
    const SurfaceDistance a = surfaceDistance(b, x, y, z, DepthMode::Use),
                          c = surfaceDistance(im, x, y, z, DepthMode::Use);
    REQUIRE(a.dist == Approx(c.dist).margin(1e-12));
    checkNormal(a, c.nx, c.ny, c.nz, 1e-9);
  }
  // The face above the image's top (z' = 0.015) has normal +z: the rest face y = 0.01's +y, turned.
  const SurfaceDistance top = surfaceDistance(b, 0.01, 0.0, 0.02, DepthMode::Use);
  CHECK(top.dist == Approx(0.005).margin(1e-12));
  checkNormal(top, 0, 0, 1);
}

TEST_CASE("invariant turns: a cylinder about its axis, a plane about its normal, keep their distances",
          "[geometry][turn]") {
  Wall still;
  still.name = "rod";
  still.shape = Cylinder{{0.01, -0.02, 0.0}, {0.03, 0.01, 0.05}, 0.012};
  Wall spun = still;
  spun.angularVelocity = 7.0 * (Eigen::Vector3d(0.03, 0.01, 0.05) - Eigen::Vector3d(0.01, -0.02, 0.0)).normalized();
  spun.angle = 2.345;
  const WallKernel a = kernelOf(still), b = kernelOf(spun);
  CHECK(b.rotating);
  CHECK_FALSE(b.turns);
  CHECK(b.lo[0] == a.lo[0]);
  CHECK(b.hi[2] == a.hi[2]);
  Wall drum;
  drum.name = "drum";
  drum.shape = Cylinder{{0.0, 0.0, -0.02}, {0.0, 0.0, 0.02}, 0.1, true};
  Wall spunDrum = drum;
  spunDrum.angularVelocity = {0.0, 0.0, -1.5};
  spunDrum.angle = 0.3;
  const WallKernel c = kernelOf(drum), d = kernelOf(spunDrum);
  CHECK_FALSE(d.turns);
  Wall table;
  table.name = "table";
  table.shape = Plane{{0.0, 0.0, 0.0}, Eigen::Vector3d(0.0, 1.0, 0.0)};
  Wall spunTable = table;
  spunTable.angularVelocity = {0.0, 3.0, 0.0};
  spunTable.angle = 1.1;
  const WallKernel e = kernelOf(table), f = kernelOf(spunTable);
  CHECK_FALSE(f.turns);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.12, 0.12);
  for (int k = 0; k < 2000; ++k) {
    const double x = u(rng), y = u(rng), z = u(rng);
    for (DepthMode depth : {DepthMode::Use, DepthMode::Ignore}) {
      for (auto [p, q] : {std::pair{&a, &b}, std::pair{&c, &d}, std::pair{&e, &f}}) {
        const SurfaceDistance s0 = surfaceDistance(*p, x, y, z, depth), s1 = surfaceDistance(*q, x, y, z, depth);
        // Identical, not close: the same code path as a still wall.
        REQUIRE(s0.dist == s1.dist);
        REQUIRE(s0.nx == s1.nx);
        REQUIRE(s0.ny == s1.ny);
        REQUIRE(s0.nz == s1.nz);
      }
    }
  }
  // Off the axis the pivot makes the cylinder orbit: it turns.
  spun.pivot = Eigen::Vector3d(0.0, 0.0, 0.0);
  CHECK(kernelOf(spun).turns);
}

TEST_CASE("turns no finite box bounds are refused with the wall named", "[geometry][turn]") {
  Wall table;
  table.name = "table";
  table.shape = Plane{{0.0, 0.0, 0.0}, Eigen::Vector3d(0.0, 1.0, 0.0)};
  table.angularVelocity = {1.0, 0.0, 0.0};
  CHECK_THROWS_WITH(kernelOf(table), Catch::Contains("'table'") && Catch::Contains("angular_velocity") &&
                                         Catch::Contains("other than its normal"));
  Wall drum;
  drum.name = "drum";
  drum.shape = Cylinder{{0.0, 0.0, -0.02}, {0.0, 0.0, 0.02}, 0.1, true};
  drum.angularVelocity = {0.0, 1.0, 0.0};
  CHECK_THROWS_WITH(kernelOf(drum), Catch::Contains("'drum'") && Catch::Contains("own axis"));
  Wall column;
  column.name = "column";
  column.shape = Prism{{{0.0, 0.0}, {0.02, 0.0}, {0.0, 0.02}}};  // unbounded depth
  column.angularVelocity = {0.0, 0.0, 2.0};
  CHECK(kernelOf(column).turns);  // about z: fine
  column.angularVelocity = {0.0, 1.0, 2.0};
  CHECK_THROWS_WITH(kernelOf(column), Catch::Contains("'column'") && Catch::Contains("no finite box"));
}

// GCC 12 at -O3 (the scalar build) reports the Prism alternative's vector as maybe
// uninitialized where assigning a Cylinder destroys the Plane the wall held: the Prism branch
// of libstdc++'s <variant> reset, not taken. A false positive, so it is off for this case only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
TEST_CASE("default pivots: cylinder axis midpoint, prism centroid at mid-depth, plane point", "[geometry][turn]") {
  Wall w;
  w.shape = Cylinder{{0.0, 0.0, -0.02}, {0.02, 0.04, 0.02}, 0.1};
  CHECK((wallPivot(w) - Eigen::Vector3d(0.01, 0.02, 0.0)).norm() < 1e-15);
  w.shape = Prism{{{0.0, 0.0}, {0.03, 0.0}, {0.0, 0.03}}, 0.01, 0.05};
  CHECK((wallPivot(w) - Eigen::Vector3d(0.01, 0.01, 0.03)).norm() < 1e-15);
  w.shape = Prism{{{0.0, 0.0}, {0.03, 0.0}, {0.03, 0.01}, {0.0, 0.01}}};
  CHECK((wallPivot(w) - Eigen::Vector3d(0.015, 0.005, 0.0)).norm() < 1e-15);
  w.shape = Plane{{0.1, 0.2, 0.3}, Eigen::Vector3d(0.0, 1.0, 0.0)};
  CHECK((wallPivot(w) - Eigen::Vector3d(0.1, 0.2, 0.3)).norm() == 0.0);
  w.pivot = Eigen::Vector3d(1.0, 2.0, 3.0);
  CHECK((wallPivot(w) - Eigen::Vector3d(1.0, 2.0, 3.0)).norm() == 0.0);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

TEST_CASE("hollow cylinder: distance inside, normal towards the axis, ends and the 2D circle", "[geometry][drum]") {
  Wall drum;
  drum.name = "drum";
  const double R = 0.1;
  drum.shape = Cylinder{{0.0, 0.0, -0.02}, {0.0, 0.0, 0.02}, R, true};
  const WallKernel w = kernelOf(drum);
  // Inside at radius 0.06 along (0.6, -0.8): the shell is 0.04 away, the normal points at the axis.
  SurfaceDistance in = surfaceDistance(w, 0.036, -0.048, 0.01, DepthMode::Use);
  CHECK(in.dist == Approx(0.04).epsilon(1e-12));
  checkNormal(in, -0.6, 0.8, 0.0);
  // Through the shell (radius 0.103): 3 mm deep, pushed back in.
  SurfaceDistance out = surfaceDistance(w, 0.0, -0.103, 0.0, DepthMode::Use);
  CHECK(out.dist == Approx(-0.003).epsilon(1e-12));
  checkNormal(out, 0.0, 1.0, 0.0);
  // Beyond an end (no caps): inside the radius only the rim is near; outside it the shell's end face.
  SurfaceDistance rim = surfaceDistance(w, 0.0, -0.097, 0.024, DepthMode::Use);
  CHECK(rim.dist == Approx(0.005).epsilon(1e-12));
  checkNormal(rim, 0.0, 0.6, 0.8);
  SurfaceDistance face = surfaceDistance(w, 0.0, -0.15, -0.023, DepthMode::Use);
  CHECK(face.dist == Approx(0.003).epsilon(1e-12));
  checkNormal(face, 0.0, 0.0, -1.0);
  CHECK(surfaceDistance(w, 0.0, 0.0, 0.5, DepthMode::Use).dist == Approx(std::hypot(R, 0.48)).epsilon(1e-12));
  // 2D: a circle at every z.
  SurfaceDistance flat = surfaceDistance(w, 0.036, -0.048, 3.0, DepthMode::Ignore);
  CHECK(flat.dist == Approx(0.04).epsilon(1e-12));
  checkNormal(flat, -0.6, 0.8, 0.0);
  // Its box is the slab between the end planes: no gap anywhere inside it (a grain that went
  // through the shell is still measured), the axial gap beyond it.
  CHECK(boxGap(w, 5.0, -7.0, 0.0, DepthMode::Use) == 0.0);
  CHECK(boxGap(w, 0.0, 0.0, 0.05, DepthMode::Use) == Approx(0.03));
  CHECK(boxGap(w, 5.0, -7.0, 0.5, DepthMode::Ignore) == 0.0);
}
