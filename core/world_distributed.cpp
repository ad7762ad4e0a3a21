/// The World split over processes (domain decomposition), with the same bits as one process.
///
/// Each process owns a slab of cell planes along the slowest axis of the cell keys (the one
/// with the most cells: GridGeometry), chosen from the grains per plane so that the slabs hold
/// about equal counts, and kept at later builds while they stay balanced (rebalance_above).
/// Every process lays the cells out on the same box and count (agreed by reduction), so a cell,
/// a frame and a key are the same everywhere; the storage is sorted by cell, then id, so a
/// process's rows list their partners in the order one process's would, and every sum runs in
/// the same order. Ghosts (the grains of the planes beside a slab) are
/// copied after every drift; they have no rows and no wall candidates (their forces are their
/// owner's to compute). docs/SCALING.md has the design and the costs.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/world.hpp"

namespace dem {

namespace {

/// A tangential history entry carried by id: the owner grain's id, the partner's id (or a
/// wall's index), the slip.
struct IdSlip {
  std::uint32_t owner, partner;
  float sx, sy, sz;
};

/// The rank that owns `plane` (planes[r] <= plane < planes[r + 1]; empty ranges own nothing).
int ownerOf(const std::vector<std::int32_t>& planes, std::int32_t plane) {
  const auto it = std::upper_bound(planes.begin(), planes.end(), plane);
  return static_cast<int>(it - planes.begin()) - 1;
}

}  // namespace

void World::addProbe(Probe& probe) {
  if (distributed())
    throw Error(fmt::format("measures (probes) read the whole world, which {} processes split: run them on one process",
                            comm_->size()));
  probes_.push_back(&probe);
}

void World::rebuildDistributed() {
  const bool history = keepsHistory(effects_);
  const Dimension dim = spec_.simulation.dimension;
  const int me = comm_->rank(), ranks = comm_->size();
  const auto R = static_cast<std::size_t>(ranks);

  // History of the own grains, by id (their storage indices change, and so may their process).
  std::vector<IdSlip> pairHist, wallHist;
  if (history) {
    const std::size_t nb = std::min(list_.size(), p_.size());
    list_.forEachEntry(nb, [&](std::size_t i, std::size_t h, std::ptrdiff_t off) {
      if (off == 0 || i < ownBegin_ || i >= ownEnd_) return;
      if (list_.sx[h] == 0.0f && list_.sy[h] == 0.0f && list_.sz[h] == 0.0f) return;
      pairHist.push_back({p_.id[i], p_.id[static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + off)], list_.sx[h],
                          list_.sy[h], list_.sz[h]});
    });
    for (std::size_t g = 0; g < wallGrain_.size(); ++g)
      for (std::uint32_t s = wallStart_[g]; s < wallStart_[g + 1]; ++s)
        if (wsx_[s] != 0.0f || wsy_[s] != 0.0f || wsz_[s] != 0.0f)
          wallHist.push_back({p_.id[wallGrain_[g]], wallIndex_[s], wsx_[s], wsy_[s], wsz_[s]});
  }

  // The ghosts go (copies). What stays is this process's alone: its slab's grains and its
  // share of the batches placed since (each process keeps a share: Emitters::shareOf).
  {
    const std::size_t n = p_.size();
    std::vector<std::uint8_t> drop(n, 0);
    bool any = false;
    for (std::size_t i = 0; i < std::min(n, builtCount_); ++i)
      if (i < ownBegin_ || i >= ownEnd_) {
        drop[i] = 1;
        any = true;
      }
    if (any) p_.removeFlagged(drop);
  }
  // The outlet, as one process applies it: every grain here is this process's own.
  applyOutlet();

  // The box of every process's build positions and their count: the grid and the frame
  // one process would lay out.
  std::vector<float> bx(p_.size()), by(p_.size()), bz(p_.size());
  float lo[3] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
                 std::numeric_limits<float>::infinity()};
  float hi[3] = {-lo[0], -lo[1], -lo[2]};
  for (std::size_t i = 0; i < p_.size(); ++i) {
    bx[i] = buildPosition(p_.px(i));
    by[i] = buildPosition(p_.py(i));
    bz[i] = buildPosition(p_.pz(i));
    const float b[3] = {bx[i], by[i], bz[i]};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], b[a]);
      hi[a] = std::max(hi[a], b[a]);
    }
  }
  comm_->minMax(lo, hi);
  std::uint64_t total = p_.size();
  comm_->sum(&total, 1);
  if (total == 0)
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = 0.0f;
  // A periodic axis: the grid spans the period, as one process lays it out. The slabs cut
  // another axis, so a seam's partners are the process's own grains or the ghosts of its
  // neighbour planes.
  const PositionFrame& frame = p_.frame();
  float period[3];
  spanPeriods(frame, lo, hi, period);
  for (int a = 0; a < 3; ++a) {
    layout_.lo[a] = lo[a];
    layout_.hi[a] = hi[a];
  }
  layout_.particles = total;
  globalGrains_ = total;
  const GridGeometry geom = GridGeometry::fit(lo, hi, total, cellSize_, dim, period);
  const int axis = geom.slabAxis();
  // Every process has the same grid, so every one throws here together.
  if (frame.periodic(axis))
    throw Error(fmt::format(
        "simulation.periodic_{0}: the grains span the most cells along {0}, the axis a split run cuts, and a "
        "periodic axis is not cut (its seam would join the first and last process): run on one process",
        "xyz"[axis]));
  auto planeOf = [&](std::size_t i) {
    const float b[3] = {bx[i], by[i], bz[i]};
    return geom.cell(b[axis], axis);
  };

  // Slabs of about equal counts. The last build's bounds stay (kept as coordinates: the grid
  // moves with the bed) while they leave the largest process no more than rebalance_above over
  // the mean; bounds that stay put move only the grains that crossed them. Every process takes
  // the same counts and grid, so every process makes the same choice.
  std::vector<std::uint64_t> perPlane(static_cast<std::size_t>(geom.dims[axis]), 0);
  for (std::size_t i = 0; i < p_.size(); ++i) ++perPlane[static_cast<std::size_t>(planeOf(i))];
  comm_->sum(perPlane.data(), perPlane.size());
  const auto imbalanceOf = [&](const std::vector<std::int32_t>& bounds) {
    std::uint64_t most = 0;
    for (int r = 0; r < ranks; ++r) {
      std::uint64_t held = 0;
      for (std::int32_t k = bounds[static_cast<std::size_t>(r)]; k < bounds[static_cast<std::size_t>(r) + 1]; ++k)
        held += perPlane[static_cast<std::size_t>(k)];
      most = std::max(most, held);
    }
    return total > 0 ? static_cast<double>(most) * ranks / static_cast<double>(total) : 1.0;
  };
  std::vector<std::int32_t> kept;
  if (slabCutAxis_ == axis && slabCuts_.size() + 1 == R) {
    kept.assign(R + 1, 0);
    kept[R] = geom.dims[axis];
    for (std::size_t r = 1; r < R; ++r) kept[r] = std::max(geom.nearestPlaneStart(slabCuts_[r - 1], axis), kept[r - 1]);
  }
  ++slabBuilds_;
  const double above = spec_.simulation.rebalanceAbove;
  if (!kept.empty() && above > 0.0 && imbalanceOf(kept) <= 1.0 + above) {
    planes_ = std::move(kept);
  } else {
    // Chosen again: these bounds' coordinates are what later builds keep (not the planes they
    // round to, which would follow the grid's origin cell by cell).
    planes_ = splitPlanes(perPlane, ranks);
    ++slabSplits_;
    slabCutAxis_ = axis;
    slabCuts_.resize(R - 1);
    for (std::size_t r = 1; r < R; ++r) slabCuts_[r - 1] = geom.planeStart(planes_[r], axis);
  }
  imbalance_ = imbalanceOf(planes_);

  // Grains to the process that owns their plane, with their history and exit flag.
  {
    std::vector<Bytes> out(R), in;
    std::vector<std::uint8_t> leave(p_.size(), 0);
    std::stable_sort(pairHist.begin(), pairHist.end(),
                     [](const IdSlip& a, const IdSlip& b) { return a.owner < b.owner; });
    std::stable_sort(wallHist.begin(), wallHist.end(),
                     [](const IdSlip& a, const IdSlip& b) { return a.owner < b.owner; });
    auto entriesOf = [](const std::vector<IdSlip>& h, std::uint32_t id) {
      auto first =
          std::lower_bound(h.begin(), h.end(), id, [](const IdSlip& e, std::uint32_t v) { return e.owner < v; });
      auto last = std::upper_bound(first, h.end(), id, [](std::uint32_t v, const IdSlip& e) { return v < e.owner; });
      return std::pair{first, last};
    };
    if (exited_.size() < p_.nextId()) exited_.resize(p_.nextId(), 0);
    std::vector<std::uint8_t> moved(p_.nextId(), 0);  // by id: history that left with its grain
    for (std::size_t i = 0; i < p_.size(); ++i) {
      const int to = ownerOf(planes_, planeOf(i));
      if (to == me) continue;
      leave[i] = 1;
      Bytes& b = out[static_cast<std::size_t>(to)];
      p_.pack(i, b);
      putBytes(b, exited_[p_.id[i]]);
      for (const std::vector<IdSlip>* h : {&pairHist, &wallHist}) {
        const auto [e0, e1] = entriesOf(*h, p_.id[i]);
        putBytes(b, static_cast<std::uint32_t>(e1 - e0));
        for (auto e = e0; e != e1; ++e) putBytes(b, *e);
      }
      moved[p_.id[i]] = 1;
    }
    std::erase_if(pairHist, [&](const IdSlip& e) { return moved[e.owner] != 0; });
    std::erase_if(wallHist, [&](const IdSlip& e) { return moved[e.owner] != 0; });
    p_.removeFlagged(leave);
    comm_->exchange(out, in, false);
    for (int r = 0; r < ranks; ++r) {
      const Bytes& b = in[static_cast<std::size_t>(r)];
      if (r == me) continue;
      std::size_t at = 0;
      while (at < b.size()) {
        const ParticleIndex i = p_.unpack(b, at);
        if (exited_.size() < p_.nextId()) exited_.resize(p_.nextId(), 0);
        exited_[p_.id[i]] = takeBytes<std::uint8_t>(b, at);
        for (std::vector<IdSlip>* h : {&pairHist, &wallHist}) {
          const auto k = takeBytes<std::uint32_t>(b, at);
          for (std::uint32_t e = 0; e < k; ++e) h->push_back(takeBytes<IdSlip>(b, at));
        }
      }
    }
  }
  const std::size_t own = p_.size();

  // Ghosts: every own grain in the plane below or above another process's slab goes there as
  // a copy.
  std::vector<std::int32_t> ghostFrom(own, -1);
  std::vector<std::vector<std::uint32_t>> sentIds(R);
  {
    std::vector<Bytes> out(R), in;
    for (std::size_t i = 0; i < own; ++i) {
      const double at[3] = {p_.px(i), p_.py(i), p_.pz(i)};
      const std::int32_t k = geom.cell(buildPosition(at[axis]), axis);
      for (int r = 0; r < ranks; ++r) {
        const std::int32_t a = planes_[static_cast<std::size_t>(r)], b = planes_[static_cast<std::size_t>(r) + 1];
        if (r == me || a == b || (k != a - 1 && k != b)) continue;
        p_.pack(i, out[static_cast<std::size_t>(r)]);
        sentIds[static_cast<std::size_t>(r)].push_back(p_.id[i]);
      }
    }
    comm_->exchange(out, in, false);
    for (int r = 0; r < ranks; ++r) {
      if (r == me) continue;
      const Bytes& b = in[static_cast<std::size_t>(r)];
      std::size_t at = 0;
      while (at < b.size()) {
        p_.unpack(b, at);
        ghostFrom.push_back(r);
      }
    }
  }
  p_.shrinkToFit();  // a build that hands many grains away (a batch's share to their slabs)

  // The sort and the list, on the shared layout over this slab and its ghost planes.
  layout_.first = planes_[static_cast<std::size_t>(me)] - 1;
  layout_.last = planes_[static_cast<std::size_t>(me) + 1] + 1;
  layout_.ownFirst = planes_[static_cast<std::size_t>(me)];
  layout_.ownLast = planes_[static_cast<std::size_t>(me) + 1];
  if (!layout_.widest) {
    const Comm* comm = comm_;
    layout_.widest = [comm](std::size_t span) {
      double v = static_cast<double>(span);  // exact: a span is below 2^53
      comm->max(&v, 1);
      return static_cast<std::size_t>(v);
    };
  }
  grid_.share(&layout_);
  std::vector<ParticleIndex> order;
  grid_.sortParticles(p_, cellSize_, dim, order);
  {
    std::vector<std::int32_t> from(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) from[k] = ghostFrom[order[k]];
    ghostFrom.swap(from);
  }
  // The own grains are one range: the ghosts' planes are below and above the slab's.
  const std::size_t n = p_.size();
  ownBegin_ = 0;
  while (ownBegin_ < n && ghostFrom[ownBegin_] >= 0) ++ownBegin_;
  ownEnd_ = ownBegin_;
  while (ownEnd_ < n && ghostFrom[ownEnd_] < 0) ++ownEnd_;
  DEM_ASSERT(ownEnd_ - ownBegin_ == own);
  markWallsBuilt();
  grid_.buildNeighbors(p_, cellSize_, skin_, dim, list_, ownBegin_, ownEnd_);
  p_.reframe(grid_.buildFrame());
  ++rebuilds_;

  // Wall candidates of the own grains, as World::rebuild finds them.
  double rounding2 = findWallCandidates(ownBegin_, ownEnd_);
  comm_->max(&rounding2, 1);
  moved_ = std::sqrt(rounding2) + periodSlack_;  // as World::rebuild

  // Storage index by id, for the history's partners and the ghost lists.
  std::vector<std::uint32_t> indexOf(p_.nextId(), std::numeric_limits<std::uint32_t>::max());
  for (std::size_t i = 0; i < n; ++i) indexOf[p_.id[i]] = static_cast<std::uint32_t>(i);
  if (history) {
    const std::size_t slots = list_.historySlots(), wslots = wallIndex_.size();
    list_.sx.assign(slots, 0.0f);
    list_.sy.assign(slots, 0.0f);
    list_.sz.assign(slots, 0.0f);
    wsx_.assign(wslots, 0.0f);
    wsy_.assign(wslots, 0.0f);
    wsz_.assign(wslots, 0.0f);
    std::stable_sort(pairHist.begin(), pairHist.end(),
                     [](const IdSlip& a, const IdSlip& b) { return a.owner < b.owner; });
    std::stable_sort(wallHist.begin(), wallHist.end(),
                     [](const IdSlip& a, const IdSlip& b) { return a.owner < b.owner; });
    list_.withOffsets([&](const auto* offsets) {
      for (const IdSlip& e : pairHist) {
        const std::uint32_t i = indexOf[e.owner], j = indexOf[e.partner];
        if (i == std::numeric_limits<std::uint32_t>::max() || j == std::numeric_limits<std::uint32_t>::max()) continue;
        const std::ptrdiff_t want = static_cast<std::ptrdiff_t>(j) - static_cast<std::ptrdiff_t>(i);
        for (std::size_t m = 0, d = list_.depth(i); m < d; ++m) {
          const std::size_t h = list_.historySlot(i, m);
          const std::ptrdiff_t off = offsets[h];
          if (off == want) {
            list_.sx[h] = e.sx;
            list_.sy[h] = e.sy;
            list_.sz[h] = e.sz;
            break;
          }
          if (off == 0 || off > want) break;
        }
      }
    });
    for (const IdSlip& e : wallHist) {
      const std::uint32_t i = indexOf[e.owner];
      if (i == std::numeric_limits<std::uint32_t>::max()) continue;
      const auto [s0, s1] = wallSlots(i);
      for (std::uint32_t s = s0; s < s1; ++s)
        if (wallIndex_[s] == e.partner) {
          wsx_[s] = e.sx;
          wsy_[s] = e.sy;
          wsz_[s] = e.sz;
          break;
        }
    }
  }

  // The ghost lists, ascending on both sides.
  ghostSend_.assign(R, {});
  ghostRecv_.assign(R, {});
  for (std::size_t r = 0; r < R; ++r) {
    for (const std::uint32_t id : sentIds[r]) ghostSend_[r].push_back(indexOf[id]);
    std::sort(ghostSend_[r].begin(), ghostSend_[r].end());
  }
  for (std::size_t i = 0; i < n; ++i)
    if (ghostFrom[i] >= 0) ghostRecv_[static_cast<std::size_t>(ghostFrom[i])].push_back(static_cast<std::uint32_t>(i));
  sizeGhostBuffers();
  builtCount_ = n;
  watchOutlet();
  needRebuild_ = false;
  DEM_VALIDATE(layoutSound());
}

void World::refuseSplitPeriodic() const {
  if (!distributed()) return;
  const int axes = spec_.simulation.dimension == Dimension::Three ? 3 : 2;
  std::string periodic;
  for (int a = 0; a < axes; ++a) {
    if (!spec_.simulation.periodic[a].on) return;  // the slabs can cut a free axis
    periodic += fmt::format("{}{}", periodic.empty() ? "" : ", ", "xyz"[a]);
  }
  throw Error(fmt::format(
      "simulation.periodic_{}: every axis is periodic ({}), and a split run cuts a free one: run on one process "
      "(without mpirun, or -np 1)",
      "xyz"[axes - 1], periodic));
}

void World::distribute(const Comm* comm) {
  comm_ = comm;
  if (!distributed()) return;
  refuseSplitPeriodic();
  const std::size_t R = static_cast<std::size_t>(comm_->size()), me = static_cast<std::size_t>(comm_->rank());
  const std::size_t n = p_.size();
  const bool history = keepsHistory(effects_);
  auto firstOf = [&](std::size_t r) { return r * n / R; };
  auto rankOf = [&](std::size_t g) {
    std::size_t r = std::min(R - 1, g * R / std::max<std::size_t>(n, 1));
    while (r > 0 && g < firstOf(r)) --r;
    while (r + 1 < R && g >= firstOf(r + 1)) ++r;
    return r;
  };
  const std::size_t g0 = firstOf(me), g1 = firstOf(me + 1);
  // What stays here: the own range and every partner its rows name.
  std::vector<std::uint8_t> keep(n, 0);
  for (std::size_t i = g0; i < g1; ++i) {
    keep[i] = 1;
    for (std::size_t k = 0, d = list_.neighbors(i); k < d; ++k) keep[list_.neighbor(i, k)] = 1;
  }
  // Ghost lists: to rank r, the own grains its rows name; from rank s, the ghosts it owns.
  ghostSend_.assign(R, {});
  ghostRecv_.assign(R, {});
  std::vector<std::uint32_t> local(n, 0);
  {
    std::uint32_t next = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (keep[i]) local[i] = next++;
  }
  for (std::size_t r = 0; r < R; ++r) {
    if (r == me) continue;
    std::vector<std::uint8_t> named(g1 - g0, 0);
    for (std::size_t i = firstOf(r); i < firstOf(r + 1); ++i)
      for (std::size_t k = 0, d = list_.neighbors(i); k < d; ++k) {
        const std::size_t j = list_.neighbor(i, k);
        if (j >= g0 && j < g1) named[j - g0] = 1;
      }
    for (std::size_t j = g0; j < g1; ++j)
      if (named[j - g0]) ghostSend_[r].push_back(local[j]);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i] && (i < g0 || i >= g1)) ghostRecv_[rankOf(i)].push_back(local[i]);

  // The own rows in this process's storage (the same partners in the same order).
  NeighborList L;
  L.narrowOffsets = list_.narrowOffsets;
  std::size_t kept = 0;
  for (std::uint8_t k : keep) kept += k;
  std::vector<std::size_t> globalOf(kept);
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) globalOf[local[i]] = i;
  L.layOut(
      kept, history,
      [&](std::size_t li) {
        const std::size_t g = globalOf[li];
        return g >= g0 && g < g1 ? list_.neighbors(g) : std::size_t{0};
      },
      [&](std::size_t li, std::size_t k, float* slip) {
        const std::size_t g = globalOf[li];
        if (history) {
          const std::size_t hg = list_.historySlot(g, k);
          slip[0] = list_.sx[hg];
          slip[1] = list_.sy[hg];
          slip[2] = list_.sz[hg];
        }
        return static_cast<std::int64_t>(local[list_.neighbor(g, k)]) - static_cast<std::int64_t>(li);
      });
  // Wall candidates of the own grains.
  std::vector<std::uint32_t> wallGrain, wallStart(1, 0);
  std::vector<std::uint16_t> wallIndex;
  Column<float> wsx, wsy, wsz;
  for (std::size_t g = g0; g < g1; ++g) {
    const auto [s0, s1] = wallSlots(g);
    if (s0 == s1) continue;
    wallGrain.push_back(local[g]);
    for (std::uint32_t sl = s0; sl < s1; ++sl) {
      wallIndex.push_back(wallIndex_[sl]);
      if (history) {
        wsx.push_back(wsx_[sl]);
        wsy.push_back(wsy_[sl]);
        wsz.push_back(wsz_[sl]);
      }
    }
    wallStart.push_back(static_cast<std::uint32_t>(wallIndex.size()));
  }
  std::vector<std::uint8_t> drop(n);
  for (std::size_t i = 0; i < n; ++i) drop[i] = keep[i] ? 0 : 1;
  p_.removeFlagged(drop);
  list_ = std::move(L);
  wallGrain_ = std::move(wallGrain);
  wallStart_ = std::move(wallStart);
  wallIndex_ = std::move(wallIndex);
  wsx_ = std::move(wsx);
  wsy_ = std::move(wsy);
  wsz_ = std::move(wsz);
  checkRestoredLayout("the restored world's share");
  ownBegin_ = g0 < n ? local[g0] : 0;
  ownEnd_ = ownBegin_ + (g1 - g0);
  // The own rows were checked against every index above; rows of ghosts are empty.
  builtCount_ = p_.size();
  globalGrains_ = n;
  imbalance_ = 1.0;
  // Every process read every exit: rank 0 keeps them. The last pass's totals are one
  // process's (the next pass makes them this process's own).
  if (me != 0) {
    exits_.clear();
    lastMaxOverlap_ = 0.0;
    lastContacts_ = lastWallContacts_ = 0;
    for (ExactSum& w : lastWallSum_) w = {};
    wallPowerSum_ = placedElastic_ = removed_ = inserted_ = {};  // rank 0 carries the restored sums
  } else {
    for (int a = 0; a < 3; ++a) {
      lastWallSum_[a] = {};
      lastWallSum_[a].add(lastWallForce_[a]);
    }
  }
  lastPairSlots_ = 2 * (lastContacts_ - lastWallContacts_);
  sizeGhostBuffers();
  watchOutlet();
  shareHooks();
}

std::optional<World> World::gathered() const {
  DEM_ASSERT(distributed());
  const bool history = keepsHistory(effects_);
  // This process's part: the own grains in storage order with their rows (partner ids, slip)
  // and wall candidates, its exits and its last pass's totals.
  Bytes mine;
  putBytes(mine, passTotals());
  for (const ExitRecord& e : exits_) putBytes(mine, e);
  putBytes(mine, static_cast<std::uint64_t>(ownEnd_ - ownBegin_));
  for (std::size_t i = ownBegin_; i < ownEnd_; ++i) {
    p_.pack(i, mine);
    const auto k = static_cast<std::uint32_t>(list_.neighbors(i));
    putBytes(mine, k);
    for (std::uint32_t m = 0; m < k; ++m) {
      putBytes(mine, p_.id[list_.neighbor(i, m)]);
      if (history) {
        const std::size_t h = list_.historySlot(i, m);
        putBytes(mine, list_.sx[h]);
        putBytes(mine, list_.sy[h]);
        putBytes(mine, list_.sz[h]);
      }
    }
    const auto [s0, s1] = wallSlots(i);
    putBytes(mine, s1 - s0);
    for (std::uint32_t sl = s0; sl < s1; ++sl) {
      putBytes(mine, wallIndex_[sl]);
      if (history) {
        putBytes(mine, wsx_[sl]);
        putBytes(mine, wsy_[sl]);
        putBytes(mine, wsz_[sl]);
      }
    }
  }
  std::vector<std::uint8_t> exited(p_.nextId(), 0);
  std::copy_n(exited_.begin(), std::min(exited_.size(), exited.size()), exited.begin());
  comm_->anyOf(exited.data(), exited.size());
  const Bytes all = comm_->gather(mine);
  if (comm_->rank() != 0) return std::nullopt;

  // One process's World with the same state: the slabs come in key order by rank, so the own
  // grains in rank order are one process's storage order.
  std::optional<World> g;
  g.emplace(World(spec_, RestoreTag{}));
  World& w = *g;
  w.time_ = time_;
  w.steps_ = steps_;
  w.rebuilds_ = rebuilds_;
  w.release_.released() = release_.released();
  w.emitters_.done() = emitters_.done();
  w.walls_ = walls_;
  w.refreshWallKernels();
  w.wallDisp0_ = wallDisp0_;
  w.wallAngle0_ = wallAngle0_;
  w.moved_ = moved_;
  w.exited_ = exited;
  w.p_.setNextId(p_.nextId());
  w.p_.restoreFrame(p_.frame());
  w.threads_ = threads_;
  w.kernel_ = kernel_;
  struct Row {
    std::vector<std::uint32_t> partners;
    std::vector<float> slip;  // 3 a partner (friction)
  };
  std::vector<Row> rows;
  std::vector<Row> walls;  // partners: wall indices
  std::vector<std::vector<ExitRecord>> exits;
  PassTotals total;
  std::size_t at = 0;
  for (int r = 0; r < comm_->size(); ++r) {
    const auto part = takeBytes<PassTotals>(all, at);
    total.add(part);
    exits.emplace_back(part.exits);
    for (ExitRecord& e : exits.back()) e = takeBytes<ExitRecord>(all, at);
    const auto grains = takeBytes<std::uint64_t>(all, at);
    for (std::uint64_t q = 0; q < grains; ++q) {
      w.p_.unpack(all, at);
      Row& row = rows.emplace_back();
      row.partners.resize(takeBytes<std::uint32_t>(all, at));
      for (std::uint32_t& j : row.partners) {
        j = takeBytes<std::uint32_t>(all, at);
        if (history)
          for (int a = 0; a < 3; ++a) row.slip.push_back(takeBytes<float>(all, at));
      }
      Row& wr = walls.emplace_back();
      wr.partners.resize(takeBytes<std::uint32_t>(all, at));
      for (std::uint32_t& k : wr.partners) {
        k = takeBytes<std::uint16_t>(all, at);
        if (history)
          for (int a = 0; a < 3; ++a) wr.slip.push_back(takeBytes<float>(all, at));
      }
    }
  }
  w.lastMaxOverlap_ = total.maxOverlap;
  w.lastPairSlots_ = total.pairSlots;
  w.lastWallContacts_ = total.wallContacts;
  w.lastContacts_ = w.lastPairSlots_ / 2 + w.lastWallContacts_;
  w.wallPowerSum_ = total.wallPowerSum;
  w.placedElastic_ = total.placedElastic;
  w.removed_ = total.removed;
  w.inserted_ = total.inserted;  // each process placed its share
  for (int a = 0; a < 3; ++a) {
    w.lastWallSum_[a] = total.wallForce[a];
    w.lastWallForce_[a] = total.wallForce[a].value();
  }
  // The exits step by step as one process records them: a step's in storage order, which
  // is rank order.
  std::vector<std::size_t> next(exits.size(), 0);
  for (;;) {
    double t = std::numeric_limits<double>::infinity();
    for (std::size_t r = 0; r < exits.size(); ++r)
      if (next[r] < exits[r].size()) t = std::min(t, exits[r][next[r]].time);
    if (!std::isfinite(t)) break;
    for (std::size_t r = 0; r < exits.size(); ++r)
      while (next[r] < exits[r].size() && exits[r][next[r]].time == t) w.exits_.push_back(exits[r][next[r]++]);
  }

  // The neighbour list in one process's slot-major layout, offsets from the partners' ids.
  const std::size_t n = w.p_.size();
  std::vector<std::uint32_t> indexOf(p_.nextId(), 0);
  for (std::size_t i = 0; i < n; ++i) indexOf[w.p_.id[i]] = static_cast<std::uint32_t>(i);
  NeighborList& L = w.list_;
  L.narrowOffsets = list_.narrowOffsets;
  L.layOut(
      n, history, [&](std::size_t i) { return rows[i].partners.size(); },
      [&](std::size_t i, std::size_t m, float* slip) {
        if (history)
          for (int a = 0; a < 3; ++a) slip[a] = rows[i].slip[3 * m + static_cast<std::size_t>(a)];
        return static_cast<std::int64_t>(indexOf[rows[i].partners[m]]) - static_cast<std::int64_t>(i);
      });
  w.wallGrain_.clear();
  w.wallStart_.assign(1, 0);
  w.wallIndex_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (walls[i].partners.empty()) continue;
    w.wallGrain_.push_back(static_cast<std::uint32_t>(i));
    for (std::size_t m = 0; m < walls[i].partners.size(); ++m) {
      w.wallIndex_.push_back(static_cast<std::uint16_t>(walls[i].partners[m]));
      if (history) {
        w.wsx_.push_back(walls[i].slip[3 * m]);
        w.wsy_.push_back(walls[i].slip[3 * m + 1]);
        w.wsz_.push_back(walls[i].slip[3 * m + 2]);
      }
    }
    w.wallStart_.push_back(static_cast<std::uint32_t>(w.wallIndex_.size()));
  }
  w.checkRestoredLayout("the gathered world");
  w.watchOutlet();
  w.needRebuild_ = false;
  return g;
}

void World::sizeGhostBuffers() {
  // What refreshGhosts sends of a ghost: its record, position residual and spin.
  const std::size_t bytes = sizeof(PairRecord) + 3 * sizeof(std::int32_t) + (p_.hasRotation() ? sizeof(SpinRecord) : 0);
  const std::size_t R = ghostSend_.size();
  ghostOut_.assign(R, {});
  ghostIn_.assign(R, {});
  for (std::size_t r = 0; r < R; ++r) {
    ghostOut_[r].resize(ghostSend_[r].size() * bytes);
    ghostIn_[r].resize(ghostRecv_[r].size() * bytes);
  }
}

void World::refreshGhosts() {
  const std::size_t R = ghostSend_.size();
  const bool spin = p_.hasRotation();
  auto put = [](std::byte*& at, const auto& v) {
    std::memcpy(at, &v, sizeof(v));
    at += sizeof(v);
  };
  auto take = [](const std::byte*& at, auto& v) {
    std::memcpy(&v, at, sizeof(v));
    at += sizeof(v);
  };
  for (std::size_t r = 0; r < R; ++r) {
    std::byte* at = ghostOut_[r].data();
    for (const std::uint32_t i : ghostSend_[r]) {
      put(at, p_.rec[i]);
      put(at, p_.rx[i]);
      put(at, p_.ry[i]);
      put(at, p_.rz[i]);
      if (spin) put(at, p_.spin[i]);
    }
  }
  comm_->exchange(ghostOut_, ghostIn_, true);
  for (std::size_t r = 0; r < R; ++r) {
    const std::byte* at = ghostIn_[r].data();
    for (const std::uint32_t i : ghostRecv_[r]) {
      take(at, p_.rec[i]);
      take(at, p_.rx[i]);
      take(at, p_.ry[i]);
      take(at, p_.rz[i]);
      if (spin) take(at, p_.spin[i]);
    }
  }
}

}  // namespace dem
