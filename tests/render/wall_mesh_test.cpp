// Wall meshes: turned walls are drawn at their current angle; a drum is a tube around its grains.
#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

#include "render/wall_mesh.hpp"

using namespace dem;
using namespace dem::render;

namespace {

Eigen::AlignedBox3d meshBox(const std::vector<WallVertex>& v) {
  Eigen::AlignedBox3d box;
  for (const WallVertex& p : v) box.extend(Eigen::Vector3d(p.x, p.y, p.z));
  return box;
}

std::vector<WallVertex> mesh(const Wall& w) {
  std::vector<WallVertex> out;
  const Eigen::AlignedBox3d bounds(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
  appendWallMeshes({&w}, bounds, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 5), true, 1e-3, out);
  return out;
}

}  // namespace

TEST_CASE("a turned prism is drawn at its angle about its pivot, with its translation", "[render][turn]") {
  // A 0.04 x 0.01 bar from the pivot (0, 0) along +x, a quarter turn about z and moved by
  // (0.1, 0, 0): it spans x in [0.095, 0.105], y in [0, 0.04].
  Wall bar;
  bar.name = "bar";
  bar.shape = Prism{{{0.0, -0.005}, {0.04, -0.005}, {0.04, 0.005}, {0.0, 0.005}}, -0.01, 0.01};
  bar.angularVelocity = {0.0, 0.0, 2.0};
  bar.pivot = Eigen::Vector3d(0.0, 0.0, 0.0);
  bar.angle = std::numbers::pi / 2;
  bar.displacement = {0.1, 0.0, 0.0};
  const Eigen::AlignedBox3d box = meshBox(mesh(bar));
  CHECK(box.min().x() == Approx(0.095).margin(1e-6));
  CHECK(box.max().x() == Approx(0.105).margin(1e-6));
  CHECK(box.min().y() == Approx(0.0).margin(1e-6));
  CHECK(box.max().y() == Approx(0.04).margin(1e-6));
  CHECK(box.min().z() == Approx(-0.01).margin(1e-6));
  CHECK(box.max().z() == Approx(0.01).margin(1e-6));
  // At angle 0 it is drawn where it rests, moved only.
  bar.angle = 0.0;
  const Eigen::AlignedBox3d still = meshBox(mesh(bar));
  CHECK(still.min().x() == Approx(0.1).margin(1e-6));
  CHECK(still.max().x() == Approx(0.14).margin(1e-6));
}

TEST_CASE("a drum is a tube: vertices on its radius and just outside, its inner face towards the axis",
          "[render][drum]") {
  Wall drum;
  drum.name = "drum";
  drum.shape = Cylinder{{0.0, 0.0, -0.02}, {0.0, 0.0, 0.02}, 0.1, true};
  const std::vector<WallVertex> v = mesh(drum);
  REQUIRE(!v.empty());
  int inward = 0;
  for (const WallVertex& p : v) {
    const double rho = std::hypot(static_cast<double>(p.x), static_cast<double>(p.y));
    CHECK(rho > 0.1 - 1e-6);
    CHECK(rho < 0.1 * 1.03 + 1e-6);
    // No cap across the drum: nothing is drawn nearer the axis than the shell.
    if (rho < 0.1 + 1e-6 && p.nx * p.x + p.ny * p.y < 0.0f) ++inward;
  }
  CHECK(inward > 0);
}
