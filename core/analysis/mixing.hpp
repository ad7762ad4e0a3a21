#pragma once
/// Lateral mixing (the paper's Fig. 4 as a number): each grain is labelled by the half of the
/// bed it was in at the release (x left or right of the scene's centre, as the renderer's
/// halves colouring does), and Lacey's index measures how far the labels have mixed over a grid
/// of square cells, against time and height.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/analysis/observables.hpp"
#include "core/scenario/probe.hpp"

namespace dem {

/// The cells Lacey's index is taken over: 2 k columns of width `cell` placed symmetrically
/// about `centre` (so the halves' boundary is a cell boundary), rows of the same height from
/// `bottom` up.
struct MixingGrid {
  double centre = 0.0;  ///< m, x of the halves' boundary
  double cell = 0.0;    ///< m, cell width and height
  int halfColumns = 1;  ///< k: columns on each side of the centre
  double bottom = 0.0;  ///< m, y of the first row's lower edge
};

/// Lacey's index of a set of cells: (s0^2 - s^2) / (s0^2 - sr^2), with p the pooled fraction of
/// label 1, s0^2 = p (1 - p) (fully segregated), sr^2 = s0^2 / n (random, n the mean grains
/// per cell) and s^2 the grain-weighted variance of the cells' fractions. 0 for a bed whose
/// cells each hold one label, about 1 for a random one. Cells with fewer than `minGrains` are
/// left out; NaN when p is 0 or 1 or fewer than two cells count.
struct LaceyResult {
  double index = kNaN;
  std::size_t grains = 0;  ///< grains in the cells counted
  std::size_t cells = 0;   ///< cells counted
};
LaceyResult laceyIndex(const std::vector<std::size_t>& ones, const std::vector<std::size_t>& totals, std::size_t minGrains);

/// Per-cell counts of the grains at (x, y) with label 0 or 1 (255: unlabelled, skipped) on
/// `grid`, row by row (row * columns + column); rows reach the highest grain. Grains beyond
/// the outermost columns go to the outermost ones.
struct CellCounts {
  int columns = 0, rows = 0;
  std::vector<std::size_t> ones, totals;  ///< row * columns + column
};
CellCounts countCells(const MixingGrid& grid, const std::vector<double>& x, const std::vector<double>& y,
                      const std::vector<std::uint8_t>& label);

/// One sample of the mixing probe: Lacey over the whole bed and per row of cells.
struct MixingSample {
  double time = 0.0;                 ///< s
  LaceyResult all;
  std::vector<LaceyResult> rows;     ///< per row of cells, bottom first
};

/// Samples Lacey's index every `every` seconds from the release on (the release time from the
/// world; a scene without release fixes the halves at t = 0). The labels are fixed at the
/// first sample at or after the release; grains placed later are left out. Grains below the
/// outlet plane are left out (they have left the dryer).
class MixingProbe : public Probe {
 public:
  /// cell: m, 0 means 4 of the scene's largest grain diameters. Throws dem::Error for every <= 0.
  MixingProbe(const World& w, double every, double cell);
  void afterStep(const World& w, StepStatus status) override;
  /// Takes a last sample at the world's current time unless one was just taken.
  void finish(const World& w);
  const MixingGrid& grid() const { return grid_; }
  const std::vector<MixingSample>& samples() const { return samples_; }
  /// Whether the labels were fixed (false: the release was not reached).
  bool labelled() const { return !label_.empty(); }

 private:
  void sample(const World& w);
  MixingGrid grid_;
  double every_, start_, next_;
  double outletY_;
  std::vector<std::uint8_t> label_;  // by id: 0 left, 1 right, 255 none
  // The grains a sample counts, kept between samples (no allocation once grown).
  std::vector<double> x_, y_;
  std::vector<std::uint8_t> sampleLabel_;
  std::vector<MixingSample> samples_;
};

}  // namespace dem
