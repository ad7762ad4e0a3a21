#pragma once
/// The fill, part of the scenario around the simulation: each emitter's batches, placed when
/// due on their lattice sites, clear of the active walls and of the grains already there. The
/// simulation only sees grains appear (World::step calls emitDue before the drift).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/geometry/wall_kernel.hpp"
#include "core/scenes/scene.hpp"
#include "core/state/particles.hpp"

namespace dem {

/// Every emitter of a scene and how many of its batches are in.
class Emitters {
 public:
  Emitters() = default;
  /// density: kg/m^3 of the grains; planar: 2D disks (sites at z = 0, hexagonal fcc layers);
  /// seed: the scene's simulation.seed, which every random draw hashes with batch and site.
  Emitters(std::vector<EmitterSpec> specs, double density, bool planar, std::uint64_t seed = 0);
  /// Places every batch due by time t (start + batch * interval <= t) into p; true when any
  /// came in. maxRadius: the largest radius of any grain (the occupancy hash's cell), m.
  bool emitDue(double t, Particles& p, const std::vector<WallKernel>& walls, double maxRadius);
  /// Grains all batches will place, counting sites free of walls (an upper bound: later
  /// batches also skip sites still occupied by earlier grains).
  std::size_t planned(const std::vector<WallKernel>& walls) const;
  /// Lattice sites of one batch of e before walls and per_batch are applied, counted without
  /// visiting them (a double: a region may hold more than any integer type's sites).
  static double latticeSites(const EmitterSpec& e, bool planar);
  /// The most grains e can place in all its batches (per_batch applied, walls not).
  static double grainBound(const EmitterSpec& e, bool planar);
  /// Fill batches in all: the largest first_tag + batches (for colour legends).
  int batchCount() const;
  /// Where the grains are split over processes: the sites of a batch that grains here occupy
  /// (1 per site clear of walls, in visiting order) made those of every process, in place. A
  /// collective: every process visits the same batch and keeps its share of it (shareOf);
  /// the next build moves each grain to the process that owns its plane. Empty: one process,
  /// which sees every grain.
  std::function<void(std::vector<std::uint8_t>& taken)> shareOccupancy;
  /// With shareOccupancy: of a batch that places `placed` grains, the range [first, last) of
  /// them (in placing order) kept here; the others are skipped (Particles::skip).
  std::function<std::pair<std::size_t, std::size_t>(std::size_t placed)> shareOf;
  /// Batches placed so far, per emitter (checkpoints write and restore it).
  std::vector<int>& done() { return done_; }
  const std::vector<int>& done() const { return done_; }

 private:
  /// An emitter's lattice: in-layer pitch, layer spacing and odd layers' shift (m), and the
  /// site counts per axis (what forEachSite visits and latticeSites counts).
  struct Lattice {
    double pitch = 0.0, rise = 0.0, shift = 0.0;
    double nx = 0.0, ny = 0.0, nz = 0.0;
  };
  static Lattice latticeOf(const EmitterSpec& e, bool planar);
  /// How one emitter turns a uniform u in [0, 1) into a radius (EmitterSpec::Sizes), set up
  /// once: the range, UniformVolume's power law, Discrete's cumulated number fractions.
  struct SizeDraw {
    SizeDraw(const EmitterSpec& e, bool planar);
    double radius(double u) const;  ///< m, in [lo, hi]
    EmitterSpec::Sizes sizes;
    double lo = 0.0, hi = 0.0;                 // m, smallest and largest radius
    double xLo = 0.0, xHi = 0.0, power = 0.0;  // UniformVolume: r = (xLo + u (xHi - xLo))^power
    std::vector<double> radii, cumulative;     // Discrete: sizes and cumulated number fractions
  };
  /// Calls visit(site, radius) for the lattice sites of emitter k's batch clear of walls, in
  /// order, until it returns false; radius is the site's draw in double (site.radius: fp32).
  template <class F>
  void forEachSite(std::size_t k, int batch, const std::vector<WallKernel>& walls, F&& visit) const;
  /// The sites of a batch clear of walls, at most per_batch of them.
  std::size_t sitesPerBatch(std::size_t k, int batch, const std::vector<WallKernel>& walls) const;
  void emitBatch(std::size_t k, int batch, Particles& p, const std::vector<WallKernel>& walls, double maxRadius);

  std::vector<EmitterSpec> specs_;
  std::vector<SizeDraw> draws_;  // per emitter
  double density_ = 1000.0;      // kg/m^3
  bool planar_ = false;
  std::uint64_t seed_ = 0;  // the scene's seed, scrambled (0 stays 0)
  std::vector<int> done_;   // per emitter
};

}  // namespace dem
