/// Frame hooks: `dem run`'s pictures (in the render plugin, libdem_render.so). A video and PNG frames at a fixed simulated-time
/// interval, and paper-style figures (layers, Fig. 3; halves, Fig. 4) at the release, half-way
/// through the discharge and at the end.
#include "frame_hooks.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <future>
#include <mutex>
#include <optional>
#include <thread>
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

/// Draws and encodes the video's frames on a thread of its own, beside the simulation: the
/// step loop hands it a copy of the world (WorldFrame) and steps on. At most kQueued copies
/// wait; past that the loop waits for the worker, so every frame is kept. The Recorder (its GL
/// context, the encoder) lives and dies on the worker thread. A failure there (a full disk, a
/// viewer gone from a pipe) comes back as the exception of the next add() or of finish().
class FrameWorker {
 public:
  static constexpr std::size_t kQueued = 2;

  explicit FrameWorker(const render::RecorderOptions& ro) {
    std::promise<void> ready;
    std::future<void> started = ready.get_future();
    // The promise moves into the worker: it outlives set_value() whatever this thread does next.
    thread_ = std::thread([this, ro, ready = std::move(ready)]() mutable {
      try {
        recorder_ = std::make_unique<render::Recorder>(ro);
      } catch (...) {
        ready.set_exception(std::current_exception());
        return;
      }
      ready.set_value();
      loop();
    });
    try {
      started.get();
    } catch (...) {
      thread_.join();
      throw;  // the options' or the encoder's error, before the run starts
    }
  }

  /// Without finish(): drops the frames still queued; the Recorder removes its partial video.
  ~FrameWorker() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.clear();
      closing_ = true;
    }
    work_.notify_one();
    thread_.join();
  }

  void add(WorldFrame&& frame) {
    std::unique_lock<std::mutex> lock(mutex_);
    space_.wait(lock, [&] { return queue_.size() < kQueued || error_; });
    if (error_) std::rethrow_exception(error_);
    queue_.push_back(std::move(frame));
    lock.unlock();
    work_.notify_one();
  }

  /// Draws what is queued, closes the video and joins the worker. Idempotent.
  void finish() {
    if (thread_.joinable()) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        finishing_ = closing_ = true;
      }
      work_.notify_one();
      thread_.join();
    }
    if (error_) std::rethrow_exception(error_);
  }

  /// The recorder's totals; complete once finish() returned.
  const render::RecorderStats& stats() const { return stats_; }

 private:
  void loop() {
    for (;;) {
      std::optional<WorldFrame> f;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        work_.wait(lock, [&] { return !queue_.empty() || closing_; });
        if (queue_.empty()) break;  // closing, and everything drawn
        f.emplace(std::move(queue_.front()));
        queue_.pop_front();
      }
      space_.notify_one();
      try {
        recorder_->addFrame(f->input());
      } catch (...) {
        fail();
        break;
      }
    }
    try {
      // error_ first: after fail() finishing_ may still be written by finish(); without an
      // error the loop left under the lock, having seen closing_ (and finishing_) set.
      if (!error_ && finishing_) recorder_->finish();
    } catch (...) { fail(); }
    stats_ = recorder_->stats();
    recorder_.reset();  // not finished: the partial video is removed
  }

  void fail() {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
    queue_.clear();
    space_.notify_all();
  }

  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable work_, space_;
  std::deque<WorldFrame> queue_;
  bool closing_ = false, finishing_ = false;
  std::exception_ptr error_;
  std::unique_ptr<render::Recorder> recorder_;  // the worker's only
  render::RecorderStats stats_;
};

class RecorderHooks final : public FrameHooks {
 public:
  RecorderHooks(const FrameOptions& o, const World& w, double until) : o_(o), schedule_(o, w, until) {
    render::RecorderOptions ro;
    ro.view = viewOf(o);
    view_ = ro.view;
    ro.videoPath = o.video;
    ro.videoFd = o.videoFd;
    ro.framesDir = o.framesDir;
    ro.fps = o.fps;
    ro.crf = o.crf;
    ro.preset = o.preset;
    ro.every = o.every;
    if (schedule_.frames) recorder_ = std::make_unique<FrameWorker>(ro);
    if (!schedule_.figureTimes.empty()) {
      prepareOutputDir(o.figuresDir, false, "--figures");
      render::RecorderOptions fo = ro;
      fo.view.panel = render::PanelKind::None;  // the paper's figures keep to the grains
      fo.videoPath.clear();
      fo.view.colour = render::ColourScheme::Halves;
      fo.view.halvesTime = schedule_.figureTimes.front();
      fo.framesDir = o.figuresDir + "/.halves";
      fo.every = 1;
      halves_ = std::make_unique<render::Recorder>(fo);
    }
  }

  void frame(const World& w) override {
    double t = w.time(), half = 0.5 * w.timeStep().dt;
    if (recorder_ && schedule_.frameDue(t, half)) {
      double s = nowSeconds();
      recorder_->add(WorldFrame(w));
      seconds_ += nowSeconds() - s;
      schedule_.takeFrame(t, half);
    }
    if (halves_ && schedule_.figureDue(t, half)) {
      figure(w);
      ++schedule_.nextFigure;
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

  double drawSeconds() const override {
    if (!recorder_) return 0.0;
    const render::RecorderStats& st = recorder_->stats();
    return (st.total.drawMs + st.total.readbackMs) / 1e3;
  }

  double encodeSeconds() const override {
    if (!recorder_) return 0.0;
    const render::RecorderStats& st = recorder_->stats();
    return (st.total.encodeMs + st.total.pngMs) / 1e3;
  }

  void printShares(double wall) const override {
    if (!recorder_) return;
    std::printf(", drawing %.0f %%, encoding %.0f %%", 100.0 * drawSeconds() / wall, 100.0 * encodeSeconds() / wall);
  }

  void printOutputs() const override {
    if (recorder_) {
      const render::RecorderStats& st = recorder_->stats();
      if (o_.video == "-")
        std::printf("wrote MPEG-TS to standard output (%ld frames, %s)\n", st.frames, st.codec.c_str());
      else if (!o_.video.empty())
        std::printf("wrote %s (%ld frames, %s)\n", o_.video.c_str(), st.frames, st.codec.c_str());
      if (!o_.framesDir.empty()) std::printf("wrote %ld PNG frames in %s\n", st.pngFrames, o_.framesDir.c_str());
    }
    for (const std::string& f : figures_) std::printf("wrote %s\n", f.c_str());
  }

 private:
  void figure(const World& w) {
    double s = nowSeconds();
    const WorldFrame frame(w);
    const render::FrameInput& f = frame.input();
    std::string stamp = fmt::format("t{:06.3f}s", w.time());
    render::ViewOptions layers = view_;
    layers.colour = render::ColourScheme::Layers;
    layers.panel = render::PanelKind::None;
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
  std::unique_ptr<FrameWorker> recorder_;
  std::unique_ptr<render::Recorder> halves_;
  FrameSchedule schedule_;
  double seconds_ = 0.0;
  std::vector<std::string> figures_;
};

}  // namespace

std::unique_ptr<FrameHooks> makeRecorderHooks(const FrameOptions& o, const World& world, double until) {
  return std::make_unique<RecorderHooks>(o, world, until);
}

}  // namespace dem::app
