#pragma once
/// What `dem run` needs from the renderer: options, and a sink called after every step.
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/world.hpp"
#include "render/options.hpp"

namespace dem::app {

/// Picture and video options of `dem run`.
struct FrameOptions {
  std::string video;      ///< .mp4, .mkv or .ts path, or "-" (MPEG-TS on stdout); empty: no video
  int videoFd = 1;        ///< where "-" writes: dem run moves its own text off stdout first
  std::string framesDir;  ///< PNG frames folder; empty: none
  int every = 1;          ///< PNG: every Nth video frame
  int fps = 30;
  std::string size = "auto";   ///< WxH, or auto: the scene's aspect within 1280x720 (resolveFrameSize)
  std::string color = "auto";  ///< a scheme, or auto: size where the scene measures mixing by size, else layers
  double frameInterval = 0.0;  ///< s of simulated time per frame; 0: the whole run in ~10 s of video
  bool colorBlind = false;
  std::string palette = "standard";  ///< standard|colorblind (same as dem render's --palette)
  std::string view = "front";
  std::string figuresDir;           ///< Fig. 3/4 style PNGs; empty: none
  std::string preset = "veryfast";  ///< x264 preset
  int crf = 23;                     ///< x264 constant rate factor (lower: better, bigger)
  std::string panel = "auto";       ///< plot panel: none|auto|histogram|discharge|speed|surface
  std::string aa = "1";             ///< anti-aliasing: 1, 2, 4, 8 samples per pixel, or edge
};

/// When a run's pictures are due: video and PNG frames every `interval` s of simulated time
/// from the start (default: the whole run in about ten seconds of video), the Fig. 3/4
/// figures at the release and half-way from it to the end (or half-way through the run where
/// nothing is released). The sink draws on it; a run split over processes gathers its grains
/// to rank 0 on it (makeFrameHooks).
struct FrameSchedule {
  FrameSchedule(const FrameOptions& o, const World& w, double until);
  bool frames = false;  ///< video or PNG frames asked for
  double interval = 0.0, next = 0.0;
  std::vector<double> figureTimes;  ///< empty: no figures
  std::size_t nextFigure = 0;
  /// Whether a frame (a figure) is due at time t, half a step early; takeFrame() moves past it.
  bool frameDue(double t, double half) const { return frames && t + half >= next; }
  void takeFrame(double t, double half) {
    while (next <= t + half) next += interval;
  }
  bool figureDue(double t, double half) const {
    return nextFigure < figureTimes.size() && t + half >= figureTimes[nextFigure];
  }
};

/// Receives the world after each step and decides itself when a frame is due.
class FrameHooks {
 public:
  virtual ~FrameHooks() = default;
  virtual void frame(const World& world) = 0;
  /// The run's last state (after the final step, before finish()).
  virtual void last(const World& world) = 0;
  virtual void finish() = 0;
  /// Wall seconds the step loop's thread spent on pictures so far: handing frames to the
  /// frames thread (and waiting for it when two are queued), the figures, the video's end.
  virtual double seconds() const = 0;
  /// Seconds the frames thread spent drawing (with the read-back) and encoding (video and
  /// PNG frames): beside the simulation, so not a part of the step loop's wall time.
  virtual double drawSeconds() const = 0;
  virtual double encodeSeconds() const = 0;
  /// Appends ", drawing X %, encoding Y %" to the summary line.
  virtual void printShares(double wall) const = 0;
  /// Prints the paths it wrote.
  virtual void printOutputs() const = 0;
};

/// Registers --video, --frames, --every, --fps, --size, --color, ... on `run`.
void addFrameOptions(CLI::App& run, FrameOptions& o);
/// Throws naming the first bad picture option, whether or not a picture was asked for, so a
/// run refuses them before it writes anything. The folders that outputs go into must exist or
/// be `outDir`, the run's output folder (created after this check).
void validateFrameOptions(const FrameOptions& o, const std::string& outDir);
/// Whether the options ask for any picture (video, PNG frames or figures).
inline bool wantsPictures(const FrameOptions& o) {
  return !o.video.empty() || !o.framesDir.empty() || !o.figuresDir.empty();
}
/// Replaces a --size of "auto" by the frame the scene's bounds ask for: the front view gets
/// render::autoFrameSize of the bounds' x and y extents (a tall scene fills 720 px of height,
/// a wide one 1280 px of width), the orbit view 1280x720. Any other value is left as it is.
void resolveFrameSize(FrameOptions& o, const World& world);
/// Resolves color = "auto" for the scene: size where it measures mixing by size
/// (output.mixing_by, a segregation scene), else layers.
void resolveColour(FrameOptions& o, const World& world);
/// The view the options describe (after resolveFrameSize); throws naming the first bad option.
render::ViewOptions viewOf(const FrameOptions& o);
/// A sink for the options (validated by validateFrameOptions), or null when no picture was
/// asked for; loads the render plugin only when one was (render_link.cpp).
std::unique_ptr<FrameHooks> makeFrameHooks(const FrameOptions& o, const World& world, double until);
/// The sink itself, in the render plugin (frame_hooks.cpp).
std::unique_ptr<FrameHooks> makeRecorderHooks(const FrameOptions& o, const World& world, double until);

}  // namespace dem::app
