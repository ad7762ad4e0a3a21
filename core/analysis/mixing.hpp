#pragma once
/// Lateral mixing (the paper's Fig. 4 as a number): each grain is labelled by the half of the
/// bed it was in at the release (x left or right of the scene's centre, as the renderer's
/// halves colouring does), and Lacey's index measures how far the labels have mixed over a grid
/// of square cells, against time and height. With output.mixing_by = "size" the label is the
/// grain's size instead (small or large), so the index measures size segregation.
#include <cstddef>
#include <cstdint>
#include <string>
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
LaceyResult laceyIndex(const std::vector<std::size_t>& ones, const std::vector<std::size_t>& totals,
                       std::size_t minGrains);

/// Per-cell counts of the grains at (x, y) with label 0 or 1 (255: unlabelled, skipped) on
/// `grid`, row by row (row * columns + column); rows reach the highest grain. Grains beyond
/// the outermost columns go to the outermost ones.
struct CellCounts {
  int columns = 0, rows = 0;
  std::vector<std::size_t> ones, totals;  ///< row * columns + column
};
CellCounts countCells(const MixingGrid& grid, const std::vector<double>& x, const std::vector<double>& y,
                      const std::vector<std::uint8_t>& label);

/// Radial segregation of two labels: the mean distance in (x, y) of the label-1 grains from
/// the centroid of all labelled ones (0 or 1; 255 skipped), over that of the label-0 grains.
/// About 1 for a random mix; above 1 where label 1 rings label 0, as the large grains of a
/// turning drum ring a core of small ones. NaN where a label has no grain.
double radialSpreadRatio(const std::vector<double>& x, const std::vector<double>& y,
                         const std::vector<std::uint8_t>& label);

/// One sample of the mixing probe: Lacey over the whole bed and per row of cells.
struct MixingSample {
  double time = 0.0;  ///< s
  LaceyResult all;
  double spreadRatio = kNaN;      ///< radialSpreadRatio of large over small (labels by size only)
  std::vector<LaceyResult> rows;  ///< per row of cells, bottom first
};

/// Samples Lacey's index every `every` seconds from the release on (the release time from the
/// world; a scene without release fixes the halves at t = 0). Halves: the labels are fixed at
/// the first sample at or after the release; grains placed later are left out. Size: label 1
/// is a radius above the midpoint of the scene's smallest and largest, every grain present
/// counts. Grains below the outlet plane are left out (they have left the dryer).
class MixingProbe : public SampledProbe {
 public:
  /// cell: m, 0 means 4 of the scene's largest grain diameters. Throws dem::Error for every <= 0,
  /// and for labels by size in a scene of one size.
  MixingProbe(const World& w, double every, double cell, OutputSpec::MixingLabel by = OutputSpec::MixingLabel::Halves);
  /// Takes a last sample at the world's current time unless one was just taken.
  void finish(const World& w);
  const MixingGrid& grid() const { return grid_; }
  const std::vector<MixingSample>& samples() const { return samples_; }
  /// Whether the labels were fixed (false: the release was not reached; always true by size).
  bool labelled() const { return by_ == OutputSpec::MixingLabel::Size || !label_.empty(); }
  OutputSpec::MixingLabel labelledBy() const { return by_; }
  /// Checkpoints keep the schedule, the halves' labels and the samples so far: a restart
  /// continues mixing.csv where the run stopped (Probe::stateName).
  std::string stateName() const override { return "mixing"; }
  std::vector<std::byte> saveState() const override;
  void restoreState(const std::vector<std::byte>& bytes) override;

 private:
  void sample(const World& w) override;
  MixingGrid grid_;
  double outletY_;
  OutputSpec::MixingLabel by_;
  float largeAbove_ = 0.0f;          // m, by size: label 1 above this radius
  std::vector<std::uint8_t> label_;  // halves, by id: 0 left, 1 right, 255 none
  // The grains a sample counts, kept between samples (no allocation once grown).
  std::vector<double> x_, y_;
  std::vector<std::uint8_t> sampleLabel_;
  std::vector<MixingSample> samples_;
};

}  // namespace dem
