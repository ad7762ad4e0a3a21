#pragma once
/// What `dem run` drives from its loop: frames to a video and/or numbered PNGs, and the
/// one-shot PNG of a single state.
#include <memory>
#include <string>

#include "render/frame_input.hpp"
#include "render/frame_renderer.hpp"
#include "render/options.hpp"

namespace dem::render {

/// Totals over the frames added so far (ms, wall clock in the calling thread).
struct RecorderStats {
  long frames = 0;     // frames added (each goes to the video)
  long pngFrames = 0;  // PNGs written
  FrameTimings total;  // sums; divide by frames for means
  std::string codec;   // "libx264", or "mpeg4 (libx264 not available)"; empty without video
};

/// Renders each frame it is given to the video (every frame) and to PNGs (every N-th).
/// The constructor validates the options, creates the GL context, opens the video and
/// creates the frames folder; errors are dem::Error naming the option or file.
class Recorder {
 public:
  explicit Recorder(const RecorderOptions& options);
  ~Recorder();  // without finish(): the partial video is removed
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Renders `frame` and writes it out. The first call also compiles the shaders (0.1-0.5 s,
  /// counted in its draw time).
  void addFrame(const FrameInput& frame);
  /// Flushes and closes the video. Idempotent.
  void finish();
  /// Frame count, summed timings, codec.
  const RecorderStats& stats() const;
  /// Path of the PNG for frame index k (frames/frame_000042.png).
  std::string framePath(long k) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Renders one frame to a PNG at `path` (temporary name, then renamed). Halves are split at
/// this frame's x when frame.time is before the halves moment.
void renderPng(const FrameInput& frame, const ViewOptions& options, const std::string& path, int pngLevel = 1);

}  // namespace dem::render
