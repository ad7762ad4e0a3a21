#pragma once
/// A small plot drawn on the CPU into a finished frame (bottom right, like the overlay), from
/// the frame's own grains and the few scene numbers of FrameInput::panel: a histogram of x
/// against the binomial, the grains that left through the outlet, or the mean speed, against
/// time. It keeps its own series across frames; the state it reads is never changed.
#include <vector>

#include "render/frame_input.hpp"
#include "render/image.hpp"
#include "render/options.hpp"

namespace dem::render {

/// Where the panel and its plot area lie in a frame (px, y down). The plot's value 0 is row
/// plotY + plotH - 1 and its top value row plotY; a bar of value v is lround(v / top * plotH)
/// rows tall, a series point of value v lies lround(v / top * (plotH - 1)) rows above row 0.
struct PanelLayout {
  int x = 0, y = 0, w = 0, h = 0;                  // the box
  int plotX = 0, plotY = 0, plotW = 0, plotH = 0;  // the plot area inside the axes
  int scale = 1;                                   // font scale
};

/// The panel's place in a width x height frame: about 30 % of the width (at least 150 font
/// pixels wide), at most half the height, bottom right.
PanelLayout panelLayout(int width, int height);
/// The kind Auto stands for with this scene: Histogram when it has one, else Discharge when it
/// has an outlet, else Surface when it samples its surface, else Speed when it has no gravity,
/// else None. Other kinds are returned as they are.
PanelKind resolvePanel(PanelKind kind, const PanelSpec& spec);
/// The top of a plot's value axis: the smallest 1, 2 or 5 x 10^k at or above v (1 for v <= 0).
double niceCeil(double v);
/// Grains per bin of x over [x0, x1) in `bins` equal bins (grains outside are not counted).
std::vector<double> histogramCounts(const SphereView& spheres, double x0, double x1, int bins);

/// The plot panel of a run's frames; one per renderer, on its thread.
class PlotPanel {
 public:
  explicit PlotPanel(PanelKind kind) : kind_(kind) {}
  /// Adds the frame's sample to the series (Discharge, Speed) and draws the panel into `image`.
  /// The first frame resolves Auto from frame.panel. Histogram on a scene without one, or
  /// Discharge on one without an outlet, draws an empty plot with its title.
  void draw(Image& image, const FrameInput& frame);
  /// The kind drawn (Auto until the first frame).
  PanelKind kind() const { return kind_; }

 private:
  PanelKind kind_;
  bool resolved_ = false;
  std::vector<double> times_, values_;  // s; grains or m/s
};

}  // namespace dem::render
