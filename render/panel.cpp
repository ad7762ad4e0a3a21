#include "render/panel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/analysis/profile.hpp"
#include "core/analysis/surface.hpp"
#include "render/overlay.hpp"

namespace dem::render {

namespace {

constexpr Rgb kInk{20, 20, 20};
constexpr Rgb kAxis{90, 90, 90};
constexpr Rgb kBar{70, 110, 180};
constexpr Rgb kModel{215, 55, 40};
constexpr int kLabelChars = 5;  // room kept left of the plot for the value labels

// Integers as they are, others with 3 significant digits.
std::string label(double v) {
  char buf[32];
  if (std::fabs(v - std::round(v)) < 1e-9 && std::fabs(v) < 1e6)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

int rowOf(const PanelLayout& l, double v, double top) {
  const double f = std::clamp(v / top, 0.0, 1.0);
  return l.plotY + l.plotH - 1 - static_cast<int>(std::lround(f * (l.plotH - 1)));
}

// A square of side `th` centred on (x, y).
void dot(Image& image, int x, int y, int th, Rgb c) { fillRect(image, x - th / 2, y - th / 2, th, th, c, 255); }

// A line of squares from (x0, y0) to (x1, y1), one step per pixel of the longer axis.
void line(Image& image, int x0, int y0, int x1, int y1, int th, Rgb c) {
  const int steps = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
  for (int k = 0; k <= steps; ++k) {
    const double f = steps ? static_cast<double>(k) / steps : 0.0;
    dot(image, x0 + static_cast<int>(std::lround(f * (x1 - x0))), y0 + static_cast<int>(std::lround(f * (y1 - y0))), th,
        c);
  }
}

void frameAndLabels(Image& image, const PanelLayout& l, const std::string& title, double top, const std::string& xLow,
                    const std::string& xHigh) {
  const int s = l.scale, pad = 3 * s;
  drawBox(image, l.x, l.y, l.w, l.h, s);
  drawText(image, l.x + pad, l.y + pad, title, kInk, s);
  // Axes: left and bottom, outside the plot area.
  fillRect(image, l.plotX - s, l.plotY, s, l.plotH + s, kAxis, 255);
  fillRect(image, l.plotX - s, l.plotY + l.plotH, l.plotW + s, s, kAxis, 255);
  const std::string high = label(top);
  drawText(image, l.plotX - 2 * s - textWidth(high, s), l.plotY, high, kInk, s);
  drawText(image, l.plotX - 2 * s - textWidth("0", s), l.plotY + l.plotH - textHeight(s), "0", kInk, s);
  const int ly = l.plotY + l.plotH + 3 * s;
  drawText(image, l.plotX, ly, xLow, kInk, s);
  drawText(image, l.plotX + l.plotW - textWidth(xHigh, s), ly, xHigh, kInk, s);
}

}  // namespace

PanelLayout panelLayout(int width, int height) {
  PanelLayout l;
  // The overlay's scale, but 1 in frames under 600 px wide (the dryer, the Galton board), so
  // the tick labels fit 150 px.
  const int s = std::max(1, std::min(height / 360, width / 300));
  const int pad = 3 * s;
  l.scale = s;
  l.w = std::min(width - 2 * pad, std::max(static_cast<int>(std::lround(0.3 * width)), 150 * s));
  l.h = std::min(height / 2, static_cast<int>(std::lround(0.62 * l.w)));
  l.x = width - pad - l.w;
  l.y = height - pad - l.h;
  const int line = textHeight(s);
  l.plotX = l.x + pad + textWidth(std::string(kLabelChars, '0'), s) + 3 * s;
  l.plotY = l.y + pad + line + 3 * s;
  l.plotW = std::max(1, l.x + l.w - pad - l.plotX);
  l.plotH = std::max(1, l.y + l.h - pad - line - 4 * s - l.plotY);
  return l;
}

PanelKind resolvePanel(PanelKind kind, const PanelSpec& spec) {
  if (kind != PanelKind::Auto) return kind;
  if (spec.histogramBins > 0 && spec.histogramX1 > spec.histogramX0) return PanelKind::Histogram;
  if (spec.outlet) return PanelKind::Discharge;
  if (spec.surfaceColumn > 0.0) return PanelKind::Surface;
  if (spec.weightless) return PanelKind::Speed;
  return PanelKind::None;
}

double niceCeil(double v) {
  if (!(v > 0.0) || !std::isfinite(v)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= v * (1 - 1e-12)) return m * p;
  return 10.0 * p;
}

std::vector<double> histogramCounts(const SphereView& spheres, double x0, double x1, int bins) {
  std::vector<double> counts(static_cast<std::size_t>(std::max(bins, 0)), 0.0);
  if (bins < 1 || !(x1 > x0) || !spheres.x) return counts;
  for (std::size_t i = 0; i < spheres.count; ++i) {
    const std::size_t k = binOfX(spheres.x[i], x0, x1, counts.size());
    if (k < counts.size()) counts[k] += 1.0;
  }
  return counts;
}

void PlotPanel::draw(Image& image, const FrameInput& frame) {
  if (!resolved_) {
    kind_ = resolvePanel(kind_, frame.panel);
    resolved_ = true;
  }
  if (kind_ == PanelKind::None || kind_ == PanelKind::Auto) return;
  const PanelLayout l = panelLayout(image.width, image.height);
  const int s = l.scale;

  if (kind_ == PanelKind::Histogram) {
    // Bars of grains per bin; the binomial C(n, k) / 2^n of the counted grains as dots
    // (n = bins - 1 rows of pins give bins bins).
    const PanelSpec& p = frame.panel;
    const int bins = std::max(p.histogramBins, 0);
    const std::vector<double> counts = histogramCounts(frame.spheres, p.histogramX0, p.histogramX1, bins);
    double total = 0.0, most = 0.0;
    for (double c : counts) total += c, most = std::max(most, c);
    std::vector<double> model = bins > 0 ? binomialHalf(bins - 1) : std::vector<double>{};
    for (double& m : model) most = std::max(most, m *= total);
    const double top = niceCeil(most);
    frameAndLabels(image, l, "grains per bin", top, label(p.histogramX0) + " m", label(p.histogramX1) + " m");
    const int bottom = l.plotY + l.plotH;
    for (int k = 0; k < bins; ++k) {
      const int bx0 = l.plotX + k * l.plotW / bins, bx1 = l.plotX + (k + 1) * l.plotW / bins;
      const int gap = bx1 - bx0 >= 4 ? 1 : 0;
      const int hpx = static_cast<int>(std::lround(std::clamp(counts[k] / top, 0.0, 1.0) * l.plotH));
      fillRect(image, bx0, bottom - hpx, bx1 - bx0 - gap, hpx, kBar, 255);
    }
    const int th = std::max(3, s + 1);
    for (int k = 0; k < bins; ++k) {
      const int cx = l.plotX + (2 * k + 1) * l.plotW / (2 * bins);
      dot(image, cx, rowOf(l, model[k], top), th, kModel);
    }
    return;
  }

  // A series against time, one sample per frame drawn.
  double v = 0.0;
  if (kind_ == PanelKind::Discharge) {
    v = static_cast<double>(frame.exited);
  } else if (kind_ == PanelKind::Surface) {
    // The probe's own fit (surface.csv samples the same), drawn as 0 before there is a surface.
    const SphereView& g = frame.spheres;
    const double column = frame.panel.surfaceColumn;
    if (g.x && g.y && g.radius && g.count > 0 && column > 0.0) {
      const SurfaceLine line = fitSurface({g.x, g.count}, {g.y, g.count}, {g.radius, g.count}, column);
      if (std::isfinite(line.angleDeg)) v = std::abs(line.angleDeg);
    }
  } else {
    const SphereView& g = frame.spheres;
    if (g.vx && g.vy && g.vz && g.count > 0) {
      for (std::size_t i = 0; i < g.count; ++i)
        v += std::sqrt(g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] + g.vz[i] * g.vz[i]);
      v /= static_cast<double>(g.count);
    }
  }
  times_.push_back(frame.time);
  values_.push_back(v);
  const double top = niceCeil(*std::max_element(values_.begin(), values_.end()));
  const double t0 = times_.front(), t1 = times_.back();
  std::string title = kind_ == PanelKind::Discharge ? "grains out"
                      : kind_ == PanelKind::Surface ? "angle deg"
                                                    : "mean speed m/s";
  if (std::isfinite(frame.panel.froude)) title += ", Fr " + label(frame.panel.froude);
  frameAndLabels(image, l, title, top, label(t0) + " s", label(t1) + " s");
  const double span = t1 > t0 ? t1 - t0 : 1.0;
  auto colOf = [&](double t) { return l.plotX + static_cast<int>(std::lround((t - t0) / span * (l.plotW - 1))); };
  const int th = std::max(2, s);
  int px = colOf(times_[0]), py = rowOf(l, values_[0], top);
  dot(image, px, py, th, kBar);
  for (std::size_t k = 1; k < times_.size(); ++k) {
    const int x = colOf(times_[k]), y = rowOf(l, values_[k], top);
    line(image, px, py, x, y, th, kBar);
    px = x;
    py = y;
  }
}

}  // namespace dem::render
