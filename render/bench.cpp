#include "render/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <unistd.h>

#include "render/frame_renderer.hpp"
#include "render/png_io.hpp"
#include "render/video_writer.hpp"

namespace dem::render {

namespace {

constexpr double kDiameter = 0.01;  // m, the paper's grains

// Deterministic jitter in [-1, 1).
double hashUnit(std::uint64_t k) {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdULL;
  k ^= k >> 33;
  k *= 0xc4ceb9fe1a85ec53ULL;
  k ^= k >> 33;
  return static_cast<double>(k >> 11) / static_cast<double>(1ULL << 52) - 1.0;
}

Prism lozenge(double cx, double cy, double half) {
  Prism p;
  p.polygon = {{cx, cy - half}, {cx + half, cy}, {cx, cy + half}, {cx - half, cy}};
  return p;
}

bool insideLozenge(double x, double y, double cx, double cy, double half) {
  return std::abs(x - cx) + std::abs(y - cy) < half;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace

SyntheticPacking::SyntheticPacking(std::size_t n, int depthLayers) {
  const double d = kDiameter, r = d / 2;
  const int nzl = std::max(1, depthLayers);
  const double rowH = d * std::sqrt(3.0) / 2, layerZ = d * std::sqrt(2.0 / 3.0);
  const double perLayer = static_cast<double>(n) / nzl;
  const int ny = std::max(1, static_cast<int>(std::ceil(std::sqrt(perLayer / 0.541))));
  const int nx = std::max(1, static_cast<int>(std::ceil(perLayer / ny)));
  const double width = (nx + 0.5) * d + d / 3, height = ny * rowH / 0.95 + d, depth = (nzl - 1) * layerZ + d + d / 3;
  // Three lozenge pipes of half-diagonal 3 d in the lower half; sites inside them are skipped.
  const double ph = 3 * d;
  const double pipes[3][2] = {{width * 0.25, height * 0.3}, {width * 0.75, height * 0.3}, {width * 0.5, height * 0.5}};
  x.reserve(n);
  for (int row = 0; x.size() < n; ++row) {
    for (int layer = 0; layer < nzl && x.size() < n; ++layer) {
      const double abc = layer % 3;  // ABC stacking offsets
      for (int col = 0; col < nx && x.size() < n; ++col) {
        std::uint64_t key = (static_cast<std::uint64_t>(row) * 4099 + layer) * 8191 + col;
        double px = r + col * d + (row % 2) * r + abc * d / 3 + 0.03 * d * hashUnit(3 * key);
        double py = r + row * rowH + abc * rowH / 3 + 0.03 * d * hashUnit(3 * key + 1);
        double pz = r + layer * layerZ + 0.03 * d * hashUnit(3 * key + 2);
        bool blocked = false;
        for (const auto& p : pipes) blocked = blocked || insideLozenge(px, py, p[0], p[1], ph + r);
        if (blocked) continue;
        x.push_back(px);
        y.push_back(py);
        z.push_back(pz);
      }
    }
  }
  const std::size_t count = x.size();
  radius.assign(count, static_cast<float>(r));
  tag.resize(count);
  id.resize(count);
  vx.resize(count);
  vy.resize(count);
  vz.resize(count);
  const double top = y.empty() ? 1.0 : y.back() + r;
  for (std::size_t i = 0; i < count; ++i) {
    tag[i] = static_cast<std::int16_t>(std::min(batches - 1, static_cast<int>(y[i] / top * batches)));
    id[i] = static_cast<std::uint32_t>(i);
    vx[i] = static_cast<float>(0.05 * hashUnit(7 * i));
    vy[i] = static_cast<float>(-0.8 * (0.5 + 0.5 * hashUnit(7 * i + 1)));
    vz[i] = 0;
  }
  bounds = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(width, std::max(height, top), depth));
  auto plane = [&](const char* name, Eigen::Vector3d p, Eigen::Vector3d nrm) {
    Wall w;
    w.name = name;
    Plane pl;
    pl.point = p;
    pl.normal = nrm;
    w.shape = pl;
    walls.push_back(w);
  };
  plane("left", {0, 0, 0}, {1, 0, 0});
  plane("right", {width, 0, 0}, {-1, 0, 0});
  plane("bottom", {0, 0, 0}, {0, 1, 0});
  plane("back", {0, 0, 0}, {0, 0, 1});
  plane("front", {0, 0, depth}, {0, 0, -1});
  for (const auto& p : pipes) {
    Wall w;
    w.name = "pipe";
    w.shape = lozenge(p[0], p[1], ph);
    walls.push_back(w);
  }
}

FrameInput SyntheticPacking::frame(double time, double drop) {
  shiftedY_.resize(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) shiftedY_[i] = y[i] - drop;
  FrameInput f;
  f.spheres = {x.data(),  shiftedY_.data(), z.data(),  radius.data(), tag.data(),
               id.data(), vx.data(),        vy.data(), vz.data(),     x.size()};
  f.walls = walls;
  f.bounds = bounds;
  f.time = time;
  f.releaseTime = 0;
  f.batches = batches;
  return f;
}

BenchResult runRenderBench(const BenchOptions& o) {
  using Clock = std::chrono::steady_clock;
  SyntheticPacking pack(o.spheres, o.depthLayers);
  if (!o.walls) pack.walls.clear();
  FrameRenderer renderer(o.view);
  const std::string stem =
      (std::filesystem::temp_directory_path() / ("dem-bench-render-" + std::to_string(::getpid()))).string();
  std::optional<VideoWriter> video;
  BenchResult r;
  if (o.video) {
    VideoOptions v;
    v.width = o.view.width;
    v.height = o.view.height;
    v.preset = o.preset;
    video.emplace(stem + ".mp4", v);
    r.codec = video->codecName();
  }
  std::vector<double> frame, cull, prep, draw, readback, overlay, encode, png, submitted;
  for (int k = 0; k <= o.frames; ++k) {
    // Falling 0.2 d per frame keeps the encoder honest (static frames encode as skips).
    FrameInput in = pack.frame(k / 30.0, 0.2 * kDiameter * k);
    FrameTimings t;
    auto t0 = Clock::now();
    const Image& image = renderer.render(in, &t);
    if (video) {
      auto te = Clock::now();
      video->addFrame(image);
      t.encodeMs = std::chrono::duration<double, std::milli>(Clock::now() - te).count();
    }
    if (o.png) {
      auto tp = Clock::now();
      writePng(stem + ".png", image, o.pngLevel);
      t.pngMs = std::chrono::duration<double, std::milli>(Clock::now() - tp).count();
    }
    if (k == o.frames && !o.savePath.empty()) writePng(o.savePath, image, o.pngLevel);
    if (k == 0) {
      r.warmupMs = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      continue;
    }
    frame.push_back(t.frameMs());
    prep.push_back(t.prepMs);
    cull.push_back(t.cullMs);
    draw.push_back(t.drawMs);
    readback.push_back(t.readbackMs);
    overlay.push_back(t.overlayMs);
    encode.push_back(t.encodeMs);
    png.push_back(t.pngMs);
    submitted.push_back(static_cast<double>(t.submitted));
  }
  if (video) {
    video->finish();
    std::filesystem::remove(stem + ".mp4");
  }
  if (o.png) std::filesystem::remove(stem + ".png");
  r.spheres = pack.x.size();
  r.width = o.view.width;
  r.height = o.view.height;
  r.frames = o.frames;
  r.msPerFrame = median(frame);
  r.minMsPerFrame = frame.empty() ? 0 : *std::min_element(frame.begin(), frame.end());
  r.prepMs = median(prep);
  r.cullMs = median(cull);
  r.drawMs = median(draw);
  r.readbackMs = median(readback);
  r.overlayMs = median(overlay);
  r.encodeMs = median(encode);
  r.pngMs = median(png);
  r.submitted = median(submitted);
  r.path = renderer.lastPath();
  r.gl = renderer.glDescription();
  r.depth = o.view.depth == DepthMode::Exact ? "exact" : "flat";
  r.culling = o.view.culling == Culling::On ? "on" : "off";
  r.view = o.view.view == ViewKind::Orbit ? "orbit" : "front";
  r.aa = o.view.edgeAa ? "edge" : std::to_string(o.view.aa);
  r.samples = renderer.samples();
  return r;
}

std::string toJson(const BenchResult& r) {
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      "{\"spheres\": %zu, \"width\": %d, \"height\": %d, \"frames\": %d, \"statistic\": \"median\", "
      "\"ms_per_frame\": %.2f, \"min_ms_per_frame\": %.2f, \"prep_ms\": %.2f, \"cull_ms\": %.2f, \"draw_ms\": %.2f, "
      "\"readback_ms\": %.2f, \"overlay_ms\": %.2f, \"encode_ms\": %.2f, \"png_ms\": %.2f, "
      "\"warmup_ms\": %.1f, \"submitted\": %.0f, \"path\": \"%s\", \"depth\": \"%s\", "
      "\"culling\": \"%s\", \"view\": \"%s\", \"aa\": \"%s\", \"samples\": %d, \"codec\": \"%s\", \"gl\": \"%s\"}",
      r.spheres, r.width, r.height, r.frames, r.msPerFrame, r.minMsPerFrame, r.prepMs, r.cullMs, r.drawMs, r.readbackMs,
      r.overlayMs, r.encodeMs, r.pngMs, r.warmupMs, r.submitted, r.path.c_str(), r.depth.c_str(), r.culling.c_str(),
      r.view.c_str(), r.aa.c_str(), r.samples, r.codec.c_str(), r.gl.c_str());
  return buf;
}

std::string toText(const BenchResult& r) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "render bench: %zu spheres, %dx%d, %d frames after 1 warm-up (%.0f ms), medians\n"
                "  ms_per_frame %.2f (min %.2f) = prep %.2f (cull %.2f) + draw %.2f + readback %.2f + overlay %.2f\n"
                "  encode_ms %.2f (%s)  png_ms %.2f\n"
                "  submitted %.0f of %zu (culling %s), path %s, depth %s, aa %s (%d samples)\n  %s\n",
                r.spheres, r.width, r.height, r.frames, r.warmupMs, r.msPerFrame, r.minMsPerFrame, r.prepMs, r.cullMs,
                r.drawMs, r.readbackMs, r.overlayMs, r.encodeMs, r.codec.empty() ? "off" : r.codec.c_str(), r.pngMs,
                r.submitted, r.spheres, r.culling.c_str(), r.path.c_str(), r.depth.c_str(), r.aa.c_str(), r.samples,
                r.gl.c_str());
  return buf;
}

}  // namespace dem::render
