// The plot panel (bars against known counts, a series' last point against its value, the
// frame outside the panel unchanged) and anti-aliasing (intermediate colours at the edges).
#include <catch2/catch.hpp>

#include <cmath>

#include "render/camera.hpp"
#include "render/frame_renderer.hpp"
#include "render/panel.hpp"
#include "render_test_util.hpp"

using namespace dem::render;
using dem::render::test::TinyScene;

namespace {

constexpr std::uint8_t kBar[3] = {70, 110, 180};  // render/panel.cpp's bar and line colour

bool isBar(const std::uint8_t* p) { return p[0] == kBar[0] && p[1] == kBar[1] && p[2] == kBar[2]; }

ViewOptions view(PanelKind panel, int aa = 1) {
  ViewOptions v;
  v.width = 640;
  v.height = 360;
  v.overlay = Overlay::Off;
  v.panel = panel;
  v.aa = aa;
  return v;
}

bool insideBox(const PanelLayout& l, int x, int y) { return x >= l.x && x < l.x + l.w && y >= l.y && y < l.y + l.h; }

// Rows of bar colour in column x of the plot area.
int barRows(const Image& image, const PanelLayout& l, int x) {
  int n = 0;
  for (int y = l.plotY; y < l.plotY + l.plotH; ++y) n += isBar(image.at(x, y));
  return n;
}

}  // namespace

TEST_CASE("the histogram panel's bars are as tall as their counts, and only the panel changes", "[render][panel]") {
  // Grains at the centres of 4 bins over [0, 0.4) m: counts 2, 6, 10, 3 (the tallest sets the
  // axis top: niceCeil(max(10, 21 * C(3,1) / 8)) = 10).
  TinyScene scene;
  const int counts[4] = {2, 6, 10, 3};
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < counts[k]; ++i) scene.add(0.05 + 0.1 * k, 0.02 + 0.025 * i, 0.05, 0.004f, k % 3);
  FrameInput f = scene.frame();
  f.panel.histogramX0 = 0.0;
  f.panel.histogramX1 = 0.4;
  f.panel.histogramBins = 4;

  FrameRenderer plain(view(PanelKind::None)), withPanel(view(PanelKind::Auto));
  const Image a = plain.render(f);
  const Image& b = withPanel.render(f);
  const PanelLayout l = panelLayout(b.width, b.height);
  const double top = niceCeil(10.0);
  REQUIRE(top == 10.0);
  for (int k = 0; k < 4; ++k) {
    const int x = l.plotX + k * l.plotW / 4 + 2;  // off the binomial's dot at the bin centre
    INFO("bin " << k);
    CHECK(std::abs(barRows(b, l, x) - counts[k] / top * l.plotH) <= 1.0);
  }
  int inside = 0, outside = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const bool same = std::equal(a.at(x, y), a.at(x, y) + 4, b.at(x, y));
      if (insideBox(l, x, y))
        inside += !same;
      else
        outside += !same;
    }
  CHECK(outside == 0);
  CHECK(inside > l.plotW * l.plotH / 10);  // bars, axes, labels, and the box over the grains
}

TEST_CASE("the discharge series ends at the height of the last count", "[render][panel]") {
  // 0, 10, 20, 37 grains out at t = 0..3 s: the axis top is niceCeil(37) = 50, so the last point
  // lies 37/50 of the plot's height above its bottom, at its right edge.
  FrameInput f;
  f.panel.outlet = true;
  PlotPanel panel(PanelKind::Auto);
  Image image;
  image.resize(640, 360);
  const long out[4] = {0, 10, 20, 37};
  for (int k = 0; k < 4; ++k) {
    std::fill(image.rgba.begin(), image.rgba.end(), std::uint8_t{255});
    f.time = k;
    f.exited = out[k];
    panel.draw(image, f);
  }
  CHECK(panel.kind() == PanelKind::Discharge);
  const PanelLayout l = panelLayout(image.width, image.height);
  const int x = l.plotX + l.plotW - 1;
  double sum = 0;
  int n = 0;
  for (int y = l.plotY; y < l.plotY + l.plotH; ++y)
    if (isBar(image.at(x, y))) sum += y, ++n;
  REQUIRE(n > 0);
  const double expected = l.plotY + l.plotH - 1 - 37.0 / 50.0 * (l.plotH - 1);
  CHECK(std::abs(sum / n - expected) <= 1.5);
  // The first point, 0 grains, lies on the bottom row of the plot at its left edge.
  int bottom = 0;
  for (int y = l.plotY + l.plotH - 3; y < l.plotY + l.plotH; ++y) bottom += isBar(image.at(l.plotX, y));
  CHECK(bottom > 0);
}

TEST_CASE("auto picks the histogram, then the outlet, else no panel", "[render][panel]") {
  PanelSpec s;
  CHECK(resolvePanel(PanelKind::Auto, s) == PanelKind::None);
  s.outlet = true;
  CHECK(resolvePanel(PanelKind::Auto, s) == PanelKind::Discharge);
  s.histogramBins = 9;
  s.histogramX1 = 1.0;
  CHECK(resolvePanel(PanelKind::Auto, s) == PanelKind::Histogram);
  CHECK(resolvePanel(PanelKind::Speed, s) == PanelKind::Speed);
  CHECK(niceCeil(0.3) == 0.5);
  CHECK(niceCeil(0.0) == 1.0);
  CHECK(niceCeil(37) == 50.0);
  CHECK(niceCeil(101) == 200.0);
  CHECK(parsePanelKind("discharge") == PanelKind::Discharge);
  CHECK_THROWS_WITH(parsePanelKind("bars"), Catch::Contains("--panel") && Catch::Contains("bars"));
  CHECK_THROWS_WITH(checkAa(3), Catch::Contains("--aa") && Catch::Contains("3"));
  ViewOptions v;
  parseAa("edge", v);
  CHECK((v.edgeAa && v.aa == 1));
  parseAa("4", v);
  CHECK((!v.edgeAa && v.aa == 4));
  CHECK_THROWS_WITH(parseAa("ssaa", v), Catch::Contains("--aa") && Catch::Contains("ssaa"));
}

TEST_CASE("multisampling gives intermediate colours at a sphere's edge where aa 1 has none", "[render][aa]") {
  // A red sphere (214, 39, 40) on white: lit, its green and blue stay below ~100 (highlight
  // included), so a pale pixel (every channel >= 130, not white) is a blend with the background.
  TinyScene scene;
  scene.add(0.2, 0.15, 0.05, 0.05f, 0);
  auto pale = [](const Image& im) {
    int n = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) {
        const std::uint8_t* p = im.at(x, y);
        n += !test::isWhite(p) && std::min({p[0], p[1], p[2]}) >= 130;
      }
    return n;
  };
  FrameRenderer one(view(PanelKind::None, 1)), two(view(PanelKind::None, 2));
  const Image a = one.render(scene.frame());
  const Image& b = two.render(scene.frame());
  REQUIRE(b.width == a.width);
  REQUIRE(b.height == a.height);
  CHECK(pale(a) == 0);
  // The silhouette is ~2 pi 60 px round; most edge pixels are partly covered.
  CHECK(pale(b) > 100);
  // Inside, the two agree within a few levels.
  const std::uint8_t* pa = a.at(a.width / 2, a.height / 2);
  const std::uint8_t* pb = b.at(b.width / 2, b.height / 2);
  for (int c = 0; c < 3; ++c) CHECK(std::abs(pa[c] - pb[c]) <= 6);
}

TEST_CASE("edge anti-aliasing blends only a sphere's rim and as far as multisampling does", "[render][aa]") {
  // The red sphere of the case above, ~55 px in radius. Edge anti-aliasing may change
  // a pixel only within 1.5 px of the silhouette; there it should agree with 4x multisampling
  // (the same coverage, measured in quarters) to within a tenth of the way to white, on average.
  TinyScene scene;
  scene.add(0.2, 0.15, 0.05, 0.05f, 0);
  ViewOptions v = view(PanelKind::None);
  FrameRenderer plain(v);
  v.edgeAa = true;
  FrameRenderer edge(v);
  v.edgeAa = false;
  v.aa = 4;
  FrameRenderer msaa(v);
  const Image a = plain.render(scene.frame());
  const Image e = edge.render(scene.frame());
  const Image& m = msaa.render(scene.frame());
  const Camera cam = frameCamera(view(PanelKind::None), scene.bounds, 0.05);
  const double cx = (0.2 - cam.origin.x() - cam.left) * cam.pixelsPerMetre;
  const double cy = (cam.top - (0.15 - cam.origin.y())) * cam.pixelsPerMetre;
  const double r = 0.05 * cam.pixelsPerMetre;
  int changed = 0, offRim = 0, rim = 0;
  double diff = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy) - r;
      const std::uint8_t *pa = a.at(x, y), *pe = e.at(x, y), *pm = m.at(x, y);
      const bool differs = pa[0] != pe[0] || pa[1] != pe[1] || pa[2] != pe[2];
      changed += differs;
      offRim += differs && std::abs(d) > 1.5;
      if (std::abs(d) < 1.0) {
        ++rim;
        diff += std::abs(pe[1] - pm[1]);  // green: the sphere's ~40-100, the background 255
      }
    }
  INFO("changed " << changed << ", off the rim " << offRim << ", rim pixels " << rim << ", mean |edge - msaa| "
                  << diff / rim);
  CHECK(r > 40);
  CHECK(changed > 200);
  CHECK(offRim == 0);
  CHECK(diff / rim < 0.1 * 200);
}
