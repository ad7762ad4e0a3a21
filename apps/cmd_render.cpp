/// `dem render` and `dem bench render`, plus the view flags `dem run` shares. The flags are
/// parsed and checked here; the drawing runs in the render plugin (render_plugin.hpp).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "core/error.hpp"
#include "render/bench.hpp"
#include "render/options.hpp"
#include "render_plugin.hpp"

namespace dem::app {

namespace {

// Flag values kept until the callback turns them into ViewOptions.
struct ViewFlags {
  std::string size = "1280x720";
  std::string colour = "layers";
  std::string palette = "standard";
  std::string view = "front";
  std::string depth = "exact";
  std::string path = "auto";
  std::string cull = "on";
  bool noOverlay = false;
  double halvesAt = -1;
  std::string panel = "none";
  std::string aa = "1";
};

template <class E>
E pick(const std::string& option, const std::string& value, std::initializer_list<std::pair<const char*, E>> choices) {
  std::string names;
  for (const auto& [name, e] : choices) {
    if (value == name) return e;
    names += names.empty() ? name : std::string("|") + name;
  }
  throw Error(option + ": '" + value + "' is not one of " + names);
}

}  // namespace

/// Registers the view flags on `cmd`; `apply` turns them into options (throws dem::Error).
/// Shared by `dem bench render` and, once wired, `dem run --video/--frames` and `dem render`.
std::function<render::ViewOptions()> addViewOptions(CLI::App& cmd) {
  auto flags = std::make_shared<ViewFlags>();
  cmd.add_option("--size", flags->size, "Frame size WxH, even (default 1280x720)");
  cmd.add_option("--color", flags->colour, "Colour by layers|halves|speed|age|size (default layers)");
  cmd.add_option("--palette", flags->palette, "standard|colorblind (Okabe-Ito, viridis)");
  cmd.add_option("--halves-at", flags->halvesAt, "Time (s) at which left/right halves are fixed (default: release)");
  cmd.add_option("--view", flags->view, "front (orthographic, paper figures) | orbit (perspective)");
  cmd.add_option("--depth", flags->depth, "exact (ray-cast) | flat (faster, disks at the front point)");
  cmd.add_option("--sphere-path", flags->path, "auto|points|quads");
  cmd.add_option("--cull", flags->cull, "on|off: drop hidden spheres on the CPU (front and orbit views)");
  cmd.add_flag("--no-overlay", flags->noOverlay, "No time or legend");
  cmd.add_option(
      "--panel", flags->panel,
      "Plot panel, bottom right: none (default) | auto | histogram | discharge | speed | surface (see dem run "
      "--help)");
  cmd.add_option("--aa", flags->aa, render::kAaHelp);
  return [flags]() {
    render::ViewOptions v;
    render::parseSize(flags->size, v.width, v.height, "--size");
    v.colour = render::parseColourScheme(flags->colour, "--color");
    v.palette =
        pick<render::Palette>("--palette", flags->palette,
                              {{"standard", render::Palette::Standard}, {"colorblind", render::Palette::ColourBlind}});
    v.view = pick<render::ViewKind>("--view", flags->view,
                                    {{"front", render::ViewKind::Front}, {"orbit", render::ViewKind::Orbit}});
    v.depth = pick<render::DepthMode>("--depth", flags->depth,
                                      {{"exact", render::DepthMode::Exact}, {"flat", render::DepthMode::Flat}});
    v.path = pick<render::SpherePath>("--sphere-path", flags->path,
                                      {{"auto", render::SpherePath::Auto},
                                       {"points", render::SpherePath::Points},
                                       {"quads", render::SpherePath::Quads}});
    v.culling =
        pick<render::Culling>("--cull", flags->cull, {{"on", render::Culling::On}, {"off", render::Culling::Off}});
    v.overlay = flags->noOverlay ? render::Overlay::Off : render::Overlay::On;
    if (flags->halvesAt >= 0) v.halvesTime = flags->halvesAt;
    v.panel = render::parsePanelKind(flags->panel, "--panel");
    render::parseAa(flags->aa, v, "--aa");
    return v;
  };
}

void addComposeCommand(CLI::App& app);

void addRenderCommands(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("render", "Render a checkpoint to one PNG (front view by default)");
  auto checkpoint = std::make_shared<std::string>();
  auto png = std::make_shared<std::string>();
  auto level = std::make_shared<int>(6);
  cmd->add_option("checkpoint", *checkpoint, "Checkpoint written by dem run")->required();
  cmd->add_option("--png", *png, "PNG file to write")->required();
  cmd->add_option("--png-level", *level, "zlib level 0..9 (default 6)");
  auto view = addViewOptions(*cmd);
  cmd->callback([=]() {
    render::ViewOptions v = view();
    renderPlugin().renderCheckpoint(*checkpoint, v, *png, *level);
  });
  addComposeCommand(app);
}

void addComposeCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "compose", "Videos side by side in one (an A/B comparison): dem compose A.mp4 B.mp4 --out AB.mp4");
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto labels = std::make_shared<std::string>();
  auto preset = std::make_shared<std::string>("veryfast");
  auto crf = std::make_shared<int>(23);
  cmd->add_option("videos", *inputs, "Two videos or more, of one height and frame rate, left to right")->required();
  cmd->add_option("--out", *out, "The video to write (.mp4, .mkv, .ts; - streams MPEG-TS to stdout)")->required();
  cmd->add_option("--labels", *labels, "Comma-separated labels, one per video, drawn at each tile's bottom left");
  cmd->add_option("--preset", *preset, "x264 preset (default veryfast)");
  cmd->add_option("--crf", *crf, "x264 CRF 0..51 (default 23)");
  cmd->callback([=]() {
    if (*crf < 0 || *crf > 51) throw Error("--crf: " + std::to_string(*crf) + " must be in 0..51");
    std::vector<std::string> names;
    if (!labels->empty()) {
      std::size_t from = 0;
      for (;;) {
        const std::size_t comma = labels->find(',', from);
        names.push_back(labels->substr(from, comma == std::string::npos ? std::string::npos : comma - from));
        if (comma == std::string::npos) break;
        from = comma + 1;
      }
    }
    renderPlugin().composeVideos(*inputs, names, *out, *preset, *crf);
  });
}

void addBenchRenderCommands(CLI::App& bench) {
  CLI::App* cmd = bench.add_subcommand("render", "Render a synthetic dense packing: ms per frame, encode, PNG");
  auto opts = std::make_shared<render::BenchOptions>();
  auto json = std::make_shared<bool>(false);
  auto noVideo = std::make_shared<bool>(false);
  auto noPng = std::make_shared<bool>(false);
  cmd->add_option("--spheres", opts->spheres, "Number of spheres (default 100000)");
  cmd->add_option("--frames", opts->frames, "Measured frames after one warm-up (default 10)");
  cmd->add_option("--layers", opts->depthLayers, "Close-packed layers in depth (default 10)");
  cmd->add_option("--preset", opts->preset, "x264 preset (default veryfast)");
  cmd->add_option("--png-level", opts->pngLevel, "zlib level 0..9 (default 1)");
  cmd->add_option("--save", opts->savePath, "Also write the last frame to this PNG");
  cmd->add_flag("--no-video", *noVideo, "Skip encoding");
  cmd->add_flag("--no-png", *noPng, "Skip PNG writing");
  cmd->add_flag("--json", *json, "One JSON object instead of text");
  auto noWalls = std::make_shared<bool>(false);
  cmd->add_flag("--no-walls", *noWalls, "Leave out the chamber walls and pipes");
  auto view = addViewOptions(*cmd);
  cmd->callback([=]() {
    render::BenchOptions o = *opts;
    o.view = view();
    if (o.frames < 1) throw Error("--frames: " + std::to_string(o.frames) + " must be >= 1");
    if (o.spheres < 1) throw Error("--spheres: must be >= 1");
    o.video = !*noVideo;
    o.png = !*noPng;
    o.walls = !*noWalls;
    renderPlugin().benchRender(o, *json);
  });
}

}  // namespace dem::app
