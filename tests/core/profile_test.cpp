// End-of-run profile measures (core/analysis/profile) and the Galton board's scene parts
// (peg_array, divider_array): the binomial, histograms of known positions, the front of a bed
// with a straggler, peg and plate positions, and a bead that must fall to one side of a peg.
#include <cmath>
#include <string>
#include <variant>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/analysis/discharge.hpp"
#include "core/analysis/profile.hpp"
#include "core/error.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

using namespace dem;

namespace {

// Grains at the given x (y staggered so that none touch), no gravity, no walls.
std::string grainsAt(const std::vector<double>& xs) {
  std::string s = "[simulation]\ndimension = 3\ngravity = [0, 0, 0]\n[grain]\nkn = 1e4\nks = 1e4\n";
  for (std::size_t k = 0; k < xs.size(); ++k)
    s += fmt::format("[[particle]]\nposition = [{}, {}, 0]\nradius = 0.001\n", xs[k], 0.01 * static_cast<double>(k));
  return s;
}

const Cylinder& cylinderOf(const Wall& w) { return std::get<Cylinder>(w.shape); }

}  // namespace

TEST_CASE("profile: binomialHalf is C(n, k) / 2^n", "[profile]") {
  const std::vector<double> b = binomialHalf(10);
  REQUIRE(b.size() == 11);
  const double c10[] = {1, 10, 45, 120, 210, 252, 210, 120, 45, 10, 1};
  double sum = 0.0;
  for (int k = 0; k <= 10; ++k) {
    CHECK(b[k] == c10[k] / 1024.0);  // exact: halving sums of dyadic fractions
    sum += b[k];
  }
  CHECK(sum == 1.0);
  CHECK(binomialHalf(0) == std::vector<double>{1.0});
  CHECK_THROWS_AS(binomialHalf(-1), Error);
}

TEST_CASE("profile: histogramX counts grains by x, with those outside apart", "[profile]") {
  World w(parseScene(grainsAt({-0.5, 0.05, 0.15, 0.16, 0.25, 0.399, 0.4005, 0.9}), "grains"));
  const PositionHistogram h = histogramX(w.particles(), 0.0, 0.4, 4);
  CHECK(h.counts == std::vector<std::size_t>{1, 2, 1, 1});
  CHECK(h.below == 1);
  CHECK(h.above == 2);
  CHECK(h.binLow(1) == Approx(0.1));
  CHECK(h.binHigh(3) == Approx(0.4));
  CHECK_THROWS_AS(histogramX(w.particles(), 0.4, 0.0, 4), Error);
  CHECK_THROWS_AS(histogramX(w.particles(), 0.0, 0.4, 0), Error);
}

TEST_CASE("profile: the front of a bed ignores a few grains thrown far ahead", "[profile]") {
  std::vector<double> xs;
  for (int k = 0; k < 400; ++k) xs.push_back(0.001 * k);  // a bed up to x = 0.399 m
  xs.push_back(5.0);                                      // one grain bounced away
  World w(parseScene(grainsAt(xs), "bed"));
  // floor(2 % of 401) = 8 grains may lie beyond: the straggler and the bed's last 7.
  const double front = frontX(w.particles());
  CHECK(front > 0.39 - 0.001);
  CHECK(front < 0.40 + 0.001);
  CHECK(frontX(w.particles(), 0.0) == Approx(5.001));  // no allowance: the furthest edge
  // A bed of two grains has no grain to leave out: its front is the furthest one's edge.
  World two(parseScene(grainsAt({0.0, 0.1}), "two"));
  CHECK(frontX(two.particles()) == Approx(0.101));
}

TEST_CASE("scene: peg_array places a triangle or full staggered rows, divider_array the bins", "[profile][scene]") {
  const std::string head = "[simulation]\ndimension = 2\n[grain]\nkn = 1e4\n";
  SceneSpec tri =
      parseScene(head +
                     "[[wall]]\nname = \"peg\"\ntype = \"peg_array\"\ntop = [0, 1]\npitch = 0.02\nrows = 3\n"
                     "radius = 0.003\n",
                 "tri");
  REQUIRE(tri.walls.size() == 6);  // 1 + 2 + 3
  CHECK(tri.walls[0].name == "peg[0,0]");
  CHECK(cylinderOf(tri.walls[1]).a.x() == Approx(-0.01));  // row 1: +-pitch/2
  CHECK(cylinderOf(tri.walls[5]).a.x() == Approx(0.02));   // row 2: -p, 0, +p
  CHECK(cylinderOf(tri.walls[5]).a.y() == Approx(1.0 - 2.0 * 0.02 * std::sqrt(3.0) / 2.0));
  CHECK(cylinderOf(tri.walls[0]).radius == 0.003);

  SceneSpec full =
      parseScene(head +
                     "[[wall]]\nname = \"peg\"\ntype = \"peg_array\"\ntop = [0, 1]\npitch = 0.02\nrows = 2\n"
                     "columns = 3\nradius = 0.003\nrow_spacing = 0.015\n",
                 "full");
  REQUIRE(full.walls.size() == 7);                          // 3 + 4
  CHECK(cylinderOf(full.walls[3]).a.x() == Approx(-0.03));  // odd rows' outer pegs on x = +-columns p / 2
  CHECK(cylinderOf(full.walls[6]).a.x() == Approx(0.03));
  CHECK(cylinderOf(full.walls[6]).a.y() == Approx(0.985));

  SceneSpec bins = parseScene(head +
                                  "[[wall]]\nname = \"bin\"\ntype = \"divider_array\"\nx = [-0.2, 0.2]\ny = [0, 0.1]\n"
                                  "bins = 4\nthickness = 0.002\n",
                              "bins");
  REQUIRE(bins.walls.size() == 3);
  const Prism& mid = std::get<Prism>(bins.walls[1].shape);
  CHECK(mid.polygon[0].x() == Approx(-0.001));  // the middle plate at x = 0
  CHECK(mid.polygon[2].y() == Approx(0.1));

  CHECK_THROWS_WITH(
      parseScene(head + "[[wall]]\ntype = \"peg_array\"\ntop = [0, 1]\npitch = 0.02\nrows = 2\nradius = 0.01\n", "s"),
      Catch::Contains("wall[0].radius") && Catch::Contains("would touch"));
  CHECK_THROWS_WITH(
      parseScene(head + "[[wall]]\ntype = \"divider_array\"\nx = [0, 0.1]\ny = [0, 1]\nbins = 10\nthickness = 0.02\n",
                 "s"),
      Catch::Contains("wall[0].thickness"));
  // An array past the scene's 10,000 walls is refused by its count before any wall is built (a
  // pipe array of 10^5 x 10^5 would otherwise build for hours).
  CHECK_THROWS_WITH(parseScene(head + "[[wall]]\ntype = \"lozenge_array\"\norigin = [0, 0]\nhalf_diagonal = 0.025\n"
                                      "gap = 0.04\nrows = 100000\ncolumns = 100000\n",
                               "s"),
                    Catch::Contains("wall[0].rows") && Catch::Contains("makes 10000050000 pipes") &&
                        Catch::Contains("at most 10000 walls"));
  CHECK_THROWS_WITH(parseScene(head + "[[wall]]\ntype = \"lozenge_array\"\norigin = [0, 0]\nhalf_diagonal = 0.025\n"
                                      "gap = 0.04\nrows = 2147483647\n",
                               "s"),
                    Catch::Contains("makes 3221225470 pipes"));
  std::string planes;  // single walls count too: 10,001 planes
  for (int k = 0; k <= 10000; ++k) planes += "[[wall]]\ntype = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n";
  CHECK_THROWS_WITH(parseScene(head + planes, "s"),
                    Catch::Contains("wall[10000].type") && Catch::Contains("past 10000 walls"));
  CHECK_THROWS_WITH(
      parseScene(head + "[[wall]]\ntype = \"peg_array\"\ntop = [0, 1]\npitch = 0.02\nrows = 200\nradius = 0.005\n",
                 "s"),
      Catch::Contains("wall[0].rows") && Catch::Contains("makes 20100 pegs"));
  CHECK_THROWS_WITH(parseScene(head + "[output]\nhistogram = [0, 1]\n", "s"),
                    Catch::Contains("output.histogram") && Catch::Contains("measures = true"));
}

TEST_CASE("galton: a bead dropped right of a peg's top lands in the right bin, left of it in the left",
          "[profile][galton]") {
  // One peg of radius 3 mm at y = 0.05 over two bins split at x = 0; a 2 mm bead dropped from
  // 5 cm, 1 mm off the peg's axis, slides off the side it is on: the known answer of one row.
  for (double side : {-1.0, 1.0}) {
    const std::string text = fmt::format(
        "[simulation]\ndimension = 2\nthickness = 0.004\nuntil = 0.6\n[grain]\ndensity = 2500\nkn = 1e4\nks = 1e4\n"
        "restitution = 0.3\nfriction = 0.2\n[walls]\nkn = 1e4\nks = 1e4\nrestitution = 0.3\nfriction = 0.2\n"
        "[[wall]]\nname = \"floor\"\ntype = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n"
        "[[wall]]\nname = \"left\"\ntype = \"plane\"\npoint = [-0.05, 0, 0]\nnormal = [1, 0, 0]\n"
        "[[wall]]\nname = \"right\"\ntype = \"plane\"\npoint = [0.05, 0, 0]\nnormal = [-1, 0, 0]\n"
        "[[wall]]\nname = \"peg\"\ntype = \"peg_array\"\ntop = [0, 0.05]\npitch = 0.02\nrows = 1\nradius = 0.003\n"
        "[[particle]]\nposition = [{}, 0.1, 0]\nradius = 0.002\n"
        "[output]\nmeasures = true\nhistogram = [-0.05, 0.05]\nhistogram_bins = 2\n",
        0.001 * side);
    World w(parseScene(text, "one_peg"));
    while (w.time() < 0.6) REQUIRE_FALSE(any(w.step(), StepStatus::NonFinite));
    const PositionHistogram h = histogramX(w.particles(), -0.05, 0.05, 2);
    INFO("bead at x = " << w.particles().px(0) << " m");
    CHECK(h.counts[side < 0 ? 0 : 1] == 1);
    CHECK(w.particles().py(0) < 0.01);  // it fell past the peg to the floor
    // No outlet: nothing can stall, and a bed at rest is not "blocked".
    const DischargeMeasures m = measureDischarge(w, 0.25);
    CHECK(m.stalls.empty());
    CHECK_FALSE(m.blocked);
  }
}
