/// The render plugin's entry point (libdem_render.so): the picture code of `dem run`, `dem
/// render` and `dem bench render` behind one table (render_plugin.hpp).
#include "render_plugin.hpp"

#include <cstdio>

#include "core/world.hpp"
#include "render/compose.hpp"
#include "render/recorder.hpp"
#include "world_frame.hpp"

namespace dem::app {
namespace {

FrameHooks* makeHooks(const FrameOptions& o, const World& world, double until) {
  return makeRecorderHooks(o, world, until).release();
}

void renderCheckpoint(const std::string& checkpoint, const render::ViewOptions& view, const std::string& png,
                      int level) {
  World world = World::readCheckpoint(checkpoint);
  render::renderPng(WorldFrame(world).input(), view, png, level);
  std::printf("wrote %s (%zu grains, t = %.4f s)\n", png.c_str(), world.particles().size(), world.time());
}

void benchRender(const render::BenchOptions& o, bool json) {
  render::BenchResult r = render::runRenderBench(o);
  std::fputs((json ? render::toJson(r) + "\n" : render::toText(r)).c_str(), stdout);
}

void composeVideos(const std::vector<std::string>& inputs, const std::vector<std::string>& labels,
                   const std::string& output, const std::string& preset, int crf) {
  render::VideoOptions o;
  o.preset = preset;
  o.crf = crf;
  // A stream on standard output carries the video alone: the report goes to stderr then.
  const render::ComposeResult r = render::composeVideos(inputs, labels, output, o);
  std::fprintf(output == "-" ? stderr : stdout, "wrote %s: %ld frames, %dx%d at %g frames/s (%s)\n", output.c_str(),
               r.frames, r.width, r.height, r.fps, r.codec.c_str());
}

constexpr RenderPluginApi kApi{kRenderPluginVersion, &makeHooks, &renderCheckpoint, &benchRender, &composeVideos};

}  // namespace
}  // namespace dem::app

extern "C" __attribute__((visibility("default"))) const dem::app::RenderPluginApi* dem_render_plugin() {
  return &dem::app::kApi;
}
