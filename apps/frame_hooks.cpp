/// Frame hooks: `dem run`'s pictures. A video and PNG frames at a fixed simulated-time
/// interval, and paper-style figures (layers, Fig. 3; halves, Fig. 4) at the release, half-way
/// through the discharge and at the end.
#include "frame_hooks.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <fmt/format.h>

#include "core/error.hpp"
#include "render/recorder.hpp"
#include "run_loop.hpp"
#include "world_frame.hpp"

namespace dem::app {

namespace {

// The view the options describe; throws naming the first bad option.
render::ViewOptions viewOf(const FrameOptions& o) {
  render::ViewOptions v;
  v.colour = render::parseColourScheme(o.color, "--color");
  render::parseSize(o.size, v.width, v.height, "--size");
  if (o.palette != "standard" && o.palette != "colorblind")
    throw Error(fmt::format("--palette must be standard or colorblind, got '{}'", o.palette));
  bool colourBlind = o.colorBlind || o.palette == "colorblind";
  v.palette = colourBlind ? render::Palette::ColourBlind : render::Palette::Standard;
  if (o.view == "orbit") v.view = render::ViewKind::Orbit;
  else if (o.view != "front") throw Error(fmt::format("--view must be front or orbit, got '{}'", o.view));
  return v;
}

class RecorderHooks final : public FrameHooks {
 public:
  RecorderHooks(const FrameOptions& o, const World& w, double until) : o_(o) {
    render::RecorderOptions ro;
    ro.view = viewOf(o);
    view_ = ro.view;
    ro.videoPath = o.video;
    ro.framesDir = o.framesDir;
    ro.fps = o.fps;
    ro.crf = o.crf;
    ro.preset = o.preset;
    ro.every = o.every;
    // Default: the whole run in about ten seconds of video.
    interval_ = o.frameInterval > 0.0 ? o.frameInterval : std::max(w.timeStep().dt, (until - w.time()) / (10.0 * o.fps));
    next_ = w.time();
    if (!o.video.empty() || !o.framesDir.empty()) recorder_ = std::make_unique<render::Recorder>(ro);
    if (!o.figuresDir.empty()) {
      prepareOutputDir(o.figuresDir, false, "--figures");
      double release = w.releaseTime();
      if (std::isfinite(release) && release < until) {
        figureTimes_ = {release, 0.5 * (release + until)};
      } else {
        figureTimes_ = {0.5 * (w.time() + until)};
      }
      render::RecorderOptions fo = ro;
      fo.videoPath.clear();
      fo.view.colour = render::ColourScheme::Halves;
      fo.view.halvesTime = figureTimes_.front();
      fo.framesDir = o.figuresDir + "/.halves";
      fo.every = 1;
      halves_ = std::make_unique<render::Recorder>(fo);
    }
  }

  void frame(const World& w) override {
    double t = w.time(), half = 0.5 * w.timeStep().dt;
    if (recorder_ && t + half >= next_) {
      double s = nowSeconds();
      recorder_->addFrame(frameOf(w));
      seconds_ += nowSeconds() - s;
      while (next_ <= t + half) next_ += interval_;
    }
    if (halves_ && nextFigure_ < figureTimes_.size() && t + half >= figureTimes_[nextFigure_]) {
      figure(w);
      ++nextFigure_;
    }
  }

  void finish() override {
    double s = nowSeconds();
    if (recorder_) recorder_->finish();
    seconds_ += nowSeconds() - s;
  }

  // Called after the last step, before finish().
  void last(const World& w) override {
    if (halves_) {
      figure(w);
      halves_->finish();
      std::error_code ec;
      std::filesystem::remove_all(o_.figuresDir + "/.halves", ec);
    }
  }

  double seconds() const override { return seconds_; }

  void printShares(double wall) const override {
    if (!recorder_) return;
    const render::RecorderStats& st = recorder_->stats();
    double draw = (st.total.drawMs + st.total.readbackMs) / 1e3, enc = st.total.encodeMs / 1e3 + st.total.pngMs / 1e3;
    std::printf(", drawing %.0f %%, encoding %.0f %%", 100.0 * draw / wall, 100.0 * enc / wall);
  }

  void printOutputs() const override {
    if (recorder_) {
      const render::RecorderStats& st = recorder_->stats();
      if (!o_.video.empty()) std::printf("wrote %s (%ld frames, %s)\n", o_.video.c_str(), st.frames, st.codec.c_str());
      if (!o_.framesDir.empty()) std::printf("wrote %ld PNG frames in %s\n", st.pngFrames, o_.framesDir.c_str());
    }
    for (const std::string& f : figures_) std::printf("wrote %s\n", f.c_str());
  }

 private:
  void figure(const World& w) {
    double s = nowSeconds();
    render::FrameInput f = frameOf(w);
    std::string stamp = fmt::format("t{:06.3f}s", w.time());
    render::ViewOptions layers = view_;
    layers.colour = render::ColourScheme::Layers;
    std::string a = fmt::format("{}/fig3_layers_{}.png", o_.figuresDir, stamp);
    render::renderPng(f, layers, a);
    figures_.push_back(a);
    halves_->addFrame(f);
    std::string b = fmt::format("{}/fig4_halves_{}.png", o_.figuresDir, stamp);
    std::filesystem::rename(halves_->framePath(halves_->stats().frames - 1), b);
    figures_.push_back(b);
    seconds_ += nowSeconds() - s;
  }

  FrameOptions o_;
  render::ViewOptions view_;
  std::unique_ptr<render::Recorder> recorder_, halves_;
  double interval_ = 0.0, next_ = 0.0, seconds_ = 0.0;
  std::vector<double> figureTimes_;
  std::size_t nextFigure_ = 0;
  std::vector<std::string> figures_;
};

}  // namespace

void addFrameOptions(CLI::App& run, FrameOptions& o) {
  run.add_option("--video", o.video, "Write an H.264 MP4 of the run (streamed, no temporary images)");
  run.add_option("--frames", o.framesDir, "Write PNG frames into this folder");
  run.add_option("--every", o.every, "PNG frames: keep every Nth video frame");
  run.add_option("--fps", o.fps, "Video frames per second");
  run.add_option("--size", o.size, "Frame size WxH (even numbers)");
  run.add_option("--color", o.color, "Colour scheme: layers|halves|speed|age");
  run.add_flag("--colorblind", o.colorBlind, "Colour-blind safe palette (Okabe-Ito, viridis)");
  run.add_option("--palette", o.palette, "standard|colorblind (as dem render; --colorblind is the same)");
  run.add_option("--view", o.view, "Camera: front (orthographic, the paper's view) or orbit");
  run.add_option("--frame-interval", o.frameInterval, "Simulated seconds between frames (0: ~10 s of video)");
  run.add_option("--preset", o.preset, "x264 preset (ultrafast .. veryslow; default veryfast)");
  run.add_option("--crf", o.crf, "x264 quality, 0..51 (lower: better and bigger; default 23)");
  run.add_option("--figures", o.figuresDir, "Write Fig. 3 (layers) and Fig. 4 (halves) style PNGs into this folder");
}

void validateFrameOptions(const FrameOptions& o, const std::string& outDir) {
  viewOf(o);
  if (o.fps < 1 || o.fps > 240) throw Error(fmt::format("--fps must be in 1..240, got {}", o.fps));
  if (o.every < 1) throw Error(fmt::format("--every must be >= 1, got {}", o.every));
  if (!(o.frameInterval >= 0.0)) throw Error(fmt::format("--frame-interval must be >= 0, got {}", o.frameInterval));
  if (o.crf < 0 || o.crf > 51) throw Error(fmt::format("--crf must be in 0..51, got {}", o.crf));
  static const char* const kPresets[] = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                         "medium",    "slow",      "slower",   "veryslow", "placebo"};
  if (std::find(std::begin(kPresets), std::end(kPresets), o.preset) == std::end(kPresets))
    throw Error(fmt::format("--preset must be an x264 preset (ultrafast .. veryslow, placebo), got '{}'", o.preset));
  // The folders the outputs go into must exist, or be the run's output folder (created next).
  namespace fs = std::filesystem;
  auto normal = [](const std::string& s) {
    fs::path p = fs::path(s).lexically_normal();
    return p.has_filename() ? p : p.parent_path();  // "x/frames/" is the folder x/frames
  };
  auto parentExists = [&](const std::string& option, const std::string& path) {
    if (path.empty()) return;
    fs::path parent = normal(path).parent_path();
    if (!outDir.empty() && parent == normal(outDir)) return;
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
      throw Error(fmt::format("{} {}: folder '{}' does not exist", option, path, parent.string()));
  };
  parentExists("--video", o.video);
  parentExists("--frames", o.framesDir);
  parentExists("--figures", o.figuresDir);
}

std::unique_ptr<FrameHooks> makeFrameHooks(const FrameOptions& o, const World& world, double until) {
  if (o.video.empty() && o.framesDir.empty() && o.figuresDir.empty()) return nullptr;
  return std::make_unique<RecorderHooks>(o, world, until);
}

}  // namespace dem::app
