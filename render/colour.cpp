#include "render/colour.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "core/error.hpp"

namespace dem::render {

namespace {

// Vivid, well separated categories for fill batches.
constexpr Rgb kStandard[] = {{214, 39, 40},  {31, 119, 180}, {255, 187, 20}, {44, 160, 44},   {148, 103, 189},
                             {255, 127, 14}, {23, 190, 207}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127}};
// Okabe-Ito (2008), readable with the common colour-vision deficiencies.
constexpr Rgb kOkabeIto[] = {{230, 159, 0}, {86, 180, 233}, {0, 158, 115},   {240, 228, 66},
                             {0, 114, 178}, {213, 94, 0},   {204, 121, 167}, {80, 80, 80}};
// Fig. 4's red/green; colour-blind: vermillion/blue.
constexpr Rgb kHalves[2] = {{215, 25, 28}, {26, 150, 65}};
constexpr Rgb kHalvesCb[2] = {{213, 94, 0}, {0, 114, 178}};
// Rainbow-like ramp (blue, cyan, green, yellow, red) and viridis control points.
constexpr Rgb kJet[] = {{48, 18, 160},  {30, 120, 230}, {30, 200, 200}, {120, 220, 70},
                        {250, 210, 40}, {240, 110, 20}, {180, 20, 20}};
constexpr Rgb kViridis[] = {{68, 1, 84},    {72, 40, 120},  {62, 74, 137},  {49, 104, 142}, {38, 130, 142},
                            {31, 158, 137}, {53, 183, 121}, {109, 205, 89}, {180, 222, 44}, {253, 231, 37}};

template <std::size_t N>
Rgb interpolate(const Rgb (&table)[N], double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * static_cast<double>(N - 1);
  std::size_t i = std::min(static_cast<std::size_t>(t), N - 2);
  double f = t - static_cast<double>(i);
  auto mix = [f](std::uint8_t a, std::uint8_t b) { return static_cast<std::uint8_t>(std::lround(a + (b - a) * f)); };
  return {mix(table[i].r, table[i + 1].r), mix(table[i].g, table[i + 1].g), mix(table[i].b, table[i + 1].b)};
}

std::string number(double v, const char* unit) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 10 ? "%.2f %s" : "%.1f %s", v, unit);
  return buf;
}

void require(const void* column, const char* name, ColourScheme scheme) {
  if (!column)
    throw Error(std::string("render: colour scheme '") + toString(scheme) + "' needs the " + name +
                " column, which is null");
}

constexpr double kGravity = 9.81;  // m/s^2, only to scale the speed ramp

/// The frame's smallest and largest radius (m; 0 and 0 for no spheres): the size ramp's ends.
std::pair<double, double> radiusRange(const FrameInput& frame) {
  const SphereView& s = frame.spheres;
  if (s.count == 0) return {0.0, 0.0};
  const auto [lo, hi] = std::minmax_element(s.radius, s.radius + s.count);
  return {*lo, *hi};
}

}  // namespace

Colourer::Colourer(const ViewOptions& options) : options_(options) {}

Rgb Colourer::category(int i) const {
  if (options_.palette == Palette::ColourBlind) {
    constexpr int n = static_cast<int>(std::size(kOkabeIto));
    return kOkabeIto[((i % n) + n) % n];
  }
  constexpr int n = static_cast<int>(std::size(kStandard));
  return kStandard[((i % n) + n) % n];
}

Rgb Colourer::ramp(double t) const {
  return options_.palette == Palette::ColourBlind ? interpolate(kViridis, t) : interpolate(kJet, t);
}

double Colourer::speedMax(const FrameInput& frame) const {
  if (options_.speedMax > 0) return options_.speedMax;
  if (weightlessTop_ > 0) return weightlessTop_;
  double h = frame.bounds.isEmpty() ? 1.0 : frame.bounds.sizes().y();
  return std::max(1e-6, std::sqrt(2.0 * kGravity * h));
}

// Release time, or -inf for scenes without one (then age counts from arrival).
static double releaseOf(const FrameInput& frame) {
  return std::isfinite(frame.releaseTime) ? frame.releaseTime : -std::numeric_limits<double>::infinity();
}

double Colourer::ageMax(const FrameInput& frame) const {
  if (options_.ageMax > 0) return options_.ageMax;
  const double start = std::isfinite(frame.releaseTime) ? frame.releaseTime : 0.0;
  return std::max(1e-3, frame.time - start);
}

void Colourer::colour(const FrameInput& frame, std::span<std::uint32_t> out) {
  const SphereView& s = frame.spheres;
  DEM_ASSERT(out.size() >= s.count);
  // No grains (a silo drained empty): nothing to colour, and the columns may be null.
  if (s.count == 0) return;
  switch (options_.colour) {
    case ColourScheme::Layers: {
      require(s.tag, "tag", options_.colour);
      std::uint32_t table[16];
      for (int i = 0; i < 16; ++i) table[i] = packRgba(category(i));
      const int n = options_.palette == Palette::ColourBlind ? static_cast<int>(std::size(kOkabeIto))
                                                             : static_cast<int>(std::size(kStandard));
      for (std::size_t i = 0; i < s.count; ++i) out[i] = table[((s.tag[i] % n) + n) % n];
      break;
    }
    case ColourScheme::Halves: {
      require(s.id, "id", options_.colour);
      const Rgb* pair = options_.palette == Palette::ColourBlind ? kHalvesCb : kHalves;
      const std::uint32_t left = packRgba(pair[0]), right = packRgba(pair[1]);
      const double centre = frame.bounds.isEmpty() ? 0.0 : frame.bounds.center().x();
      const double moment = std::isnan(options_.halvesTime) ? frame.releaseTime : options_.halvesTime;
      const bool fix = frame.time >= moment;
      for (std::size_t i = 0; i < s.count; ++i) {
        std::uint32_t id = s.id[i];
        if (!fix) {
          out[i] = s.x[i] < centre ? left : right;
          continue;
        }
        if (id >= side_.size()) side_.resize(std::max<std::size_t>(id + 1, side_.size() * 2), 0);
        // Sides are fixed once, at the first frame past the moment; later arrivals at first sight.
        if (side_[id] == 0) side_[id] = s.x[i] < centre ? 1 : 2;
        out[i] = side_[id] == 1 ? left : right;
      }
      sidesFixed_ = sidesFixed_ || fix;
      break;
    }
    case ColourScheme::Speed: {
      require(s.vx, "vx", options_.colour);
      require(s.vy, "vy", options_.colour);
      require(s.vz, "vz", options_.colour);
      if (frame.panel.weightless && !(options_.speedMax > 0) && !(weightlessTop_ > 0)) {
        // No fall to scale by: twice the first frame's mean speed, kept, so a cooling gas's
        // colours cool.
        double sum = 0.0;
        for (std::size_t i = 0; i < s.count; ++i)
          sum += std::sqrt(s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i]);
        if (s.count > 0 && sum > 0.0) weightlessTop_ = 2.0 * sum / static_cast<double>(s.count);
      }
      const double scale = 1.0 / speedMax(frame);
      std::uint32_t lut[256];
      for (int k = 0; k < 256; ++k) lut[k] = packRgba(ramp(k / 255.0));
      for (std::size_t i = 0; i < s.count; ++i) {
        const double vx = s.vx[i], vy = s.vy[i], vz = s.vz[i];
        double v2 = vx * vx + vy * vy + vz * vz;
        double t = std::min(1.0, std::sqrt(v2) * scale);
        out[i] = lut[static_cast<int>(t * 255.0 + 0.5)];
      }
      break;
    }
    case ColourScheme::Age: {
      require(s.id, "id", options_.colour);
      const double scale = 1.0 / ageMax(frame);
      std::uint32_t lut[256];
      for (int k = 0; k < 256; ++k) lut[k] = packRgba(ramp(k / 255.0));
      constexpr double kUnseen = std::numeric_limits<double>::quiet_NaN();
      const double release = releaseOf(frame);
      for (std::size_t i = 0; i < s.count; ++i) {
        std::uint32_t id = s.id[i];
        if (id >= firstSeen_.size()) firstSeen_.resize(std::max<std::size_t>(id + 1, firstSeen_.size() * 2), kUnseen);
        if (std::isnan(firstSeen_[id])) firstSeen_[id] = frame.time;
        // Residence time counts from release, or from arrival for grains added later.
        double age = frame.time - std::max(firstSeen_[id], release);
        double t = std::clamp(age * scale, 0.0, 1.0);
        out[i] = lut[static_cast<int>(t * 255.0 + 0.5)];
      }
      break;
    }
    case ColourScheme::Size: {
      // The ramp spans this frame's radii, so two sizes take its two ends whatever they are.
      require(s.radius, "radius", options_.colour);
      const auto [lo, hi] = radiusRange(frame);
      const double scale = hi > lo ? 1.0 / (hi - lo) : 0.0;
      std::uint32_t lut[256];
      for (int k = 0; k < 256; ++k) lut[k] = packRgba(ramp(k / 255.0));
      for (std::size_t i = 0; i < s.count; ++i) {
        const double t = std::clamp((static_cast<double>(s.radius[i]) - lo) * scale, 0.0, 1.0);
        out[i] = lut[static_cast<int>(t * 255.0 + 0.5)];
      }
      break;
    }
  }
}

Legend Colourer::legend(const FrameInput& frame) const {
  Legend l;
  switch (options_.colour) {
    case ColourScheme::Layers: {
      l.title = "fill batch";
      const int shown = std::clamp(frame.batches, 1, 10);
      for (int i = 0; i < shown; ++i) l.categories.emplace_back(category(i), std::to_string(i + 1));
      if (frame.batches > shown) l.categories.emplace_back(category(shown), "...");
      break;
    }
    case ColourScheme::Halves: {
      const Rgb* pair = options_.palette == Palette::ColourBlind ? kHalvesCb : kHalves;
      const double moment = std::isnan(options_.halvesTime) ? frame.releaseTime : options_.halvesTime;
      if (frame.time >= moment) {
        char title[48];
        std::snprintf(title, sizeof title, "side at %s", number(moment, "s").c_str());
        l.title = title;
      } else {
        l.title = "side now";
      }
      l.categories = {{pair[0], "left"}, {pair[1], "right"}};
      break;
    }
    case ColourScheme::Speed:
    case ColourScheme::Age: {
      bool speed = options_.colour == ColourScheme::Speed;
      l.title = speed ? "speed" : "time since release";
      for (int k = 0; k < 64; ++k) l.ramp.push_back(ramp(k / 63.0));
      l.rampLow.assign(1, '0');  // not = "0": GCC 12 -O3 gives a false -Wrestrict there
      l.rampHigh = speed ? number(speedMax(frame), "m/s") : number(ageMax(frame), "s");
      break;
    }
    case ColourScheme::Size: {
      l.title = "radius";
      for (int k = 0; k < 64; ++k) l.ramp.push_back(ramp(k / 63.0));
      const auto [lo, hi] = radiusRange(frame);
      l.rampLow = number(1e3 * lo, "mm");
      l.rampHigh = number(1e3 * hi, "mm");
      break;
    }
  }
  return l;
}

}  // namespace dem::render
