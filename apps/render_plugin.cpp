/// The render plugin's entry point (libdem_render.so): the picture code of `dem run`, `dem
/// render` and `dem bench render` behind one table (render_plugin.hpp).
#include "render_plugin.hpp"

#include <cstdio>

#include "core/world.hpp"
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

constexpr RenderPluginApi kApi{kRenderPluginVersion, &makeHooks, &renderCheckpoint, &benchRender};

}  // namespace
}  // namespace dem::app

extern "C" __attribute__((visibility("default"))) const dem::app::RenderPluginApi* dem_render_plugin() {
  return &dem::app::kApi;
}
