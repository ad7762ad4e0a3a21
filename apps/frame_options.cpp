/// `dem run`'s picture options: registration, validation and the view they describe. Built
/// into both `dem` (which checks them before writing anything) and the render plugin.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>

#include <fmt/format.h>

#include "core/error.hpp"
#include "frame_hooks.hpp"
#include "run_loop.hpp"

namespace dem::app {

render::ViewOptions viewOf(const FrameOptions& o) {
  render::ViewOptions v;
  v.colour = render::parseColourScheme(o.color, "--color");
  render::parseSize(o.size, v.width, v.height, "--size");
  if (o.palette != "standard" && o.palette != "colorblind")
    throw Error(fmt::format("--palette must be standard or colorblind, got '{}'", o.palette));
  bool colourBlind = o.colorBlind || o.palette == "colorblind";
  v.palette = colourBlind ? render::Palette::ColourBlind : render::Palette::Standard;
  if (o.view == "orbit")
    v.view = render::ViewKind::Orbit;
  else if (o.view != "front")
    throw Error(fmt::format("--view must be front or orbit, got '{}'", o.view));
  v.panel = render::parsePanelKind(o.panel, "--panel");
  render::parseAa(o.aa, v, "--aa");
  return v;
}

void resolveFrameSize(FrameOptions& o, const World& world) {
  if (o.size != "auto") return;
  int width = render::kAutoMaxWidth, height = render::kAutoMaxHeight;
  if (o.view != "orbit") {
    const Eigen::Vector3d extent = world.bounds().sizes();
    render::autoFrameSize(extent.x(), extent.y(), width, height);
  }
  o.size = fmt::format("{}x{}", width, height);
}

void resolveColour(FrameOptions& o, const World& world) {
  if (o.color != "auto") return;
  // Without gravity there are no layers to fall through: the speeds are what changes.
  o.color = world.spec().output.mixingBy == OutputSpec::MixingLabel::Size ? "size"
            : world.spec().simulation.gravity.isZero(0.0)                 ? "speed"
                                                                          : "layers";
}

void addFrameOptions(CLI::App& run, FrameOptions& o) {
  run.add_option(
      "--video", o.video,
      "Write an H.264 video of the run, streamed as it runs: PATH.mp4, .mkv or .ts (the container follows the "
      "extension), or - for MPEG-TS on standard output (dem run ... --video - | ffplay -); the run's own lines "
      "then go to stderr");
  run.add_option("--frames", o.framesDir, "Write PNG frames into this folder");
  run.add_option("--every", o.every, "PNG frames: keep every Nth video frame");
  run.add_option("--fps", o.fps, "Video frames per second");
  run.add_option(
      "--size", o.size,
      "Frame size WxH (even numbers), or auto (default): the scene's aspect within 1280x720, so a tall scene "
      "fills the height (front view; orbit: 1280x720)");
  run.add_option("--color", o.color,
                 "Colour scheme: layers|halves|speed|age|size, or auto (default): size where the scene sets "
                 "output.mixing_by = \"size\", speed where it has no gravity, else layers");
  run.add_flag("--colorblind", o.colorBlind, "Colour-blind safe palette (Okabe-Ito, viridis)");
  run.add_option("--palette", o.palette, "standard|colorblind (as dem render; --colorblind is the same)");
  run.add_option("--view", o.view, "Camera: front (orthographic, the paper's view) or orbit");
  run.add_option(
      "--frame-interval", o.frameInterval,
      "Simulated seconds between frames (0: ~10 s of video; with --realtime, 1/fps: the video plays in real time)");
  run.add_option("--preset", o.preset, "x264 preset (ultrafast .. veryslow; default veryfast)");
  run.add_option("--crf", o.crf, "x264 quality, 0..51 (lower: better and bigger; default 23)");
  run.add_option("--panel", o.panel,
                 "Plot panel at the bottom right of the video and PNG frames: none, auto (default: histogram when the "
                 "scene has [output] histogram, else discharge when it has an outlet, else surface when it samples its "
                 "surface, else speed when it has no gravity, else none), histogram (grains per x-bin against the "
                 "binomial), discharge (grains out against time), speed (mean speed against time) or surface (the free "
                 "surface's angle against time; a drum's Froude number in the title)");
  run.add_option("--aa", o.aa, render::kAaHelp);
  run.add_option("--figures", o.figuresDir, "Write Fig. 3 (layers) and Fig. 4 (halves) style PNGs into this folder");
}

void validateFrameOptions(const FrameOptions& o, const std::string& outDir) {
  viewOf(o);
  if (o.fps < 1 || o.fps > 240) throw Error(fmt::format("--fps must be in 1..240, got {}", o.fps));
  if (o.every < 1) throw Error(fmt::format("--every must be >= 1, got {}", o.every));
  if (!(o.frameInterval >= 0.0)) throw Error(fmt::format("--frame-interval must be >= 0, got {}", o.frameInterval));
  if (o.crf < 0 || o.crf > 51) throw Error(fmt::format("--crf must be in 0..51, got {}", o.crf));
  static const char* const kPresets[] = {"ultrafast", "superfast", "veryfast", "faster",   "fast",
                                         "medium",    "slow",      "slower",   "veryslow", "placebo"};
  if (std::find(std::begin(kPresets), std::end(kPresets), o.preset) == std::end(kPresets))
    throw Error(fmt::format("--preset must be an x264 preset (ultrafast .. veryslow, placebo), got '{}'", o.preset));
  // The folders the outputs go into must exist, or be the run's output folder (created next);
  // --frames and --figures are folders made later (their parent is checked here).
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
  // The video is one file: where its folder is there already, check it as dem accuracy checks
  // --csv (the folder writable by a real probe, the path not a folder), before any step runs.
  if (!o.video.empty()) render::videoMuxer(o.video, "--video");
  if (o.video == "-" && isatty(STDOUT_FILENO))
    throw Error("--video -: standard output is a terminal; pipe it (--video - | ffplay -) or redirect it to a file");
  if (!o.video.empty() && o.video != "-" && (outDir.empty() || normal(o.video).parent_path() != normal(outDir)))
    checkOutputFile(o.video, "--video");
  parentExists("--frames", o.framesDir);
  parentExists("--figures", o.figuresDir);
}

FrameSchedule::FrameSchedule(const FrameOptions& o, const World& w, double until) {
  frames = !o.video.empty() || !o.framesDir.empty();
  interval = o.frameInterval > 0.0 ? o.frameInterval : std::max(w.timeStep().dt, (until - w.time()) / (10.0 * o.fps));
  next = w.time();
  if (!o.figuresDir.empty()) {
    const double release = w.releaseTime();
    if (std::isfinite(release) && release < until)
      figureTimes = {release, 0.5 * (release + until)};
    else
      figureTimes = {0.5 * (w.time() + until)};
  }
}

}  // namespace dem::app
