#pragma once
/// `dem run --realtime`: paces simulated time to the wall clock, and the real-time figures a
/// run reports. Header only, with the clock injected, so tests drive it with a fake clock.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>

#include <fmt/format.h>

namespace dem::app {

/// Holds a run back to the wall clock: simulated seconds since the start never get ahead of
/// wall seconds since the start. It never skips or repeats simulated time; when the run is
/// behind it only reports by how much. Checks come every `checkEvery` simulated seconds (a
/// step that crosses a mark checks), so the sleeps are short and even: a frame interval or
/// ~10 ms, never one sleep per step.
class RealTimePacer {
 public:
  using Clock = std::function<double()>;  // s, monotonic

  /// Starts at simulated time `simStart` (a restart's time) and the clock's present reading.
  RealTimePacer(double simStart, double checkEvery, Clock clock)
      : clock_(std::move(clock)),
        simStart_(simStart),
        wallStart_(clock_()),
        every_(std::max(checkEvery, 0.0)),
        next_(simStart + every_) {}

  /// Seconds to sleep before going on at simulated time `simTime`: how far it is ahead of the
  /// wall clock at a check, 0 between checks or when behind.
  double sleepFor(double simTime) {
    if (simTime < next_) return 0.0;
    // The next mark after simTime (a step longer than the interval checks once); with no
    // interval every call checks.
    if (every_ > 0.0) next_ = simStart_ + every_ * (std::floor((simTime - simStart_) / every_) + 1.0);
    return ahead(simTime);
  }

  /// Seconds `simTime` is ahead of the wall clock now (0 when behind): what a run that reached
  /// its end sleeps, so that it never ends ahead of the clock.
  double ahead(double simTime) const { return std::max(0.0, -lag(simTime)); }

  /// Wall seconds the run is behind the clock at `simTime` (negative: ahead).
  double lag(double simTime) const { return (clock_() - wallStart_) - (simTime - simStart_); }

  /// Simulated seconds since the start.
  double simulated(double simTime) const { return simTime - simStart_; }
  /// Wall seconds since the start.
  double wall() const { return clock_() - wallStart_; }

 private:
  Clock clock_;
  double simStart_, wallStart_, every_, next_;
};

/// Simulated seconds per wall second; 0 when no wall time has passed.
inline double realTimeFactor(double simulated, double wall) { return wall > 0.0 ? simulated / wall : 0.0; }

/// Lags below this (s) are reported as keeping pace: less than two frames of a 30 fps video.
inline constexpr double kPaceTolerance = 0.05;

/// Whether a run was paced to the wall clock (--realtime).
enum class Pacing { Free, RealTime };

/// The end-of-run line of `simulated` seconds run in `wall` seconds (pictures and encoding
/// included). Free: "real time: factor 3.21 (0.5 s simulated in 0.156 s of wall time, ...)";
/// paced: "real time: behind by 1.4 s at the end (factor 0.72)" or "real time: kept pace
/// (factor 1.00)".
inline std::string realTimeReport(double simulated, double wall, Pacing pacing) {
  const double factor = realTimeFactor(simulated, wall), behind = wall - simulated;
  if (pacing == Pacing::Free)
    return fmt::format(
        "real time: factor {:.3g} ({:.4g} s simulated in {:.4g} s of wall time, pictures and encoding included)",
        factor, simulated, wall);
  if (behind >= kPaceTolerance)
    return fmt::format("real time: behind by {:.1f} s at the end (factor {:.2f})", behind, factor);
  return fmt::format("real time: kept pace (factor {:.2f})", factor);
}

}  // namespace dem::app
