// Emitters: the scene's seed drives the fill's random draws; size distributions.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/scenario/emitters.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

using namespace dem;
using Catch::Matchers::Contains;

namespace {

// A box of grains, no walls and no gravity: the fill as placed, nothing moves it.
std::string fillScene(const std::string& simulation, const std::string& emitter) {
  return fmt::format(R"(
[simulation]
gravity = [0, 0, 0]
{}
[[emitter]]
min = [0, 0, 0]
max = [0.1, 0.1, 0.1]
spacing = 1.1
jitter = 0.05
{}
)",
                     simulation, emitter);
}

World fill(const std::string& simulation, const std::string& emitter = "radius = 0.005") {
  return World(parseScene(fillScene(simulation, emitter), "fill"));
}

}  // namespace

TEST_CASE("simulation.seed: 0 is the default fill, another seed another fill of as many grains", "[emitters]") {
  World none = fill(""), zero = fill("seed = 0"), one = fill("seed = 1"), big = fill("seed = 9223372036854775807");
  REQUIRE(none.particles().size() > 500);
  CHECK(zero.stateHash() == none.stateHash());
  CHECK(one.stateHash() != none.stateHash());
  CHECK(big.stateHash() != one.stateHash());
  // The jitter moves grains, it does not remove sites: every seed fills every site.
  CHECK(one.particles().size() == none.particles().size());
  CHECK(big.particles().size() == none.particles().size());
  // The same seed, the same fill.
  CHECK(fill("seed = 1").stateHash() == one.stateHash());
}

TEST_CASE("simulation.seed must be a non-negative integer", "[emitters][input]") {
  auto parse = [](const std::string& sim) { return parseScene(fillScene(sim, "radius = 0.005"), "fill"); };
  CHECK_THROWS_WITH(parse("seed = -1"), Contains("simulation.seed") && Contains("must be >= 0, got -1"));
  CHECK_THROWS_WITH(parse("seed = 1.5"), Contains("simulation.seed") && Contains("non-negative integer"));
  CHECK_THROWS_WITH(parse("seed = \"a\""), Contains("simulation.seed"));
  CHECK(parse("seed = 42").simulation.seed == 42u);
}

namespace {

// A big fill (no walls, no gravity) of an emitter with the given size fields: dimension 2 or 3,
// about 8000 grains either way.
World sizedFill(int dim, const std::string& sizes, const std::string& sim = "") {
  const double side = dim == 2 ? 0.76 : 0.17;  // m: ~90 x 90 or ~20^3 sites at 8.4 mm pitch
  return World(parseScene(fmt::format(R"(
[simulation]
dimension = {}
gravity = [0, 0, 0]
{}
[[emitter]]
min = [0, 0, 0]
max = [{}, {}, {}]
spacing = 1.05
jitter = 0.02
{}
)",
                                      dim, sim, side, side, dim == 2 ? 0.0 : side, sizes),
                          "sized"));
}

std::vector<double> radiiOf(const World& w) {
  const Particles& p = w.particles();
  std::vector<double> r(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) r[p.id[i]] = static_cast<double>(p.rec[i].radius);  // by id
  return r;
}

/// One histogram bin: the share of the total weight its grains carry and that share's standard
/// error (delta method: sqrt(sum (y_i - s w_i)^2) / sum w, y_i = w_i in the bin, else 0; for
/// w = 1 the binomial sqrt(n s (1 - s)) / n).
struct Share {
  double share = 0.0, sigma = 0.0;
};

/// Shares of weight r^power in the bins [edges[k], edges[k + 1]).
std::vector<Share> shares(const std::vector<double>& r, const std::vector<double>& edges, double power) {
  const std::size_t bins = edges.size() - 1;
  std::vector<double> y(bins, 0.0);
  double total = 0.0;
  auto binOf = [&](double v) {
    std::size_t k = 0;
    while (k + 1 < bins && v >= edges[k + 1]) ++k;
    return k;
  };
  for (double v : r) {
    y[binOf(v)] += std::pow(v, power);
    total += std::pow(v, power);
  }
  std::vector<Share> out(bins);
  for (std::size_t k = 0; k < bins; ++k) out[k].share = y[k] / total;
  std::vector<double> var(bins, 0.0);
  for (double v : r) {
    const double w = std::pow(v, power);
    const std::size_t b = binOf(v);
    for (std::size_t k = 0; k < bins; ++k) {
      const double d = (k == b ? w : 0.0) - out[k].share * w;
      var[k] += d * d;
    }
  }
  for (std::size_t k = 0; k < bins; ++k) out[k].sigma = std::sqrt(var[k]) / total;
  return out;
}

std::vector<double> evenEdges(double lo, double hi, int bins) {
  std::vector<double> e;
  for (int k = 0; k <= bins; ++k) e.push_back(lo + (hi - lo) * k / bins);
  e.back() = std::nextafter(hi, 1.0);  // the largest radius (its fp32 value may exceed hi) in the last bin
  return e;
}

// Every share within 5 standard errors of its expected value (the fill is deterministic; 5
// sigma is where a correct draw fails by chance once in ~10^5 seeds per bin).
void checkShares(const std::vector<Share>& got, const std::vector<double>& expected) {
  REQUIRE(got.size() == expected.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    INFO(fmt::format("bin {}: share {:.4f} +- {:.4f}, expected {:.4f}", k, got[k].share, got[k].sigma, expected[k]));
    CHECK(std::abs(got[k].share - expected[k]) < 5.0 * got[k].sigma);
  }
}

}  // namespace

TEST_CASE("radius_min/radius_max, uniform: radii in range, uniform by number", "[emitters][sizes]") {
  const double lo = 0.002, hi = 0.004;
  World w = sizedFill(3, "radius_min = 0.002\nradius_max = 0.004\ndistribution = \"uniform\"");
  const std::vector<double> r = radiiOf(w);
  REQUIRE(r.size() > 7000);
  CHECK(*std::min_element(r.begin(), r.end()) >= static_cast<double>(static_cast<float>(lo)));
  CHECK(*std::max_element(r.begin(), r.end()) <= static_cast<double>(static_cast<float>(hi)));
  checkShares(shares(r, evenEdges(lo, hi, 10), 0.0), std::vector<double>(10, 0.1));
  // The lattice is the largest grain's: as many sites as a one-radius fill of radius_max.
  CHECK(w.particles().size() == sizedFill(3, "radius = 0.004").particles().size());
  // The distribution's own fields set what depends on the smallest and largest grains.
  CHECK(smallestRadius(w.spec()) == lo);
  CHECK(largestRadius(w.spec()) == hi);
  CHECK(w.timeStep().contactTime == sizedFill(3, "radius = 0.002").timeStep().contactTime);
}

TEST_CASE("radius_min/radius_max, uniform_volume: each radius interval carries equal mass", "[emitters][sizes]") {
  const double lo = 0.002, hi = 0.004;
  for (int dim : {3, 2}) {
    // Mass ~ r^D (D = 3 spheres, 2 disks): number density ~ r^-D, cumulative number
    // F(r) = (lo^(1-D) - r^(1-D)) / (lo^(1-D) - hi^(1-D)).
    const double d = dim;
    World w = sizedFill(dim, "radius_min = 0.002\nradius_max = 0.004\ndistribution = \"uniform_volume\"");
    const std::vector<double> r = radiiOf(w);
    INFO(dim << "D, " << r.size() << " grains");
    REQUIRE(r.size() > 7000);
    CHECK(*std::min_element(r.begin(), r.end()) >= static_cast<double>(static_cast<float>(lo)));
    CHECK(*std::max_element(r.begin(), r.end()) <= static_cast<double>(static_cast<float>(hi)));
    const std::vector<double> edges = evenEdges(lo, hi, 10);
    checkShares(shares(r, edges, d), std::vector<double>(10, 0.1));
    auto F = [&](double x) {
      return (std::pow(lo, 1 - d) - std::pow(x, 1 - d)) / (std::pow(lo, 1 - d) - std::pow(hi, 1 - d));
    };
    std::vector<double> number;
    for (int k = 0; k < 10; ++k) number.push_back(F(lo + (hi - lo) * (k + 1) / 10) - F(lo + (hi - lo) * k / 10));
    checkShares(shares(r, edges, 0.0), number);
    CHECK(number.front() > 2.0 * number.back());  // far from uniform by number
  }
}

TEST_CASE("radii with fractions: discrete sizes by number, or by volume", "[emitters][sizes]") {
  const std::vector<double> sizes = {0.002, 0.003, 0.004}, fractions = {0.5, 0.3, 0.2};
  const std::vector<double> edges = {0.0015, 0.0025, 0.0035, 0.0045};
  const std::string fields = "radii = [0.002, 0.003, 0.004]\nfractions = [0.5, 0.3, 0.2]\n";
  {
    const std::vector<double> r = radiiOf(sizedFill(3, fields));
    REQUIRE(r.size() > 7000);
    CHECK(std::count_if(r.begin(), r.end(), [](double v) {
            return v != double(0.002f) && v != double(0.003f) && v != double(0.004f);
          }) == 0);
    checkShares(shares(r, edges, 0.0), fractions);
  }
  for (int dim : {3, 2}) {
    INFO(dim << "D, by volume");
    const std::vector<double> r = radiiOf(sizedFill(dim, fields + "by = \"volume\""));
    REQUIRE(r.size() > 7000);
    checkShares(shares(r, edges, dim), fractions);
    // By number: fraction / r^D, normalised.
    std::vector<double> number;
    double total = 0.0;
    for (std::size_t k = 0; k < 3; ++k) total += fractions[k] / std::pow(sizes[k], dim);
    for (std::size_t k = 0; k < 3; ++k) number.push_back(fractions[k] / std::pow(sizes[k], dim) / total);
    checkShares(shares(r, edges, 0.0), number);
  }
}

TEST_CASE("size draws: the seed changes them, one size keeps the one-radius fill's bits", "[emitters][sizes]") {
  const std::string range = "radius_min = 0.002\nradius_max = 0.004";
  const std::vector<double> a = radiiOf(sizedFill(3, range)), b = radiiOf(sizedFill(3, range, "seed = 7"));
  REQUIRE(a.size() == b.size());  // the sites are the largest grain's: every seed fills them all
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != b[i];
  CHECK(differ > a.size() * 9 / 10);
  CHECK(radiiOf(sizedFill(3, range, "seed = 7")) == b);  // and the same seed draws the same
  // A distribution of one size is that radius: the same fill, bit for bit, as `radius`.
  const std::uint64_t one = sizedFill(3, "radius = 0.003").stateHash();
  CHECK(sizedFill(3, "radii = [0.003]\nfractions = [1]").stateHash() == one);
  CHECK(sizedFill(3, "radius_min = 0.003\nradius_max = 0.003").stateHash() == one);
  CHECK(sizedFill(3, "radius_min = 0.003\nradius_max = 0.003\ndistribution = \"uniform_volume\"").stateHash() == one);
}

TEST_CASE("size draws: a checkpoint between batches restarts bit for bit", "[emitters][sizes][checkpoint]") {
  const std::string text = R"(
[simulation]
[grain]
restitution = 0.5
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[emitter]]
min = [0, 0.01, 0]
max = [0.05, 0.05, 0.05]
radius_min = 0.002
radius_max = 0.004
distribution = "uniform_volume"
batches = 3
interval = 0.01
)";
  const std::string dir = std::string(DEM_BINARY_DIR) + "/test-scratch/sizes-checkpoint";
  std::filesystem::create_directories(dir);
  World straight(parseScene(text, "sizes"));
  straight.advanceTo(0.03);
  World first(parseScene(text, "sizes"));
  first.advanceTo(0.005);
  first.writeCheckpoint(dir + "/a.bin");
  World resumed = World::readCheckpoint(dir + "/a.bin");
  resumed.advanceTo(0.03);
  CHECK(straight.pairLaw() == LawKind::LinearPair);  // grains of different masses: per-pair dashpot
  CHECK(resumed.particles().size() == straight.particles().size());
  CHECK(resumed.stateHash() == straight.stateHash());
}

TEST_CASE("size fields: bad values are refused naming the field", "[emitters][sizes][input]") {
  auto parse = [](const std::string& sizes) { return parseScene(fillScene("", sizes), "sizes"); };
  CHECK_THROWS_WITH(parse("radius_min = 0\nradius_max = 0.004"), Contains("emitter[0].radius_min: must be > 0, got 0"));
  CHECK_THROWS_WITH(parse("radius_min = 0.004\nradius_max = 0.002"),
                    Contains("emitter[0].radius_max: must be >= radius_min = 0.004, got 0.002"));
  CHECK_THROWS_WITH(parse("radius_min = 0.002"), Contains("emitter[0].radius_max: is required with radius_min"));
  CHECK_THROWS_WITH(parse("radius_max = 0.002"), Contains("emitter[0].radius_min: is required with radius_max"));
  CHECK_THROWS_WITH(parse("radius = 0.003\nradius_min = 0.002\nradius_max = 0.004"),
                    Contains("emitter[0].radius_min: conflicts with radius: give one of"));
  CHECK_THROWS_WITH(parse("radius = 0.003\nradii = [0.002]\nfractions = [1]"),
                    Contains("emitter[0].radii: conflicts with radius"));
  CHECK_THROWS_WITH(parse("radius_min = 0.002\nradius_max = 0.004\nradii = [0.002]\nfractions = [1]"),
                    Contains("emitter[0].radii: conflicts with radius_min/radius_max"));
  CHECK_THROWS_WITH(parse("radius_min = 0.002\nradius_max = 0.004\ndistribution = \"normal\""),
                    Contains("emitter[0].distribution: must be uniform or uniform_volume, got 'normal'"));
  CHECK_THROWS_WITH(parse("radius = 0.003\ndistribution = \"uniform\""),
                    Contains("emitter[0].distribution: applies to"));
  CHECK_THROWS_WITH(parse("radii = [0.002, 0.003]\nfractions = [0.5, 0.4]"),
                    Contains("emitter[0].fractions: sum to 0.9, not 1"));
  CHECK_THROWS_WITH(parse("radii = [0.002, 0.003]\nfractions = [1]"),
                    Contains("emitter[0].fractions: has 1 entries for 2 radii"));
  CHECK_THROWS_WITH(parse("radii = [0.002, -0.003]\nfractions = [0.5, 0.5]"),
                    Contains("emitter[0].radii: radii[1] must be > 0, got -0.003"));
  CHECK_THROWS_WITH(parse("radii = [0.002, 0.003]\nfractions = [1, 0]"),
                    Contains("emitter[0].fractions: fractions[1] must be > 0"));
  CHECK_THROWS_WITH(parse("radii = []\nfractions = []"), Contains("emitter[0].radii: must be a non-empty array"));
  CHECK_THROWS_WITH(parse("radii = [0.002]"), Contains("emitter[0].fractions: is required with radii"));
  CHECK_THROWS_WITH(parse("fractions = [1]"), Contains("emitter[0].radii: is required with fractions"));
  CHECK_THROWS_WITH(parse("radii = [0.002]\nfractions = [1]\nby = \"mass\""),
                    Contains("emitter[0].by: must be number or volume, got 'mass'"));
  CHECK_THROWS_WITH(parse("radius = 0.003\nby = \"volume\""),
                    Contains("emitter[0].by: applies to radii/fractions only"));
  CHECK_THROWS_WITH(parse(""), Contains("emitter[0].radius: is required"));
  // Within 1e-6 of 1 passes.
  CHECK_NOTHROW(parse("radii = [0.002, 0.003]\nfractions = [0.3333333, 0.6666667]"));
  // A spec built in code is checked by World the same way.
  SceneSpec s = parse("radius = 0.003");
  s.emitters[0].sizes = EmitterSpec::Sizes::Discrete;
  s.emitters[0].radii = {0.002, 0.003};
  s.emitters[0].fractions = {0.5, 0.6};
  CHECK_THROWS_WITH(World(s), Contains("emitter[0].fractions: sum to 1.1"));
}

TEST_CASE("split placement: each process keeps a share and together they place one batch", "[emitters][mpi]") {
  // Three emitters as three processes would run them (no other grains: the occupancy shared
  // is each one's own), with a per_batch cap below the box's free sites.
  const SceneSpec spec = parseScene(fillScene("", "radius = 0.005\nper_batch = 500\nvelocity = [0.1, 0, 0]"), "fill");
  const std::vector<WallKernel> walls;
  auto place = [&](std::function<std::pair<std::size_t, std::size_t>(std::size_t)> share) {
    Emitters e(spec.emitters, spec.grain.density, false, spec.simulation.seed);
    if (share) {
      e.shareOccupancy = [](std::vector<std::uint8_t>&) {};
      e.shareOf = std::move(share);
    }
    Particles p;
    REQUIRE(e.emitDue(0.0, p, walls, 0.005));
    return p;
  };
  const Particles one = place(nullptr);
  REQUIRE(one.size() == 500);
  std::vector<std::uint8_t> seen(one.size(), 0);
  std::size_t held = 0;
  for (std::size_t r = 0; r < 3; ++r) {
    const Particles part = place([r](std::size_t placed) {
      return std::pair<std::size_t, std::size_t>{r * placed / 3, (r + 1) * placed / 3};
    });
    // Every id is handed out on every process (the next batch's ids agree); a process
    // stores only its share, each grain as one process places it. (The position frames agree
    // only where the processes share their bounds, World's hook: here each fits its own, so
    // positions agree to its quantum, 1e-10 m; the mpi tests check the bits.)
    CHECK(part.nextId() == one.nextId());
    held += part.size();
    for (std::size_t i = 0; i < part.size(); ++i) {
      const std::uint32_t id = part.id[i];
      REQUIRE(id < one.size());
      CHECK(id >= r * 500 / 3);
      CHECK(id < (r + 1) * 500 / 3);
      CHECK(seen[id] == 0);
      seen[id] = 1;
      CHECK(part.px(i) == Approx(one.px(id)).margin(1e-9));
      CHECK(part.py(i) == Approx(one.py(id)).margin(1e-9));
      CHECK(part.pz(i) == Approx(one.pz(id)).margin(1e-9));
      CHECK(part.vx[i] == one.vx[id]);
      CHECK(part.rec[i].radius == one.rec[id].radius);
    }
  }
  CHECK(held == one.size());
}
