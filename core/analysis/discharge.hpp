#pragma once
/// The dryer study's discharge measures, computed from the outlet's exit records and the state
/// at the end of a run: flow rate, residence-time distribution per batch, first-in-first-out
/// indices, and stalls of the discharge (a jam). Nothing is sampled during the run: the
/// outlet records each exit to the step (World::exits), so these cost nothing until asked for.
#include <cstddef>
#include <string>
#include <vector>

#include "core/analysis/observables.hpp"
#include "core/world.hpp"

namespace dem {

/// How well the exit order follows the fill order, over the pairs of exits from different
/// batches (fill times): a pair is in order when the earlier-filled grain left first, out of
/// order when it left later, tied when both left in the same step.
struct FifoIndex {
  /// Goodman and Kruskal's gamma, (in order - out of order) / (in order + out of order): 1 for
  /// strict first-in-first-out, about 0 for a random order, -1 for last-in-first-out; NaN with
  /// fewer than two batches among the exits.
  double gamma = kNaN;
  /// The fraction of all cross-batch pairs that are out of order (0 strict FIFO, 0.5 random).
  double outOfOrder = kNaN;
  /// Spearman's rank correlation of fill and exit times (ties get their mean rank). With ties
  /// in fill time it stays below 1 even for strict FIFO (about 0.98 for 5 equal batches), so
  /// gamma is the index; this is kept for comparison with studies that quote it.
  double rankCorrelation = kNaN;
  std::size_t grains = 0;  ///< exits counted (known fill time)
};

/// The FIFO indices of (fill, exit) time pairs.
FifoIndex fifoIndex(const std::vector<double>& fill, const std::vector<double>& exit);

/// The steady discharge rate: exits between the 10th and the 90th percentile exit time over
/// that span, grains/s (NaN with fewer than 10 exits or a zero span).
double steadyFlowRate(std::vector<double> exitTimes);

/// A stretch of the discharge with no exit for at least the jam window while grains stayed
/// above the outlet.
struct Stall {
  double start = 0.0;  ///< s, the last exit before it (or the start of the watch)
  double end = kNaN;   ///< s, the exit that ended it; NaN: still stalled at the end of the run
};

/// Residence-time histogram bins shared by all batches.
struct ResidenceHistogram {
  double binWidth = 0.0;                         ///< s
  std::vector<int> tags;                         ///< batches, ascending
  std::vector<std::vector<std::size_t>> counts;  ///< [batch][bin]: grains of the batch in [k w, (k+1) w)
};

/// Everything the discharge measures report.
struct DischargeMeasures {
  std::size_t placed = 0;      ///< grains placed so far (ids handed out)
  std::size_t exited = 0;      ///< grains that crossed the outlet plane
  std::size_t above = 0;       ///< grains above the outlet plane at the end
  double flowRate = kNaN;      ///< grains/s (steadyFlowRate)
  double massFlowRate = kNaN;  ///< kg/s: the flow rate times the exits' mean mass
  Residence residence;         ///< per batch and pooled (observables.hpp)
  ResidenceHistogram histogram;
  FifoIndex fifo;
  double watchStart = kNaN;  ///< s: stalls count from here (the release, else the last batch)
  double jamWindow = 0.0;    ///< s
  std::vector<Stall> stalls;
  /// The discharge is stalled at the end with at least blockedGrains held above the outlet.
  bool blocked = false;
  std::size_t blockedGrains = 0;  ///< the threshold: max(10, 5 % of the grains placed)
  /// Where the lowest held grain sits (blocked only): centre and the nearest wall's name.
  double heldX = kNaN, heldY = kNaN;
  std::string heldWall;
};

/// The discharge measures of w's run so far, with stalls of at least jamWindow seconds.
DischargeMeasures measureDischarge(const World& w, double jamWindow);

}  // namespace dem
