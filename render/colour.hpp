#pragma once
/// Per-sphere colours for the five schemes, with the state some of them keep across frames.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "render/frame_input.hpp"
#include "render/options.hpp"

namespace dem::render {

/// An 8-bit colour.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

/// What the overlay draws: either categories (swatch + label) or a ramp with its end labels.
struct Legend {
  std::string title;
  std::vector<std::pair<Rgb, std::string>> categories;
  std::vector<Rgb> ramp;  // empty for categorical legends
  std::string rampLow, rampHigh;
};

/// Packs an Rgb into the little-endian RGBA8 word the renderer uploads.
constexpr std::uint32_t packRgba(Rgb c) {
  return std::uint32_t{c.r} | (std::uint32_t{c.g} << 8) | (std::uint32_t{c.b} << 16) | 0xff000000u;
}

/// Colours spheres frame by frame. Halves remembers the side of each stable id from the
/// chosen moment on; Age remembers when each id was first seen. A release time that is not
/// finite (a scene without release) means halves never fix and age counts from arrival.
class Colourer {
 public:
  explicit Colourer(const ViewOptions& options);

  /// Writes one packed RGBA8 per sphere of frame.spheres (out.size() >= count). Throws
  /// dem::Error when a column the scheme needs is null.
  void colour(const FrameInput& frame, std::span<std::uint32_t> out);
  /// Legend for the last coloured frame.
  Legend legend(const FrameInput& frame) const;

  /// Categorical palette entry i (cycles).
  Rgb category(int i) const;
  /// Ramp colour at t in [0, 1].
  Rgb ramp(double t) const;

 private:
  double speedMax(const FrameInput& frame) const;
  double ageMax(const FrameInput& frame) const;

  ViewOptions options_;
  std::vector<std::uint8_t> side_;  // per id: 0 unknown, 1 left, 2 right
  bool sidesFixed_ = false;
  std::vector<double> firstSeen_;  // per id, s; NaN = not seen yet
  double weightlessTop_ = 0.0;     // m/s: the speed ramp's top without gravity, from the first frame
};

}  // namespace dem::render
