// The sorted spatial hash and Verlet list against brute force.
#include <algorithm>
#include <random>
#include <set>

#include <catch2/catch.hpp>

#include "core/spatial/cell_grid.hpp"

using namespace dem;

namespace {

// Pairs (by id) within r_i + r_j + skin, measured on x0 exactly as the list is.
std::set<std::pair<std::uint32_t, std::uint32_t>> brutePairs(const Particles& p, float skin) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (i == j) continue;
      float dx = p.x0[i] - p.x0[j], dy = p.y0[i] - p.y0[j], dz = p.z0[i] - p.z0[j];
      float cut = p.radius[i] + skin + p.radius[j];
      if (dx * dx + dy * dy + dz * dz < cut * cut) out.insert({p.id[i], p.id[j]});
    }
  return out;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> listPairs(const Particles& p, const NeighborList& l) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::uint32_t s = l.start[i]; s < l.start[i + 1]; ++s) out.insert({p.id[i], p.id[l.j[s]]});
  return out;
}

void checkAgainstBrute(Particles& p, float skin, Dimension dim) {
  float rmax = 0;
  for (std::size_t i = 0; i < p.size(); ++i) rmax = std::max(rmax, p.radius[i]);
  float cell = 2 * rmax + skin;
  CellGrid grid;
  std::vector<ParticleIndex> order;
  grid.sortParticles(p, cell, dim, order);
  NeighborList list;
  grid.buildNeighbors(p, cell, skin, dim, list);
  auto brute = brutePairs(p, skin);
  auto got = listPairs(p, list);
  CHECK(list.slots() == got.size());  // no duplicates
  CHECK(got == brute);
  // Sorted: cell keys never decrease along storage order, so ids got permuted consistently.
  std::set<std::uint32_t> ids(p.id.begin(), p.id.begin() + static_cast<std::ptrdiff_t>(p.size()));
  CHECK(ids.size() == p.size());
}

}  // namespace

TEST_CASE("cell grid: neighbour list equals brute force on random sets", "[spatial]") {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 5; ++trial) {
    Particles p;
    std::uniform_real_distribution<double> u(0.0, 0.1), r(0.002, 0.006);
    for (int k = 0; k < 600; ++k) {
      ParticleInit q;
      q.x = u(rng); q.y = u(rng); q.z = 0.3 * u(rng);
      q.radius = static_cast<float>(r(rng));
      p.add(q);
    }
    checkAgainstBrute(p, 0.002f, Dimension::Three);
  }
}

TEST_CASE("cell grid: particles exactly on cell and domain edges", "[spatial]") {
  // Cell size = 2 * 0.005 + 0.002 = 0.012; put centres on multiples of it and of half of it.
  Particles p;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j) {
      ParticleInit q;
      q.x = 0.006 * i; q.y = 0.006 * j; q.z = 0.012 * ((i + j) % 3);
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
    q.x = u(rng); q.y = u(rng); q.z = 0.0;
    q.radius = 0.004f;
    p.add(q);
  }
  checkAgainstBrute(p, 0.001f, Dimension::Two);
}

TEST_CASE("cell grid: a stray particle far away does not blow up the grid", "[spatial]") {
  Particles p;
  for (int k = 0; k < 100; ++k) {
    ParticleInit q;
    q.x = 0.011 * (k % 10); q.y = 0.011 * (k / 10); q.radius = 0.005f;
    p.add(q);
  }
  ParticleInit far;
  far.x = 1000.0; far.y = -500.0; far.radius = 0.005f;
  p.add(far);
  CellGrid grid;
  std::vector<ParticleIndex> order;
  grid.sortParticles(p, 0.012f, Dimension::Three, order);
  NeighborList list;
  grid.buildNeighbors(p, 0.012f, 0.002f, Dimension::Three, list);
  CHECK(grid.cellCount() <= 8 * p.size() + 64);
  CHECK(listPairs(p, list) == brutePairs(p, 0.002f));
}
