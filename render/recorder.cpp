#include "render/recorder.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "core/error.hpp"
#include "render/png_io.hpp"
#include "render/video_writer.hpp"

namespace dem::render {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
}  // namespace

struct Recorder::Impl {
  RecorderOptions options;
  FrameRenderer renderer;
  std::optional<VideoWriter> video;
  RecorderStats stats;

  explicit Impl(const RecorderOptions& o) : options(o), renderer(o.view) {}
};

Recorder::Recorder(const RecorderOptions& o) {
  if (o.every < 1) throw Error("recorder: --every " + std::to_string(o.every) + " must be >= 1");
  if (o.pngLevel < 0 || o.pngLevel > 9)
    throw Error("recorder: PNG level " + std::to_string(o.pngLevel) + " not in 0..9");
  if (!o.videoPath.empty() && (o.view.width % 2 || o.view.height % 2))
    throw Error("recorder: video size " + std::to_string(o.view.width) + "x" + std::to_string(o.view.height) +
                " must be even (yuv420p)");
  if (!o.framesDir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.framesDir, ec);
    if (ec) throw Error("recorder: frames folder " + o.framesDir + ": " + ec.message());
  }
  impl_ = std::make_unique<Impl>(o);
  if (!o.videoPath.empty()) {
    VideoOptions v;
    v.width = o.view.width;
    v.height = o.view.height;
    v.fps = o.fps;
    v.crf = o.crf;
    v.preset = o.preset;
    v.streamFd = o.videoFd;
    impl_->video.emplace(o.videoPath, v);
    impl_->stats.codec = impl_->video->codecName();
  }
}

Recorder::~Recorder() = default;

std::string Recorder::framePath(long k) const {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06ld.png", k);
  return (std::filesystem::path(impl_->options.framesDir) / name).string();
}

void Recorder::addFrame(const FrameInput& frame) {
  Impl& m = *impl_;
  FrameTimings t;
  const Image& image = m.renderer.render(frame, &t);
  if (m.video) {
    auto t0 = Clock::now();
    m.video->addFrame(image);
    t.encodeMs = msSince(t0);
  }
  if (!m.options.framesDir.empty() && m.stats.frames % m.options.every == 0) {
    auto t0 = Clock::now();
    writePng(framePath(m.stats.frames), image, m.options.pngLevel);
    t.pngMs = msSince(t0);
    ++m.stats.pngFrames;
  }
  ++m.stats.frames;
  m.stats.total += t;
}

void Recorder::finish() {
  if (impl_->video) {
    auto t0 = Clock::now();
    impl_->video->finish();
    impl_->stats.total.encodeMs += msSince(t0);
  }
}

const RecorderStats& Recorder::stats() const { return impl_->stats; }

void renderPng(const FrameInput& frame, const ViewOptions& options, const std::string& path, int pngLevel) {
  FrameRenderer renderer(options);
  writePng(path, renderer.render(frame), pngLevel);
}

}  // namespace dem::render
