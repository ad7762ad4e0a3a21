// PNG and MP4 output: decoded back and checked; the recorder's files; colour state; options.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "render/colour.hpp"
#include "render/compose.hpp"
#include "render/options.hpp"
#include "render/overlay.hpp"
#include "render/png_io.hpp"
#include "render/recorder.hpp"
#include "render/video_writer.hpp"
#include "render_test_util.hpp"

using namespace dem::render;
using dem::render::test::TinyScene;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) {
  fs::path dir = fs::path(test::outputDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Image pattern(int w, int h) {
  Image image;
  image.resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = image.at(x, y);
      p[0] = static_cast<std::uint8_t>(x * 7);
      p[1] = static_cast<std::uint8_t>(y * 5);
      p[2] = static_cast<std::uint8_t>((x ^ y) * 3);
      p[3] = 255;
    }
  return image;
}

bool anyTemporary(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string name = e.path().filename().string();
    if (name.find(".tmp") != std::string::npos || name.find(".part") != std::string::npos) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("PNG writer output decodes with the right size and pixels", "[render][png]") {
  fs::path dir = freshDir("png");
  Image image = pattern(67, 45);
  for (int level : {0, 1, 9}) {
    char name[16];
    std::snprintf(name, sizeof name, "p%d.png", level);
    std::string path = (dir / name).string();
    writePng(path, image, level);
    Image back = readPng(path);
    REQUIRE(back.width == 67);
    REQUIRE(back.height == 45);
    CHECK(back.rgba == image.rgba);
  }
  CHECK_FALSE(anyTemporary(dir));
  CHECK_THROWS_WITH(writePng((dir / "missing" / "x.png").string(), image), Catch::Contains("missing/x.png"));
  CHECK_THROWS_WITH(writePng((dir / "bad.png").string(), image, 12), Catch::Contains("12"));
  CHECK_THROWS_AS(readPng((dir / "nope.png").string()), dem::Error);
  CHECK_FALSE(anyTemporary(dir));
}

TEST_CASE("a short video reopens with the right codec, size, frame count and duration", "[render][video]") {
  fs::path dir = freshDir("video");
  const std::string path = (dir / "clip.mp4").string();
  VideoOptions o;
  o.width = 160;
  o.height = 120;
  o.fps = 30;
  std::string codec;
  {
    VideoWriter video(path, o);
    codec = video.codecName();
    for (int k = 0; k < 45; ++k) {
      Image frame = pattern(160, 120);
      for (std::size_t i = 0; i < frame.rgba.size(); i += 4)
        frame.rgba[i] = static_cast<std::uint8_t>(frame.rgba[i] + 4 * k);
      video.addFrame(frame);
    }
    CHECK(fs::exists(path + ".part"));
    CHECK_FALSE(fs::exists(path));
    video.finish();
  }
  REQUIRE(fs::exists(path));
  VideoInfo info = probeVideo(path);
  CHECK(info.codec == (codec == "libx264" ? "h264" : "mpeg4"));
  CHECK(info.pixelFormat == "yuv420p");
  CHECK(info.width == 160);
  CHECK(info.height == 120);
  CHECK(info.frames == 45);
  CHECK(info.durationS == Approx(1.5).margin(0.02));
  CHECK(info.fps == Approx(30).margin(0.01));
  // Colours survive RGB -> yuv420p -> RGB, the right way up: the first frame is the pattern.
  REQUIRE(info.firstFrame.width == 160);
  const Image source = pattern(160, 120);
  for (auto [x, y] : {std::pair{8, 8}, std::pair{150, 10}, std::pair{20, 110}, std::pair{80, 60}}) {
    const std::uint8_t* a = source.at(x, y);
    const std::uint8_t* b = info.firstFrame.at(x, y);
    INFO("pixel " << x << "," << y << ": " << int{a[0]} << "," << int{a[1]} << "," << int{a[2]} << " decoded as "
                  << int{b[0]} << "," << int{b[1]} << "," << int{b[2]});
    for (int c = 0; c < 3; ++c) CHECK(std::abs(int{a[c]} - int{b[c]}) <= 24);  // seen: <= 15
  }
  CHECK_THROWS_WITH(VideoWriter((dir / "odd.mp4").string(), VideoOptions{161, 120, 30, 23, "veryfast"}),
                    Catch::Contains("161x120"));
  CHECK_THROWS_WITH(probeVideo((dir / "none.mp4").string()), Catch::Contains("none.mp4"));
  {
    VideoWriter abandoned((dir / "abandoned.mp4").string(), o);
    abandoned.addFrame(pattern(160, 120));
  }
  CHECK_FALSE(anyTemporary(dir));
  CHECK_FALSE(fs::exists(dir / "abandoned.mp4"));
}

TEST_CASE("Matroska and MPEG-TS follow the extension and decode, a .ts part is playable", "[render][video]") {
  fs::path dir = freshDir("video-containers");
  VideoOptions o;
  o.width = 96;
  o.height = 64;
  for (const char* name : {"clip.mkv", "clip.ts", "clip.MP4"}) {
    const std::string path = (dir / name).string();
    {
      VideoWriter video(path, o);
      for (int k = 0; k < 12; ++k) video.addFrame(pattern(96, 64));
      video.finish();
    }
    INFO(name);
    const VideoInfo info = probeVideo(path);
    CHECK(info.frames == 12);
    CHECK(info.width == 96);
  }
  // MPEG-TS needs no trailer: the partial file of a writer that was never finished decodes up
  // to its last packet (what a SIGKILL leaves; the destructor would remove it, so it is copied).
  {
    const std::string path = (dir / "killed.ts").string();
    VideoWriter video(path, o);
    for (int k = 0; k < 60; ++k) video.addFrame(pattern(96, 64));
    fs::copy_file(path + ".part", dir / "copy.ts");
  }
  CHECK(probeVideo((dir / "copy.ts").string()).frames > 0);
  CHECK_FALSE(anyTemporary(dir));
  CHECK_THROWS_WITH(VideoWriter((dir / "clip.avi").string(), o), Catch::Contains("--video") && Catch::Contains(".avi"));
}

TEST_CASE("the recorder writes a video of every frame and a PNG every N-th", "[render][recorder]") {
  fs::path dir = freshDir("recorder");
  TinyScene scene;
  scene.add(0.1, 0.1, 0.05, 0.02f, 0);
  scene.add(0.3, 0.2, 0.05, 0.02f, 1);
  RecorderOptions o;
  o.view.width = 192;
  o.view.height = 108;
  o.videoPath = (dir / "run.mp4").string();
  o.framesDir = (dir / "frames").string();
  o.every = 3;
  o.fps = 10;
  Recorder recorder(o);
  for (int k = 0; k < 10; ++k) {
    scene.y[0] = 0.1 + 0.01 * k;
    recorder.addFrame(scene.frame(0.1 * k));
  }
  recorder.finish();
  const RecorderStats& s = recorder.stats();
  CHECK(s.frames == 10);
  CHECK(s.pngFrames == 4);  // frames 0, 3, 6, 9
  CHECK(s.total.encodeMs > 0);
  CHECK_FALSE(s.codec.empty());
  for (long k : {0L, 3L, 6L, 9L}) CHECK(fs::exists(recorder.framePath(k)));
  CHECK_FALSE(fs::exists(recorder.framePath(1)));
  CHECK(readPng(recorder.framePath(9)).width == 192);
  CHECK(probeVideo(o.videoPath).frames == 10);
  CHECK_FALSE(anyTemporary(dir));
  CHECK_FALSE(anyTemporary(dir / "frames"));

  const std::string one = (dir / "one.png").string();
  renderPng(scene.frame(), o.view, one);
  CHECK(readPng(one).height == 108);
  RecorderOptions bad = o;
  bad.every = 0;
  CHECK_THROWS_WITH(Recorder(bad), Catch::Contains("--every 0"));
}

TEST_CASE("halves are fixed per id at the moment, age counts from release", "[render][colour]") {
  TinyScene scene;
  scene.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1));
  scene.add(0.2, 0.5, 0.5, 0.01f, 0);  // left
  scene.add(0.8, 0.5, 0.5, 0.01f, 0);  // right
  ViewOptions v;
  v.colour = ColourScheme::Halves;
  v.halvesTime = 1.0;
  Colourer colourer(v);
  std::vector<std::uint32_t> c(2);
  colourer.colour(scene.frame(0.5), c);
  const std::uint32_t left = c[0], right = c[1];
  CHECK(left != right);
  scene.x[0] = 0.9;  // before the moment, colour follows x
  colourer.colour(scene.frame(0.6), c);
  CHECK(c[0] == right);
  scene.x[0] = 0.2;
  colourer.colour(scene.frame(1.0), c);  // fixed here
  scene.x[0] = 0.9;
  scene.x[1] = 0.1;
  colourer.colour(scene.frame(2.0), c);
  CHECK(c[0] == left);
  CHECK(c[1] == right);
  CHECK(colourer.legend(scene.frame(2.0)).categories.size() == 2);

  ViewOptions a;
  a.colour = ColourScheme::Age;
  a.ageMax = 2.0;
  Colourer ages(a);
  FrameInput f = scene.frame(1.0);
  f.releaseTime = 1.0;
  ages.colour(f, c);
  CHECK(c[0] == packRgba(ages.ramp(0.0)));
  f.time = 3.0;
  ages.colour(f, c);
  CHECK(c[0] == packRgba(ages.ramp(1.0)));
  CHECK(ages.legend(f).rampHigh == "2.00 s");

  ViewOptions sp;
  sp.colour = ColourScheme::Speed;
  sp.speedMax = 2.0;
  Colourer speeds(sp);
  scene.vy[0] = -1.0f;
  speeds.colour(scene.frame(), c);
  CHECK(c[1] == packRgba(speeds.ramp(0.0)));
  CHECK(c[0] != c[1]);
}

TEST_CASE("size colours by radius over the frame's range, whatever the two sizes are", "[render][colour]") {
  TinyScene scene;
  scene.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1));
  scene.add(0.2, 0.5, 0.5, 0.004f, 0);
  scene.add(0.5, 0.5, 0.5, 0.008f, 0);
  scene.add(0.8, 0.5, 0.5, 0.006f, 0);
  ViewOptions v;
  v.colour = ColourScheme::Size;
  Colourer sizes(v);
  std::vector<std::uint32_t> c(3);
  sizes.colour(scene.frame(), c);
  CHECK(c[0] == packRgba(sizes.ramp(0.0)));
  CHECK(c[1] == packRgba(sizes.ramp(1.0)));
  // Halfway, to the ramp's 256 steps (the float radii put it on either side of 127.5).
  CHECK((c[2] == packRgba(sizes.ramp(127 / 255.0)) || c[2] == packRgba(sizes.ramp(128 / 255.0))));
  const Legend l = sizes.legend(scene.frame());
  CHECK(l.title == "radius");
  CHECK(l.rampLow == "4.00 mm");
  CHECK(l.rampHigh == "8.00 mm");
  scene.radius.assign(3, 0.005f);  // one size: every grain the low end, nothing divides by zero
  sizes.colour(scene.frame(), c);
  CHECK((c[0] == packRgba(sizes.ramp(0.0)) && c[2] == c[0]));
  CHECK(parseColourScheme("size") == ColourScheme::Size);
}

TEST_CASE("options parse and name the bad value", "[render][options]") {
  int w = 0, h = 0;
  parseSize("1280x720", w, h);
  CHECK((w == 1280 && h == 720));
  CHECK_THROWS_WITH(parseSize("1280x", w, h), Catch::Contains("--size") && Catch::Contains("1280x"));
  CHECK_THROWS_WITH(parseSize("641x480", w, h), Catch::Contains("even"));
  CHECK(parseColourScheme("halves") == ColourScheme::Halves);
  CHECK_THROWS_WITH(parseColourScheme("rainbow"), Catch::Contains("rainbow"));
}

TEST_CASE("the overlay draws text and a legend", "[render][overlay]") {
  Image image;
  image.resize(320, 240);
  std::fill(image.rgba.begin(), image.rgba.end(), std::uint8_t{255});
  CHECK(textWidth("t = 1.000 s", 1) == 11 * 6 - 1);
  Legend legend;
  legend.title = "fill batch";
  legend.categories = {{{255, 0, 0}, "1"}, {{0, 0, 255}, "2"}};
  drawOverlay(image, 1.5, legend);
  int ink = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 100; ++x) ink += image.at(x, y)[0] < 100;
  CHECK(ink > 20);  // the clock's glyphs
  bool red = false;
  for (int y = 0; y < 60; ++y)
    for (int x = 200; x < 320; ++x) red = red || (image.at(x, y)[0] == 255 && image.at(x, y)[1] == 0);
  CHECK(red);  // the first swatch
}

namespace {
// A video of `frames` frames of one colour, w x h at `fps`.
void solidVideo(const std::string& path, int w, int h, int frames, Rgb c, int fps = 30) {
  VideoOptions o{w, h, fps, 23, "veryfast"};
  VideoWriter v(path, o);
  Image f;
  f.resize(w, h);
  for (std::size_t i = 0; i < f.rgba.size(); i += 4) {
    f.rgba[i] = c.r;
    f.rgba[i + 1] = c.g;
    f.rgba[i + 2] = c.b;
    f.rgba[i + 3] = 255;
  }
  for (int k = 0; k < frames; ++k) v.addFrame(f);
  v.finish();
}
bool near(const std::uint8_t* px, Rgb c) {
  return std::abs(int{px[0]} - c.r) <= 24 && std::abs(int{px[1]} - c.g) <= 24 && std::abs(int{px[2]} - c.b) <= 24;
}
}  // namespace

TEST_CASE("dem compose: videos side by side, the shorter holding its last frame, labels drawn", "[render][video]") {
  const fs::path dir = freshDir("compose");
  const std::string a = (dir / "a.mp4").string(), b = (dir / "b.mp4").string(), ab = (dir / "ab.mp4").string();
  const Rgb red{200, 30, 30}, blue{30, 30, 200};
  solidVideo(a, 160, 120, 12, red);
  solidVideo(b, 102, 120, 5, blue);  // not a multiple of swscale's lanes
  const ComposeResult r = composeVideos({a, b}, {"", "blue"}, ab, VideoOptions{});
  CHECK(r.frames == 12);
  CHECK(r.width == 262);
  CHECK(r.height == 120);
  const VideoInfo info = probeVideo(ab);
  CHECK(info.frames == 12);
  CHECK(info.width == 262);
  CHECK(info.height == 120);
  CHECK(info.fps == Approx(30).margin(0.01));
  const Image& f = info.firstFrame;
  CHECK(near(f.at(80, 20), red));
  CHECK(near(f.at(200, 20), blue));
  CHECK(near(f.at(20, 110), red));          // no label on the first tile
  CHECK_FALSE(near(f.at(163, 110), blue));  // the second tile's label box at its bottom left
  // One height and one frame rate, two videos at least, inputs that exist: refused by name,
  // no output left.
  const std::string tall = (dir / "tall.mp4").string(), slow = (dir / "slow.mp4").string();
  solidVideo(tall, 160, 160, 3, red);
  solidVideo(slow, 160, 120, 3, red, 25);
  const std::string out = (dir / "bad.mp4").string();
  CHECK_THROWS_WITH(composeVideos({a, tall}, {}, out, VideoOptions{}),
                    Catch::Contains("tall.mp4") && Catch::Contains("one height"));
  CHECK_THROWS_WITH(composeVideos({a, slow}, {}, out, VideoOptions{}),
                    Catch::Contains("slow.mp4") && Catch::Contains("one frame rate"));
  CHECK_THROWS_WITH(composeVideos({a}, {}, out, VideoOptions{}), Catch::Contains("two videos or more"));
  CHECK_THROWS_WITH(composeVideos({a, (dir / "none.mp4").string()}, {}, out, VideoOptions{}),
                    Catch::Contains("none.mp4"));
  CHECK_THROWS_WITH(composeVideos({a, b}, {"x", "y", "z"}, out, VideoOptions{}), Catch::Contains("--labels"));
  CHECK_FALSE(fs::exists(out));
  CHECK_FALSE(anyTemporary(dir));
}
