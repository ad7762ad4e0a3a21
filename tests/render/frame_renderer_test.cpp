// Frames of spheres at known places: colours at the centres, background elsewhere, silhouette
// radii, culling and path equivalence, walls, the orbit view, and the committed baselines.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "render/bench.hpp"
#include "render/camera.hpp"
#include "render/frame_renderer.hpp"
#include "render_test_util.hpp"

using namespace dem::render;
using dem::render::test::px;
using dem::render::test::TinyScene;

namespace {

ViewOptions smallView(int w = 320, int h = 240) {
  ViewOptions v;
  v.width = w;
  v.height = h;
  v.overlay = Overlay::Off;
  return v;
}

// Pixel centre of world point (x, y) in the front view.
Eigen::Vector2d project(const Camera& cam, double x, double y) {
  return {(x - cam.origin.x() - cam.left) * cam.pixelsPerMetre, (cam.top - (y - cam.origin.y())) * cam.pixelsPerMetre};
}

// Half-width in px of the non-background run through pixel (cx, cy) along the row.
double halfWidth(const Image& image, int cx, int cy) {
  int a = cx, b = cx;
  while (a > 0 && !test::isWhite(px(image, a - 1, cy))) --a;
  while (b < image.width - 1 && !test::isWhite(px(image, b + 1, cy))) ++b;
  return (b - a + 1) / 2.0;
}

int countDifferent(const Image& a, const Image& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4)
    if (a.rgba[i] != b.rgba[i] || a.rgba[i + 1] != b.rgba[i + 1] || a.rgba[i + 2] != b.rgba[i + 2]) ++n;
  return n;
}

}  // namespace

TEST_CASE("spheres at known places show their colour at the centre and background elsewhere", "[render]") {
  TinyScene scene;
  scene.add(0.10, 0.15, 0.05, 0.03f, 0);  // red
  scene.add(0.20, 0.10, 0.05, 0.02f, 1);  // blue
  scene.add(0.30, 0.20, 0.05, 0.04f, 2);  // yellow
  for (SpherePath path : {SpherePath::Points, SpherePath::Quads}) {
    ViewOptions v = smallView();
    v.path = path;
    FrameRenderer renderer(v);
    const Image& image = renderer.render(scene.frame());
    CHECK(std::string(renderer.lastPath()) == (path == SpherePath::Points ? "points" : "quads"));
    const Camera cam = frameCamera(v, scene.bounds, 0.04);
    for (std::size_t k = 0; k < scene.x.size(); ++k) {
      Eigen::Vector2d c = project(cam, scene.x[k], scene.y[k]);
      int cx = static_cast<int>(c.x()), cy = static_cast<int>(c.y());
      const std::uint8_t* p = px(image, cx, cy);
      INFO("sphere " << k << " at pixel " << cx << "," << cy << " path " << renderer.lastPath() << " rgb " << int{p[0]}
                     << "," << int{p[1]} << "," << int{p[2]});
      if (k == 0) CHECK((p[0] > 150 && p[1] < 90 && p[2] < 90));
      if (k == 1) CHECK((p[2] > 130 && p[0] < 90));
      if (k == 2) CHECK((p[0] > 180 && p[1] > 130 && p[2] < 90));
      // Silhouette: the run through the centre row spans the projected diameter within 1 px.
      const double expected = static_cast<double>(scene.radius[k]) * cam.pixelsPerMetre;
      CHECK(std::abs(halfWidth(image, cx, cy) - expected) <= 1.0);
    }
    // Background: corners, and a point between the spheres.
    CHECK(test::isWhite(px(image, 0, 0)));
    CHECK(test::isWhite(px(image, image.width - 1, image.height - 1)));
    Eigen::Vector2d gap = project(cam, 0.15, 0.25);
    CHECK(test::isWhite(px(image, static_cast<int>(gap.x()), static_cast<int>(gap.y()))));
    // Lighting from the upper left: the upper-left of a sphere is brighter than its lower right.
    Eigen::Vector2d c0 = project(cam, 0.10, 0.15);
    const double off = 0.6 * 0.03 * cam.pixelsPerMetre;
    const std::uint8_t* ul = px(image, static_cast<int>(c0.x() - off), static_cast<int>(c0.y() - off));
    const std::uint8_t* lr = px(image, static_cast<int>(c0.x() + off), static_cast<int>(c0.y() + off));
    CHECK(int{ul[0]} > int{lr[0]});
  }
}

TEST_CASE("a nearer sphere hides a farther one where they overlap", "[render]") {
  TinyScene scene;
  scene.add(0.20, 0.15, 0.02, 0.04f, 0);  // far, red
  scene.add(0.22, 0.15, 0.08, 0.04f, 1);  // near, blue, overlapping on screen
  ViewOptions v = smallView();
  FrameRenderer renderer(v);
  const Image& image = renderer.render(scene.frame());
  const Camera cam = frameCamera(v, scene.bounds, 0.04);
  Eigen::Vector2d c = project(cam, 0.21, 0.15);
  const std::uint8_t* p = px(image, static_cast<int>(c.x()), static_cast<int>(c.y()));
  CHECK((p[2] > 120 && p[0] < 100));
}

TEST_CASE("culling and the point path leave a dense packing's frame unchanged", "[render]") {
  SyntheticPacking pack(4000, 8);
  FrameInput in = pack.frame(0.5, 0.0);
  ViewOptions v = smallView(320, 240);
  v.culling = Culling::Off;
  v.path = SpherePath::Quads;
  FrameRenderer reference(v);
  Image ref = reference.render(in);
  v.culling = Culling::On;
  v.path = SpherePath::Points;
  FrameRenderer culled(v);
  FrameTimings t;
  const Image& image = culled.render(in, &t);
  INFO("submitted " << t.submitted << " of " << pack.x.size());
  CHECK(t.submitted < pack.x.size() / 2);
  // Points and quads interpolate the same disk differently, so a few edge pixels may flip
  // between neighbours of equal colour; culling itself changes nothing.
  CHECK(countDifferent(ref, image) <= ref.width * ref.height / 500);
  v.path = SpherePath::Quads;
  FrameRenderer culledQuads(v);
  CHECK(countDifferent(ref, culledQuads.render(in)) == 0);
}

TEST_CASE("anti-aliased culling keeps every sphere a sample or a rim sees", "[render][aa]") {
  // A sphere may cover a sample and no pixel centre, or reach a pixel centre only with its
  // edge anti-aliasing fringe: the culler tests the samples, and a disk grown by the fringe.
  SyntheticPacking pack(4000, 8);
  FrameInput in = pack.frame(0.5, 0.0);
  for (const auto& [kind, edge] : {std::pair{ViewKind::Front, false}, std::pair{ViewKind::Orbit, false},
                                   std::pair{ViewKind::Front, true}, std::pair{ViewKind::Orbit, true}}) {
    ViewOptions v = smallView(320, 240);
    v.view = kind;
    v.orbitYaw = 35.0;
    v.orbitPitch = 25.0;
    v.aa = edge ? 1 : 4;
    v.edgeAa = edge;
    v.culling = Culling::Off;
    FrameRenderer reference(v);
    Image ref = reference.render(in);
    v.culling = Culling::On;
    FrameRenderer culled(v);
    FrameTimings t;
    const Image& image = culled.render(in, &t);
    INFO((kind == ViewKind::Front ? "front" : "orbit")
         << (edge ? ", edge" : ", 4 samples") << ": submitted " << t.submitted << " of " << pack.x.size());
    CHECK(culled.samples() >= (edge ? 1 : 4));
    CHECK(countDifferent(ref, image) == 0);
    CHECK(t.submitted < pack.x.size() * 3 / 4);
  }
}

TEST_CASE("flat depth differs from exact depth only at sphere intersections", "[render]") {
  SyntheticPacking pack(3000, 6);
  FrameInput in = pack.frame(0.5, 0.0);
  ViewOptions v = smallView(320, 240);
  FrameRenderer exact(v);
  Image a = exact.render(in);
  v.depth = DepthMode::Flat;
  FrameRenderer flat(v);
  const Image& b = flat.render(in);
  const int differ = countDifferent(a, b);
  INFO(differ << " of " << a.width * a.height << " pixels differ");
  CHECK(differ < a.width * a.height / 10);
}

TEST_CASE("walls: lozenge pipes and edge-on side walls are drawn, the front wall is not", "[render]") {
  TinyScene scene;
  scene.add(0.05, 0.25, 0.05, 0.01f, 0);
  dem::Wall pipe;
  pipe.name = "pipe";
  dem::Prism lozenge;
  lozenge.polygon = {{0.2, 0.10}, {0.25, 0.15}, {0.2, 0.20}, {0.15, 0.15}};
  pipe.shape = lozenge;
  scene.walls.push_back(pipe);
  auto plane = [&](Eigen::Vector3d p, Eigen::Vector3d n) {
    dem::Wall w;
    dem::Plane pl;
    pl.point = p;
    pl.normal = n;
    w.shape = pl;
    scene.walls.push_back(w);
  };
  plane({0, 0, 0}, {1, 0, 0});     // left side wall, edge-on
  plane({0, 0, 0.1}, {0, 0, -1});  // front wall: would hide everything
  dem::Wall removed = scene.walls[0];
  removed.active = false;
  removed.displacement = {0.1, 0, 0};
  scene.walls.push_back(removed);
  ViewOptions v = smallView();
  FrameRenderer renderer(v);
  const Image& image = renderer.render(scene.frame());
  const Camera cam = frameCamera(v, scene.bounds, 0.01);
  Eigen::Vector2d centre = project(cam, 0.2, 0.15);
  const std::uint8_t* p = px(image, static_cast<int>(centre.x()), static_cast<int>(centre.y()));
  CHECK((p[0] < 200 && std::abs(int{p[0]} - int{p[2]}) < 40));  // grey pipe
  Eigen::Vector2d side = project(cam, 0.0, 0.15);
  CHECK(!test::isWhite(px(image, static_cast<int>(side.x()) - 1, static_cast<int>(side.y()))));
  Eigen::Vector2d inactive = project(cam, 0.3, 0.15);
  CHECK(test::isWhite(px(image, static_cast<int>(inactive.x()), static_cast<int>(inactive.y()))));
  Eigen::Vector2d sphere = project(cam, 0.05, 0.25);
  const std::uint8_t* s = px(image, static_cast<int>(sphere.x()), static_cast<int>(sphere.y()));
  CHECK((s[0] > 150 && s[1] < 90));  // red sphere, not hidden by the front wall
}

TEST_CASE("the orbit view frames the packing in perspective", "[render]") {
  SyntheticPacking pack(2000, 6);
  ViewOptions v = smallView(320, 240);
  v.view = ViewKind::Orbit;
  FrameRenderer renderer(v);
  const Image& image = renderer.render(pack.frame(0.0, 0.0));
  CHECK(std::string(renderer.lastPath()) == "quads");
  int coloured = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) coloured += !test::isWhite(px(image, x, y));
  CHECK(coloured > image.width * image.height / 10);
  CHECK(test::isWhite(px(image, 0, 0)));
  std::string diff = test::compareWithBaseline(image, "orbit_packing_320x240");
  INFO(diff);
  CHECK(diff.empty());
}

TEST_CASE("culling in the orbit view leaves the frame unchanged and drops the hidden spheres", "[render]") {
  // A dense packing seen from above and aside: the front layers hide most of the bed.
  for (const auto& [yaw, pitch] : {std::pair{35.0, 25.0}, std::pair{-60.0, 70.0}}) {
    SyntheticPacking pack(20000, 10);
    FrameInput in = pack.frame(0.5, 0.0);
    ViewOptions v = smallView(480, 360);
    v.view = ViewKind::Orbit;
    v.orbitYaw = yaw;
    v.orbitPitch = pitch;
    v.culling = Culling::Off;
    FrameRenderer reference(v);
    Image ref = reference.render(in);
    v.culling = Culling::On;
    FrameRenderer culled(v);
    FrameTimings t;
    const Image& image = culled.render(in, &t);
    INFO("yaw " << yaw << ", pitch " << pitch << ": submitted " << t.submitted << " of " << pack.x.size());
    CHECK(countDifferent(ref, image) == 0);
    CHECK(t.submitted < pack.x.size() / 2);
  }
}

TEST_CASE("layers and halves frames match their baselines", "[render]") {
  SyntheticPacking pack(3000, 6);
  ViewOptions v;
  v.width = 320;
  v.height = 240;
  FrameRenderer layers(v);
  std::string diff = test::compareWithBaseline(layers.render(pack.frame(1.25, 0.0)), "layers_packing_320x240");
  INFO(diff);
  CHECK(diff.empty());
  v.colour = ColourScheme::Halves;
  v.palette = Palette::ColourBlind;
  FrameRenderer halves(v);
  diff = test::compareWithBaseline(halves.render(pack.frame(1.25, 0.0)), "halves_colorblind_packing_320x240");
  INFO(diff);
  CHECK(diff.empty());
}

TEST_CASE("render benchmark at a small size prints its figures", "[render][benchmark]") {
  BenchOptions o;
  o.spheres = 3000;
  o.frames = 3;
  o.view.width = 320;
  o.view.height = 240;
  BenchResult r = runRenderBench(o);
  std::printf("%s", toText(r).c_str());
  CHECK(r.msPerFrame > 0);
  CHECK(r.encodeMs > 0);
  CHECK(r.pngMs > 0);
  CHECK(r.frames == 3);
}

TEST_CASE("bad sizes and null columns are refused with the value named", "[render]") {
  ViewOptions v = smallView(0, 240);
  CHECK_THROWS_WITH(FrameRenderer(v), Catch::Contains("0x240"));
  TinyScene scene;
  scene.add(0.1, 0.1, 0.05, 0.01f, 0);
  FrameInput in = scene.frame();
  in.spheres.tag = nullptr;
  FrameRenderer renderer(smallView());
  CHECK_THROWS_WITH(renderer.render(in), Catch::Contains("tag"));
}
