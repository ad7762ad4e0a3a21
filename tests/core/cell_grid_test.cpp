// The sorted spatial hash and Verlet list against brute force.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include <catch2/catch.hpp>

#include "core/simd/records.hpp"
#include "core/spatial/cell_grid.hpp"

using namespace dem;

namespace {

// Pairs (by id) within r_i + r_j + skin, measured on the fp32 build positions exactly as the
// list is.
std::set<std::pair<std::uint32_t, std::uint32_t>> brutePairs(const Particles& p, float skin) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (i == j) continue;
      float dx = buildPosition(p.px(i)) - buildPosition(p.px(j)), dy = buildPosition(p.py(i)) - buildPosition(p.py(j)),
            dz = buildPosition(p.pz(i)) - buildPosition(p.pz(j));
      float cut = p.rec[i].radius + skin + p.rec[j].radius;
      if (dx * dx + dy * dy + dz * dz < cut * cut) out.insert({p.id[i], p.id[j]});
    }
  return out;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> listPairs(const Particles& p, const NeighborList& l) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t k = 0; k < l.neighbors(i); ++k) out.insert({p.id[i], p.id[l.neighbor(i, k)]});
  return out;
}

// The slot-major layout: past its count every entry of a particle is offset 0 (itself), padding
// lanes have none, and a block is exactly as deep as its busiest particle.
void checkLayout(const Particles& p, const NeighborList& l) {
  std::size_t blocks = padded(p.size()) / kBlock, bad = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    std::size_t depth = (l.blockStart[b + 1] - l.blockStart[b]) / kBlock, busiest = 0;
    for (std::size_t i = b * kBlock; i < (b + 1) * kBlock; ++i) {
      std::size_t count = i < p.size() ? l.neighbors(i) : 0;
      busiest = std::max(busiest, count);
      for (std::size_t k = count; k < depth; ++k) bad += l.offset(l.historySlot(i, k)) != 0;
      // A row ascends in the neighbour's index (the history carry-over relies on it).
      for (std::size_t k = 1; k < count; ++k) bad += l.neighbor(i, k) <= l.neighbor(i, k - 1);
    }
    CHECK(depth == busiest);
  }
  CHECK(bad == 0);
}

// Both offset widths: int16 (what these small sets get) and int32 (forced by a zero span).
void checkAgainstBrute(Particles& p, float skin, Dimension dim) {
  float rmax = 0;
  for (std::size_t i = 0; i < p.size(); ++i) rmax = std::max(rmax, p.rec[i].radius);
  float cell = 2 * rmax + skin;
  CellGrid grid;
  std::vector<ParticleIndex> order;
  grid.sortParticles(p, cell, dim, order);
  auto brute = brutePairs(p, skin);
  for (std::int32_t span : {NeighborList::kNarrowSpan, 0}) {
    INFO("narrow span " << span);
    grid.setNarrowSpan(span);
    NeighborList list;
    grid.buildNeighbors(p, cell, skin, dim, list);
    CHECK(list.narrow() == (span > 0));
    CHECK((list.narrow() ? list.far.size() : list.near.size()) == 0);
    auto got = listPairs(p, list);
    CHECK(list.slots() == got.size());  // no duplicates
    CHECK(got == brute);
    checkLayout(p, list);
    CHECK(list.layoutError(p.size()).empty());
  }
  // Sorted: cell keys never decrease along storage order, so ids got permuted consistently.
  std::set<std::uint32_t> ids(p.id.begin(), p.id.begin() + static_cast<std::ptrdiff_t>(p.size()));
  CHECK(ids.size() == p.size());
}

// Sorts p and builds its list in 3D with 12 mm cells and a 2 mm skin (10 mm grains).
NeighborList sortAndBuild(Particles& p, CellGrid& grid) {
  std::vector<ParticleIndex> order;
  grid.sortParticles(p, 0.012f, Dimension::Three, order);
  NeighborList list;
  grid.buildNeighbors(p, 0.012f, 0.002f, Dimension::Three, list);
  return list;
}

}  // namespace

TEST_CASE("cell grid: neighbour list equals brute force on random sets", "[spatial]") {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 5; ++trial) {
    Particles p;
    std::uniform_real_distribution<double> u(0.0, 0.1), r(0.002, 0.006);
    for (int k = 0; k < 600; ++k) {
      ParticleInit q;
      q.x = u(rng);
      q.y = u(rng);
      q.z = 0.3 * u(rng);
      q.radius = static_cast<float>(r(rng));
      p.add(q);
    }
    checkAgainstBrute(p, 0.002f, Dimension::Three);
  }
}

TEST_CASE("neighbour list check: a damaged list (as from a corrupt checkpoint) is refused", "[spatial][checkpoint]") {
  Particles p;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 0.05);
  for (int k = 0; k < 200; ++k) {
    ParticleInit q;
    q.x = u(rng);
    q.y = u(rng);
    q.z = u(rng);
    p.add(q);
  }
  CellGrid grid;
  NeighborList good = sortAndBuild(p, grid);
  const std::size_t total = good.total;
  good.total = 0;
  REQUIRE(good.layoutError(p.size()).empty());
  CHECK(good.total == total);  // recomputed from the slots
  std::size_t i = 0;
  while (good.neighbors(i) == 0) ++i;
  const std::size_t first = good.historySlot(i, 0);
  auto damaged = [&](auto&& change) {
    NeighborList l = good;
    change(l);
    return l.layoutError(p.size());
  };
  // A neighbour outside the columns; a neighbour after the row's end (offset 0); a neighbour of a
  // padding lane (200 grains: lanes 200-207 of the last block are padding).
  CHECK(damaged([&](NeighborList& l) {
          l.near[first] = static_cast<std::int16_t>(-static_cast<std::ptrdiff_t>(i) - 1);
        }) == "neighbour offsets");
  std::size_t g = 0;
  while (g < p.size() && good.depth(g) < good.neighbors(g) + 2) ++g;
  REQUIRE(g < p.size());
  CHECK(damaged([&](NeighborList& l) { l.near[l.historySlot(g, l.neighbors(g) + 1)] = l.near[l.historySlot(g, 0)]; }) ==
        "neighbour offsets");
  REQUIRE(padded(p.size()) > p.size());
  CHECK(damaged([&](NeighborList& l) { l.near[l.historySlot(p.size(), 0)] = -1; }) == "neighbour offsets");
  // Blocks that do not add up, offsets that do not fill them, lists of another size.
  CHECK(damaged([&](NeighborList& l) { l.blockStart[1] += 1; }) == "neighbour blocks");
  CHECK(damaged([&](NeighborList& l) { l.near.pop_back(); }) == "neighbour offsets");
  CHECK(NeighborList(good).layoutError(p.size() + kBlock) == "neighbour blocks");
  // The neighbour counts come from the slots: the row up to its first 0.
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::size_t m = good.neighbors(k);
    CHECK(m <= good.depth(k));
    if (m < good.depth(k)) CHECK(good.offset(good.historySlot(k, m)) == 0);
  }
}

TEST_CASE("cell grid: particles exactly on cell and domain edges", "[spatial]") {
  // Cell size = 2 * 0.005 + 0.002 = 0.012; put centres on multiples of it and of half of it.
  Particles p;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j) {
      ParticleInit q;
      q.x = 0.006 * i;
      q.y = 0.006 * j;
      q.z = 0.012 * ((i + j) % 3);
      q.radius = 0.005f;
      p.add(q);
    }
  checkAgainstBrute(p, 0.002f, Dimension::Three);
}

TEST_CASE("cell grid: 2D disks", "[spatial]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 0.2);
  Particles p;
  for (int k = 0; k < 500; ++k) {
    ParticleInit q;
    q.x = u(rng);
    q.y = u(rng);
    q.z = 0.0;
    q.radius = 0.004f;
    p.add(q);
  }
  checkAgainstBrute(p, 0.001f, Dimension::Two);
}

TEST_CASE("cell grid: a stray particle far away does not blow up the grid", "[spatial]") {
  Particles p;
  for (int k = 0; k < 100; ++k) {
    ParticleInit q;
    q.x = 0.011 * (k % 10);
    q.y = 0.011 * (k / 10);
    q.radius = 0.005f;
    p.add(q);
  }
  ParticleInit far;
  far.x = 1000.0;
  far.y = -500.0;
  far.radius = 0.005f;
  p.add(far);
  CellGrid grid;
  NeighborList list = sortAndBuild(p, grid);
  CHECK(grid.cellCount() <= 8 * p.size() + 64);
  CHECK(listPairs(p, list) == brutePairs(p, 0.002f));
}

TEST_CASE("cell grid: two grains at one point are refused by id", "[spatial]") {
  Particles p;
  for (int k = 0; k < 3; ++k) {
    ParticleInit q;
    q.x = k == 2 ? 0.0 : 0.02 * k;
    q.radius = 0.005f;
    p.add(q);
  }
  CellGrid grid;
  std::vector<ParticleIndex> order;
  grid.sortParticles(p, 0.012f, Dimension::Three, order);
  NeighborList list;
  CHECK_THROWS_WITH(grid.buildNeighbors(p, 0.012f, 0.002f, Dimension::Three, list),
                    Catch::Contains("grains 0 and 2 are at the same position") ||
                        Catch::Contains("grains 2 and 0 are at the same position"));
}

TEST_CASE("position frame: a power-of-two quantum, exact neighbour differences, exact reframing", "[spatial]") {
  // A 1.2 m tower plus a margin: the frame's int32 coordinates stay within 2^30 of 2^30.
  const double lo[3] = {-0.3, 0.0, -0.05}, hi[3] = {0.3, 1.2, 0.05}, margin = 0.01;
  PositionFrame f = PositionFrame::covering(lo, hi, margin);
  int e = 0;
  CHECK(std::frexp(double(f.quantum), &e) == 0.5);  // a power of two
  CHECK(double(f.quantum) * f.scale == 1.0);
  CHECK(f.wellFormed());
  PositionFrame bad = f;
  bad.quantum = 3.0f;
  bad.scale = 1.0 / 3.0;  // not a power of two
  CHECK_FALSE(bad.wellFormed());
  bad = f;
  bad.origin[1] += 0.5 * double(f.quantum);  // not whole quanta
  CHECK_FALSE(bad.wellFormed());
  for (int a = 0; a < 3; ++a) {
    CHECK(std::floor(f.origin[a] * f.scale) == f.origin[a] * f.scale);  // whole quanta
    CHECK(f.holds(lo[a] - margin, a, 0.0));
    CHECK(f.holds(hi[a] + margin, a, 0.0));
    CHECK(std::abs(double(f.quanta(0.5 * (lo[a] + hi[a]), a)) - std::ldexp(1.0, 30)) <= 2.0);
  }
  CHECK_FALSE(f.holds(1e6, 0, 0.0));
  // The finest such quantum: half of it would not cover the tower.
  CHECK(0.5 * (hi[1] - lo[1]) + margin > std::ldexp(1.0, 29) * double(f.quantum) - 2.0 * double(f.quantum));
  // Two grains 0.01 m apart anywhere in the tower: the difference is the double one to within
  // the quantum plus fp32's rounding of 0.01 m; encode and decode round-trip to a double's ulp.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0, trip = 0;
  for (int k = 0; k < 10000; ++k) {
    double a = lo[1] + (hi[1] - lo[1]) * u(rng), b = a - 0.01 * u(rng);
    double got = double(fixedDifference(f.quanta(a, 1), f.quanta(b, 1), f.quantum));
    worst = std::max(worst, std::abs(got - (a - b)));
    std::int32_t q = 0, r = 0;
    f.encode(a, 1, q, r);
    trip = std::max(trip, std::abs(f.decode(q, r, 1) - a));
  }
  INFO("worst difference error " << worst << " m, round trip " << trip << " m, quantum " << f.quantum << " m");
  CHECK(worst <= double(f.quantum) + std::ldexp(0.01, -24));
  CHECK(trip <= 4e-16);
  // Reframing: into a finer frame (a bed that spread) and back is exact to the bit; into a
  // coarser one it moves a position by less than 2^-32 of that quantum.
  const double lo2[3] = {-0.1, 0.2, -0.02}, hi2[3] = {0.1, 0.5, 0.02};
  PositionFrame g = PositionFrame::covering(lo2, hi2, 0.001);
  REQUIRE(g.quantum < f.quantum);
  for (int k = 0; k < 1000; ++k) {
    double v = 0.25 + 0.2 * u(rng);
    std::int32_t q = 0, r = 0;
    f.encode(v, 1, q, r);
    const std::int32_t q0 = q, r0 = r;
    const double before = f.decode(q, r, 1);
    g.reencode(f, 1, q, r);
    CHECK(std::abs(g.decode(q, r, 1) - before) <= 2e-16);
    f.reencode(g, 1, q, r);
    CHECK(q == q0);
    CHECK(r == r0);
  }
}

TEST_CASE("position frame: with the quantum unchanged, reframing adds quantaShift to q and keeps r", "[spatial]") {
  // What Particles::reframe does at a build whose extent kept its power of two, against
  // reencode, on frames of one quantum shifted by whole quanta either way (and wrapping q).
  const double lo[3] = {-0.3, 0.0, -0.05}, hi[3] = {0.3, 1.2, 0.05};
  const PositionFrame f = PositionFrame::covering(lo, hi, 0.01);
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::int32_t> any(std::numeric_limits<std::int32_t>::min(),
                                                  std::numeric_limits<std::int32_t>::max());
  std::uniform_int_distribution<int> quanta(-3000000, 3000000);
  for (int k = 0; k < 2000; ++k) {
    PositionFrame g = f;
    const int axis = k % 3;
    g.origin[axis] += quanta(rng) * static_cast<double>(f.quantum);
    REQUIRE(g.wellFormed());
    std::int32_t q = any(rng), r = any(rng), q2 = q, r2 = r;
    g.reencode(f, axis, q, r);
    q2 = static_cast<std::int32_t>(static_cast<std::uint32_t>(q2) + g.quantaShift(f, axis));
    CHECK(q == q2);
    CHECK(r == r2);
  }
}

TEST_CASE("particles: permute equals a gather, fixed points and cycles alike", "[spatial]") {
  std::mt19937 rng(9);
  Particles p;
  for (int k = 0; k < 300; ++k) {
    ParticleInit q;
    q.x = 0.001 * k;
    q.y = 0.002 * (k % 7);
    q.vx = k;
    q.radius = 0.005f;
    p.add(q);
  }
  // Mostly in place, as between two builds: a few swaps and one long cycle.
  std::vector<ParticleIndex> order(p.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<ParticleIndex>(k);
  for (int s = 0; s < 20; ++s) std::swap(order[rng() % order.size()], order[rng() % order.size()]);
  std::rotate(order.begin() + 100, order.begin() + 101, order.begin() + 200);
  std::vector<double> vx(p.vx.begin(), p.vx.end());
  std::vector<std::uint32_t> id(p.id.begin(), p.id.end());
  p.permute(order);
  for (std::size_t k = 0; k < order.size(); ++k) {
    CHECK(p.vx[k] == vx[order[k]]);
    CHECK(p.id[k] == id[order[k]]);
  }
}

TEST_CASE("fixed-point positions keep a creeping grain's motion that a double would round", "[spatial][physics]") {
  // 10^6 steps of 1.23e-15 m at y = 1 m: 1.23e-9 m in all. A double at 1 m rounds each step
  // to whole ulps (2.2e-16 m), ~10 % off; the fixed-point position keeps it to 1e-6.
  const double lo[3] = {-0.3, 0.0, -0.05}, hi[3] = {0.3, 1.2, 0.05};
  const PositionFrame f = PositionFrame::covering(lo, hi, 0.01);
  std::int32_t q = 0, r = 0;
  f.encode(1.0, 1, q, r);
  const double start = f.decode(q, r, 1);
  const double step = 1.23e-15;
  double plain = 1.0;
  for (int k = 0; k < 1000000; ++k) {
    advanceFixed(q, r, step * f.scale);
    plain += step;
  }
  const double moved = f.decode(q, r, 1) - start;
  INFO("fixed point moved " << moved << " m, double " << plain - 1.0 << " m");
  CHECK(std::abs(moved - 1.23e-9) < 1.23e-9 * 1e-6 + 4e-16);
  CHECK(std::abs((plain - 1.0) - 1.23e-9) > 1.23e-9 * 0.01);  // what the fixed point avoids
}
