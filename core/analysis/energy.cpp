#include "core/analysis/energy.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace dem {

std::optional<std::string> EnergyWatch::observe(double time, const EnergyBudget& b) {
  const double d = b.dissipated();
  if (!std::isfinite(d)) return std::nullopt;  // the run's own check stops it and names the grain
  highest_ = started_ ? std::max(highest_, d) : d;
  started_ = true;
  lively_ = std::max(lively_, b.kinetic + b.elastic);
  const double moved = lively_ + std::abs(b.wallWork) + std::max(0.0, highest_);
  const double fall = highest_ - d;
  if (fall > created_) {
    created_ = fall;
    share_ = moved > 0.0 ? fall / moved : 0.0;
  }
  if (warned_ || !(moved > 0.0) || fall <= kTolerance * moved) return std::nullopt;
  warned_ = true;
  return fmt::format(
      "energy balance: {:.3g} J created by t = {:.6g} s, {:.2g} % of the {:.3g} J that moved "
      "(tolerance {:g} %): the step integrates the contacts too coarsely; reduce simulation.dt",
      fall, time, 100.0 * fall / moved, moved, 100.0 * kTolerance);
}

}  // namespace dem
