#pragma once
/// Positions as 64-bit fixed point: a whole number of quanta q (int32, what the force kernels
/// read from the packed records, where it lives) and a residual r (int32, in 2^-32 quanta, a
/// column of its own), in a frame whose quantum is a power of two.
///
/// Why: the records need the int32 q anyway (an exact neighbour difference, one rounding to
/// fp32), so a double position beside them held the same coordinate twice. q + r 2^-32 quanta
/// resolves ~2e-19 m in a 1 m tower, finer than a double's ~1e-16 m there: nothing a double
/// position kept is lost, and the state is 12 bytes a grain smaller.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace dem {

/// t truncated to int32 after clamping to its range (NaN gives the lower end): with the clamp
/// GCC vectorises the conversion, which it does not where an out-of-range value could trap.
inline std::int32_t clampedInt(double t) {
  t = t > -2147483648.0 ? t : -2147483648.0;
  t = t < 2147483647.0 ? t : 2147483647.0;
  return static_cast<std::int32_t>(t);
}

/// Maps positions to quanta: x = origin + (q + r 2^-32) quantum, r in [-2^31, 2^31), q in
/// [0, 2^31) for the box a frame was made to cover (covering; a grain may move a little past it
/// before the next build's frame, which the margin allows for). The quantum is a power of two and the origin a whole number of quanta, so a
/// difference of q scales to metres exactly and a change of frame is integer arithmetic.
struct PositionFrame {
  double origin[3] = {0, 0, 0};  ///< m (about 2^30 quanta below the centre of the covered box)
  double scale = 1.0;            ///< 1 / quantum, 1/m
  float quantum = 1.0f;          ///< m
  /// Periodic axes: the period, m (0: the axis is free), and the period's centre, m. On such an
  /// axis one period is the whole int32 range (the quantum is period / 2^32, not a power of two,
  /// and q = 0 at the centre), so the wrapping int32 difference of two grains' quanta is the
  /// nearest image's with no test in the kernels, and a drift across the seam wraps q by
  /// itself: the position is in [centre - period / 2, centre + period / 2) always. origin,
  /// scale and quantum are the free axes'; a change of frame leaves a periodic axis as it is.
  double period[3] = {0, 0, 0};
  double periodCentre[3] = {0, 0, 0};

  bool periodic(int axis) const { return period[axis] > 0.0; }
  /// The quantum on `axis`, m, and its inverse (the free axes': quantum, scale).
  double quantumOn(int axis) const {
    return periodic(axis) ? period[axis] * kResidualUnit : static_cast<double>(quantum);
  }
  double scaleOn(int axis) const { return periodic(axis) ? kResidualScale / period[axis] : scale; }
  /// Where q = 0 lies on `axis`, m.
  double originOn(int axis) const { return periodic(axis) ? periodCentre[axis] : origin[axis]; }
  /// d (a difference of two coordinates on `axis`, m) as the nearest image's: d itself on a free
  /// axis.
  double nearestImage(double d, int axis) const {
    return periodic(axis) ? d - period[axis] * std::nearbyint(d / period[axis]) : d;
  }
  /// Makes `axis` periodic over [lo, hi) (hi > lo).
  void setPeriod(int axis, double lo, double hi) {
    period[axis] = hi - lo;
    periodCentre[axis] = 0.5 * (lo + hi);
  }
  /// Takes the periodic axes of `from` (a frame fitted to a box knows none).
  void keepPeriods(const PositionFrame& from) {
    for (int a = 0; a < 3; ++a) {
      period[a] = from.period[a];
      periodCentre[a] = from.periodCentre[a];
    }
  }

  /// The frame whose int32 range covers [lo, hi] widened by `margin` on every side with room
  /// to spare (q within 2^30 of 2^30 inside it), at the finest power-of-two quantum that does.
  static PositionFrame covering(const double lo[3], const double hi[3], double margin) {
    PositionFrame f;
    double half = 1e-6;
    for (int a = 0; a < 3; ++a) half = std::max(half, 0.5 * (hi[a] - lo[a]) + margin);
    int e = 0;
    std::frexp(half, &e);  // half <= 2^e = 2^30 quanta
    // One quantum more, so that the origin's rounding down to whole quanta keeps the range.
    if (std::ldexp(half, 30 - e) > std::ldexp(1.0, 30) - 2.0) ++e;
    f.quantum = static_cast<float>(std::ldexp(1.0, e - 30));
    f.scale = std::ldexp(1.0, 30 - e);
    // The box's centre maps to about 2^30: every coordinate inside is in [0, 2^31).
    for (int a = 0; a < 3; ++a)
      f.origin[a] = std::floor((0.5 * (lo[a] + hi[a]) - std::ldexp(1.0, e)) * f.scale) / f.scale;
    return f;
  }
  /// Whether this is a frame reencode can work with: a power-of-two quantum, its scale the exact
  /// inverse, origins of whole quanta within a double's integers (checkpoints check it).
  bool wellFormed() const {
    int e = 0;
    if (!(quantum > 0.0f) || std::frexp(static_cast<double>(quantum), &e) != 0.5 ||
        static_cast<double>(quantum) * scale != 1.0)
      return false;
    for (double o : origin) {
      const double k = o * scale;
      if (!std::isfinite(k) || std::abs(k) > 9.0e15 || k != std::floor(k)) return false;
    }
    return true;
  }
  /// Whether v on `axis` lies inside the int32 range with `room` quanta to spare at each end
  /// (a periodic axis holds every v).
  bool holds(double v, int axis, double room) const {
    if (periodic(axis)) return true;
    const double t = (v - origin[axis]) * scale;
    return t >= room && t <= 2147483647.0 - room;
  }
  /// The whole and residual quanta of v on `axis` (v inside the frame: holds()).
  void encode(double v, int axis, std::int32_t& q, std::int32_t& r) const {
    if (periodic(axis)) {
      // Into one period first: t in [-2^31, 2^31) quanta about the centre.
      double t = (v - periodCentre[axis]) * scaleOn(axis);
      t -= kResidualScale * std::floor((t + 0.5 * kResidualScale) * kResidualUnit);
      double k = std::nearbyint(t);
      r = clampedInt((t - k) * kResidualScale);
      if (k >= 0.5 * kResidualScale) k -= kResidualScale;  // 2^31 is -2^31 one period on
      q = clampedInt(k);
      return;
    }
    const double t = (v - origin[axis]) * scale;
    const double k = std::nearbyint(t);
    q = clampedInt(k);
    r = clampedInt((t - k) * kResidualScale);
  }
  /// The whole quanta of v on `axis` (encode's q).
  std::int32_t quanta(double v, int axis) const {
    std::int32_t q = 0, r = 0;
    encode(v, axis, q, r);
    return q;
  }
  /// The position of (q, r) on `axis`, m (rounded to double).
  double decode(std::int32_t q, std::int32_t r, int axis) const {
    return originOn(axis) + (static_cast<double>(q) + static_cast<double>(r) * kResidualUnit) * quantumOn(axis);
  }
  /// (q, r) of frame `from` re-expressed in this frame: exact where this quantum is as fine or
  /// finer, rounded down to 2^-32 of this quantum where it is coarser. Both origins are whole
  /// quanta of their frames, so everything is an integer in units of 2^-32 of the finer quantum.
  void reencode(const PositionFrame& from, int axis, std::int32_t& q, std::int32_t& r) const {
    if (periodic(axis)) return;  // the same period in both (keepPeriods)
    int ea = 0, eb = 0;
    std::frexp(static_cast<double>(from.quantum), &ea);
    std::frexp(static_cast<double>(quantum), &eb);
    const int fine = std::min(ea, eb);
    __extension__ typedef __int128 Wide;  // GCC and Clang; __extension__: no -Wpedantic note
    const Wide p = ((static_cast<Wide>(from.wholeQuanta(axis)) << 32) + ((static_cast<Wide>(q) << 32) + r))
                   << (ea - fine);
    const Wide o = (static_cast<Wide>(wholeQuanta(axis)) << 32) << (eb - fine);
    const Wide fixed = (p - o) >> (eb - fine);  // arithmetic shift: floor
    const Wide k = (fixed + (Wide(1) << 31)) >> 32;
    q = static_cast<std::int32_t>(k);
    r = static_cast<std::int32_t>(fixed - (k << 32));
  }

  /// What reencode(from, axis, q, r) adds to q when from has this frame's quantum: a whole
  /// number of quanta (mod 2^32, as reencode's truncation to int32), r unchanged. With equal
  /// quanta reencode shifts nothing, so its fixed value is ((w_from - w_this + q) << 32) + r
  /// with r in [-2^31, 2^31), and its rounding to whole quanta returns w_from - w_this + q.
  std::uint32_t quantaShift(const PositionFrame& from, int axis) const {
    if (periodic(axis)) return 0;
    return static_cast<std::uint32_t>(from.wholeQuanta(axis)) - static_cast<std::uint32_t>(wholeQuanta(axis));
  }
  /// The origin on `axis` in quanta (exact: the origin is a whole number of them).
  std::int64_t wholeQuanta(int axis) const { return static_cast<std::int64_t>(origin[axis] * scale); }

  static constexpr double kResidualScale = 4294967296.0;       ///< 2^32
  static constexpr double kResidualUnit = 1.0 / 4294967296.0;  ///< 2^-32
};

/// Moves a fixed-point coordinate (whole quanta q, residual r in 2^-32 quanta) by `step`
/// quanta: the nearest whole part goes to q, the rest stays in r. Written for the drift's
/// vectorised loop: nearbyint (which GCC vectorises where floor is not, under the default
/// trapping-math) and two clamped conversions; the sum is exact to ~2^-37 quanta.
inline void advanceFixed(std::int32_t& q, std::int32_t& r, double step) {
  const double t = static_cast<double>(r) * PositionFrame::kResidualUnit + step;
  const double k = std::nearbyint(t);
  q = static_cast<std::int32_t>(static_cast<std::uint32_t>(q) + static_cast<std::uint32_t>(clampedInt(k)));
  r = clampedInt((t - k) * PositionFrame::kResidualScale);
}

}  // namespace dem
