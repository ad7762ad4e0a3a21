/// `dem`'s side of the render plugin: finds libdem_render.so beside the executable, loads it on
/// first use and checks that it comes from the same build (render_plugin.hpp).
#include <dlfcn.h>

#include <filesystem>

#include <fmt/format.h>

#include "core/error.hpp"
#include "render_plugin.hpp"

namespace dem::app {

const RenderPluginApi& renderPlugin() {
  static const RenderPluginApi* api = [] {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    fs::path lib = (ec ? fs::path(".") : exe.parent_path()) / "libdem_render.so";
    void* h = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h)
      throw Error(fmt::format("cannot load the renderer {}: {} (it is built beside dem; rebuild with make)", lib.string(),
                              dlerror()));
    auto entry = reinterpret_cast<RenderPluginEntry>(dlsym(h, kRenderPluginSymbol));
    if (!entry) throw Error(fmt::format("{} has no entry point {}: not a dem render plugin", lib.string(), kRenderPluginSymbol));
    const RenderPluginApi* a = entry();
    if (a->version != kRenderPluginVersion)
      throw Error(fmt::format("{} is version {} of the render plugin, this dem needs {}: rebuild with make", lib.string(),
                              a->version, kRenderPluginVersion));
    return a;
  }();
  return *api;
}

std::unique_ptr<FrameHooks> makeFrameHooks(const FrameOptions& o, const World& world, double until) {
  if (!wantsPictures(o)) return nullptr;
  return std::unique_ptr<FrameHooks>(renderPlugin().makeFrameHooks(o, world, until));
}

}  // namespace dem::app
