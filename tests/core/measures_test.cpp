// The dryer study's measures (core/analysis/discharge, mixing; core/io/measures) on cases
// whose answer is known: FIFO indices of ordered, reversed and shuffled exits, Lacey's index
// of segregated and random beds, grains falling freely out of an outlet in the order they
// were filled, and a bed that cannot leave (a jam).
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/analysis/discharge.hpp"
#include "core/analysis/mixing.hpp"
#include "core/io/measures.hpp"
#include "core/scenes/scene_file.hpp"
#include "support/helpers.hpp"

using namespace dem;

TEST_CASE("measures: the FIFO index is 1 for exits in fill order, -1 reversed, about 0 shuffled", "[measures]") {
  const std::vector<double> fill = {0, 0, 1, 1, 2, 2};
  const FifoIndex fifo = fifoIndex(fill, {1, 2, 3, 4, 5, 6});
  CHECK(fifo.gamma == 1.0);
  CHECK(fifo.outOfOrder == 0.0);
  // Spearman with ties in fill time stays below 1 for strict FIFO: sqrt(1 - 1/B^2) for B equal
  // batches of many grains; here 3 batches of 2 give 0.956.
  CHECK(fifo.rankCorrelation == Approx(0.956).margin(0.001));
  const FifoIndex lifo = fifoIndex(fill, {6, 5, 4, 3, 2, 1});
  CHECK(lifo.gamma == -1.0);
  CHECK(lifo.outOfOrder == 1.0);
  // One pair out of order of 12 cross-batch pairs (the second batch's first grain left before
  // the first batch's last): 10 in order, 1 tied (the same step), 1 out of order.
  const FifoIndex one = fifoIndex(fill, {1, 3, 2, 4, 4, 6});
  CHECK(one.outOfOrder == Approx(1.0 / 12.0));
  CHECK(one.gamma == Approx(9.0 / 11.0));
  CHECK(std::isnan(fifoIndex({0, 0, 0}, {1, 2, 3}).gamma));  // one batch: no order to measure

  // 5 batches of 400 in a random exit order: gamma ~ N(0, ~0.02), out of order ~ 0.5.
  std::vector<double> f, e;
  for (int b = 0; b < 5; ++b)
    for (int k = 0; k < 400; ++k) f.push_back(b);
  for (std::size_t k = 0; k < f.size(); ++k) e.push_back(static_cast<double>(k));
  std::mt19937 rng(7);
  std::shuffle(e.begin(), e.end(), rng);
  const FifoIndex random = fifoIndex(f, e);
  CHECK(std::abs(random.gamma) < 0.08);
  CHECK(random.outOfOrder == Approx(0.5).margin(0.04));
}

TEST_CASE("measures: the steady flow rate is the exits between the 10th and 90th percentile over their span",
          "[measures]") {
  std::vector<double> t;
  for (int k = 0; k < 200; ++k) t.push_back(1.0 + 0.01 * k);  // 100 grains/s
  t.push_back(50.0);                                          // a straggler does not move it
  CHECK(steadyFlowRate(t) == Approx(100.0).epsilon(0.01));
  CHECK(std::isnan(steadyFlowRate({1.0, 2.0})));
}

TEST_CASE("measures: Lacey's index is 0 for a segregated bed, about 1 for a random one", "[measures]") {
  MixingGrid g;
  g.centre = 0.5;
  g.cell = 0.1;
  g.halfColumns = 5;
  g.bottom = 0.0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x, y;
  std::vector<std::uint8_t> side, random;
  for (int k = 0; k < 20000; ++k) {
    x.push_back(u(rng));
    y.push_back(u(rng));
    side.push_back(x.back() < 0.5 ? 0 : 1);
    random.push_back(u(rng) < 0.5 ? 0 : 1);
  }
  const CellCounts seg = countCells(g, x, y, side);
  CHECK(seg.columns == 10);
  CHECK(seg.rows == 10);
  const LaceyResult s = laceyIndex(seg.ones, seg.totals, 4);
  CHECK(s.cells == 100);
  CHECK(s.grains == 20000);
  CHECK(s.index == Approx(0.0).margin(1e-12));
  // 100 cells of ~200 grains: the index's spread is about sqrt(2 / cells) = 0.14.
  const CellCounts mixed = countCells(g, x, y, random);
  CHECK(laceyIndex(mixed.ones, mixed.totals, 4).index == Approx(1.0).margin(0.4));
  // Half mixed: each cell a 3:1 blend of its own half's label: s^2 = s0^2 / 4, index 0.75.
  std::vector<std::size_t> ones = {75, 25}, totals = {100, 100};
  CHECK(laceyIndex(ones, totals, 4).index == Approx((0.25 - 0.0625) / (0.25 - 0.25 / 100.0)));
  CHECK(std::isnan(laceyIndex({0, 0}, {10, 10}, 4).index));  // one label only
}

namespace {

/// 2D scene text common to the cases below: Table 1's stiffnesses, a 10 mm grain emitter with
/// the fields `emitter` (region, batches), and `extra` (walls, release, outlet, output).
std::string scene2d(const std::string& name, double until, const std::string& emitter, const std::string& extra) {
  return fmt::format(R"(name = "{}"
[simulation]
dimension = 2
dt = 1e-5
until = {}
gravity = [0, -9.81, 0]
[grain]
kn = 5.5e5
ks = 5.5e5
restitution = 0.2
[walls]
kn = 3e6
ks = 3e6
restitution = 0.2
[[emitter]]
radius = 0.005
jitter = 0
{}
{}
)",
                     name, until, emitter, extra);
}

/// Runs w to its scene's end with the mixing probe sampling, and takes the probe's last sample.
void runWithProbe(World& w, MixingProbe& mixing) {
  w.addProbe(mixing);
  w.advanceTo(w.spec().simulation.until);
  mixing.finish(w);
  w.removeProbe(mixing);
}

/// A plane far below everything, removed at `time`: a release that changes nothing.
std::string shutter(double time) {
  return fmt::format(R"([[wall]]
name = "shutter"
type = "plane"
point = [0, -10, 0]
normal = [0, 1, 0]
[release]
time = {}
wall = "shutter"
action = "remove"
)",
                     time);
}

}  // namespace

TEST_CASE("measures: grains falling freely leave in fill order, each after sqrt(2 h / g), timed to the step",
          "[measures]") {
  // One grain per batch every 0.05 s (it has fallen 12 mm, clear of the site, when the next
  // comes) at y = 0 (the region's bottom plus a radius), no floor, the outlet h below.
  const double h = 0.3, interval = 0.05, dt = 1e-5;
  const int batches = 12;
  const std::string emitter =
      fmt::format("min = [-0.0055, -0.005, 0]\nmax = [0.0055, 0.005, 0]\nbatches = {}\ninterval = {}\nper_batch = 1",
                  batches, interval);
  const std::string site = fmt::format("[outlet]\ny = {}\n[output]\nmeasures = true\njam_window = 0.1\n", -h);
  World w(parseScene(scene2d("column", 0.5 + batches * interval, emitter, site), "column"));
  w.advanceTo(w.spec().simulation.until);
  const DischargeMeasures m = measureDischarge(w, w.spec().output.jamWindow);
  REQUIRE(m.exited == static_cast<std::size_t>(batches));
  // Free fall through h: exact for velocity Verlet under a constant force; the record is the
  // end of the step that crossed (<= dt late), and the batch is placed at the first step at or
  // after its time (<= dt late too).
  const double fall = std::sqrt(2.0 * h / 9.81);
  for (const ExitRecord& e : w.exits()) CHECK(std::abs(e.time - fillTime(w.spec().emitters, e.tag) - fall) <= 2.0 * dt);
  CHECK(m.residence.all.mean == Approx(fall).margin(2.0 * dt));
  CHECK(m.residence.all.stddev < 2.0 * dt);
  CHECK(m.fifo.gamma == 1.0);
  CHECK(m.fifo.outOfOrder == 0.0);
  CHECK(m.flowRate == Approx(1.0 / interval).epsilon(0.01));
  CHECK(m.massFlowRate == Approx(m.flowRate * w.exits().front().mass).epsilon(1e-9));
  CHECK_FALSE(m.blocked);
  CHECK(m.stalls.empty());
  CHECK(std::abs(w.exits().front().x) < 0.001);
}

TEST_CASE("measures: a bed held on a floor above the outlet is reported blocked, with the wall that holds it",
          "[measures]") {
  const std::string emitter = "min = [-0.04, 0, 0]\nmax = [0.04, 0.03, 0]";
  const std::string rest = R"([[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[outlet]
y = -0.1
[output]
measures = true
jam_window = 0.1
)" + shutter(0.1);
  World w(parseScene(scene2d("held", 0.4, emitter, rest), "held"));
  w.advanceTo(w.spec().simulation.until);
  const DischargeMeasures m = measureDischarge(w, w.spec().output.jamWindow);
  REQUIRE(w.particles().size() >= 10);
  CHECK(m.exited == 0);
  CHECK(m.above == w.particles().size());
  CHECK(m.blocked);
  REQUIRE(m.stalls.size() == 1);
  CHECK(m.stalls[0].start == Approx(0.1));  // from the release: nothing left after it
  CHECK(std::isnan(m.stalls[0].end));
  CHECK(m.heldWall == "floor");
  CHECK(m.heldY == Approx(0.005).margin(1e-3));
  const std::string json = measuresJson(w, m, nullptr);
  CHECK(json.find("\"blocked\": 1") != std::string::npos);
  CHECK(json.find("\"wall\": \"floor\"") != std::string::npos);
}

TEST_CASE("measures: the mixing probe fixes the halves at the release: a bed at rest stays at Lacey 0", "[measures]") {
  // Grains resting on a floor in a box symmetric about x = 0: the halves are exactly the
  // columns left and right of the centre, and nothing moves after the release.
  const std::string emitter = "min = [-0.08, 0, 0]\nmax = [0.08, 0.08, 0]\nlattice = \"fcc\"\nspacing = 1.02";
  const std::string rest = R"([[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[wall]]
name = "left"
type = "plane"
point = [-0.08, 0, 0]
normal = [1, 0, 0]
[[wall]]
name = "right"
type = "plane"
point = [0.08, 0, 0]
normal = [-1, 0, 0]
[output]
measures = true
mixing_every = 0.05
)" + shutter(0.2);
  const std::string text = scene2d("bed", 0.3, emitter, rest);
  World w(parseScene(text, "bed"));
  MixingProbe mixing(w, w.spec().output.mixingEvery, w.spec().output.mixingCell);
  runWithProbe(w, mixing);
  REQUIRE(mixing.labelled());
  REQUIRE(mixing.samples().size() >= 2);
  CHECK(mixing.samples().front().time == Approx(0.2).margin(1e-5));
  CHECK(mixing.grid().centre == Approx(0.0).margin(1e-12));
  CHECK(mixing.grid().cell == Approx(0.04));
  CHECK(mixing.grid().halfColumns == 2);
  for (const MixingSample& s : mixing.samples()) {
    CHECK(s.all.grains > 100);
    CHECK(s.all.index == Approx(0.0).margin(1e-9));
  }
}

TEST_CASE("measures: the radial spread ratio is the ring's radius over the core's, about 1 mixed",
          "[measures][segregation]") {
  // Small grains (label 0) on a circle of radius 1 about (3, 2), large ones (1) on radius 2.
  std::vector<double> x, y;
  std::vector<std::uint8_t> label;
  for (int k = 0; k < 360; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 360.0;
    for (int l = 0; l < 2; ++l) {
      x.push_back(3.0 + (1.0 + l) * std::cos(a));
      y.push_back(2.0 + (1.0 + l) * std::sin(a));
      label.push_back(static_cast<std::uint8_t>(l));
    }
  }
  CHECK(radialSpreadRatio(x, y, label) == Approx(2.0).epsilon(1e-9));
  label.push_back(255);  // an unlabelled grain far away moves nothing
  x.push_back(1e3);
  y.push_back(1e3);
  CHECK(radialSpreadRatio(x, y, label) == Approx(2.0).epsilon(1e-9));
  // The same points with labels drawn at random: 1 within sampling noise (720 grains: ~4 %).
  std::mt19937 rng(7);
  for (std::size_t i = 0; i + 1 < label.size(); ++i) label[i] = static_cast<std::uint8_t>(rng() % 2);
  CHECK(radialSpreadRatio(x, y, label) == Approx(1.0).margin(0.1));
  std::fill(label.begin(), label.end() - 1, std::uint8_t{0});  // no large grain: undefined
  CHECK(std::isnan(radialSpreadRatio(x, y, label)));
}

TEST_CASE("measures: mixing_by = size labels every grain by its radius, and needs two sizes",
          "[measures][segregation]") {
  // A 2D bed of two sizes at rest on a floor, no release: labels by size count every grain from
  // t = 0, and the large ones are those above the midpoint radius.
  auto bed = [](const std::string& sizes, const std::string& by) {
    return fmt::format(R"(name = "sizes"
[simulation]
dimension = 2
dt = 1e-5
until = 0.1
[grain]
kn = 5.5e5
restitution = 0.2
[walls]
kn = 3e6
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[emitter]]
min = [-0.08, 0, 0]
max = [0.08, 0.08, 0]
{}
[output]
measures = true
mixing_by = "{}"
mixing_every = 0.05
mixing_cell = 0.04
)",
                       sizes, by);
  };
  const std::string two = "radii = [0.004, 0.008]\nfractions = [0.5, 0.5]";
  World w(parseScene(bed(two, "size"), "sizes"));
  REQUIRE(w.spec().output.mixingBy == OutputSpec::MixingLabel::Size);
  MixingProbe mixing(w, w.spec().output.mixingEvery, w.spec().output.mixingCell, w.spec().output.mixingBy);
  runWithProbe(w, mixing);
  REQUIRE(mixing.labelled());
  REQUIRE(mixing.samples().size() >= 2);
  CHECK(mixing.samples().front().time <= 1.5e-5);  // after the first step: no release to wait for
  std::size_t large = 0;
  for (std::size_t i = 0; i < w.particles().size(); ++i) large += w.particles().rec[i].radius > 0.006f;
  REQUIRE(large > 0);
  REQUIRE(large < w.particles().size());
  for (const MixingSample& s : mixing.samples()) {
    CHECK(2 * s.all.grains > w.particles().size());  // cells of under 4 grains are left out
    CHECK(std::isfinite(s.all.index));
    CHECK(s.spreadRatio > 0.5);  // a random fill: about 1
    CHECK(s.spreadRatio < 1.5);
  }
  // One size: nothing to label by size, refused by field.
  World same(parseScene(bed("radius = 0.005", "size"), "one"));
  CHECK_THROWS_WITH(MixingProbe(same, 0.05, 0.02, OutputSpec::MixingLabel::Size),
                    Catch::Contains("output.mixing_by") && Catch::Contains("two sizes"));
  CHECK_THROWS_WITH(parseScene(bed(two, "sizes"), "bad"), Catch::Contains("output.mixing_by") &&
                                                              Catch::Contains("halves or size") &&
                                                              Catch::Contains("'sizes'"));
}

TEST_CASE("the segregation demo: two sizes in the drum, measured by size", "[measures][segregation][scene]") {
  const SceneSpec s = loadScene(std::string(DEM_SOURCE_DIR) + "/assets/scenes/demos/segregation.toml");
  CHECK(s.output.measures);
  CHECK(s.output.mixingBy == OutputSpec::MixingLabel::Size);
  CHECK(smallestRadius(s) == Approx(0.004));
  CHECK(largestRadius(s) == Approx(0.008));
  const World w{SceneSpec(s)};
  CHECK(w.warnings().empty());  // no packed-bed or stiffness warning: the demo runs clean
}

TEST_CASE("measures: the 2D study section blocks at d = 20 mm with friction on grains and pipes, not without",
          "[measures][scene]") {
  // gap_2d.toml (the blockage study's 2D section, L = 40 mm) at d/L = 1/2: friction 0.3 on grains
  // and pipes holds an arch on a pipe (docs/STUDY.md: 3 of 3 seeds, about 30 % out); with the
  // pipes frictionless it flows on (96 % out by the end over 3 seeds; this seed 92 %).
  const std::string text = dem::test::sourceFile("assets/scenes/study/gap_2d.toml");
  for (const double wallFriction : {0.3, 0.0}) {
    INFO("walls.friction = " << wallFriction);
    World w(parseScene(
        text, "gap_2d",
        {{"emitter.radius", "0.01"}, {"grain.friction", "0.3"}, {"walls.friction", fmt::format("{}", wallFriction)}}));
    w.advanceTo(w.spec().simulation.until);
    const DischargeMeasures m = measureDischarge(w, w.spec().output.jamWindow);
    if (wallFriction > 0.0) {
      CHECK(m.blocked);
      CHECK(m.exited < m.placed / 2);
      CHECK(m.heldWall.rfind("pipe", 0) == 0);
      CHECK(m.heldY > 0.09);  // on the pipe bank (its lowest corner at y = 0.095), not the floor
    } else {
      CHECK_FALSE(m.blocked);
      CHECK(m.exited > m.placed * 17 / 20);
    }
  }
}

TEST_CASE("a checkpoint keeps the mixing measure's labels and samples, and refuses a damaged state",
          "[measures][checkpoint]") {
  const std::string dir = dem::test::scratchDir("mixing-checkpoint");
  World w(parseScene(dem::test::sourceFile("assets/scenes/dryer_small.toml"), "dryer_small"));
  MixingProbe m(w, 0.02, 0.0, OutputSpec::MixingLabel::Halves);
  w.addProbe(m);
  w.advanceTo(0.27);  // past the release at 0.2 s: the halves are fixed
  w.removeProbe(m);
  REQUIRE(m.labelled());
  REQUIRE(m.samples().size() >= 3);
  w.writeCheckpoint(dir + "/with.bin", {&m});
  w.writeCheckpoint(dir + "/without.bin");
  World a = World::readCheckpoint(dir + "/with.bin");
  MixingProbe ma(a, 0.02, 0.0, OutputSpec::MixingLabel::Halves);
  CHECK(a.restoreProbe(ma));
  CHECK(ma.labelled());
  REQUIRE(ma.samples().size() == m.samples().size());
  for (std::size_t k = 0; k < m.samples().size(); ++k) {
    CHECK(ma.samples()[k].time == m.samples()[k].time);
    CHECK(ma.samples()[k].all.grains == m.samples()[k].all.grains);
    CHECK(ma.samples()[k].rows.size() == m.samples()[k].rows.size());
  }
  CHECK(ma.saveState() == m.saveState());
  // Without the measure's state the probe starts afresh (the run says the halves are lost).
  World b = World::readCheckpoint(dir + "/without.bin");
  MixingProbe mb(b, 0.02, 0.0, OutputSpec::MixingLabel::Halves);
  CHECK_FALSE(b.restoreProbe(mb));
  CHECK_FALSE(mb.labelled());
  // Cut short, or a label that is not 0, 1 or 255: refused by name.
  std::vector<std::byte> bytes = m.saveState();
  std::vector<std::byte> cut(bytes.begin(), bytes.end() - 5);
  CHECK_THROWS_WITH(mb.restoreState(cut), Catch::Contains("the mixing measure's state"));
  std::vector<std::byte> bad = bytes;
  bad[16] = std::byte{7};  // the first label, after the next sample's time and the label count
  CHECK_THROWS_WITH(mb.restoreState(bad), Catch::Contains("label 7"));
}
