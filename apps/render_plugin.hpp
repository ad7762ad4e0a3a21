#pragma once
/// The renderer as a plugin: `dem` maps OSMesa (llvmpipe, libLLVM), libpng and FFmpeg only
/// when a command draws. Linked in, they cost every `dem` process ~73 MB of resident memory and
/// ~140 ms of start-up (measured: 77 MB and 300 ms for `dem --help`, which re-executes itself
/// once, against 5 MB and 16 ms for `dem-bench`). The plugin, libdem_render.so beside the `dem`
/// binary, exports one table of entry points; both sides are built from this tree together.
#include <memory>
#include <string>
#include <vector>

#include "frame_hooks.hpp"
#include "render/bench.hpp"

namespace dem::app {

/// Everything `dem` calls in the plugin. Errors come back as exceptions (dem::Error).
struct RenderPluginApi {
  int version;  ///< kRenderPluginVersion of the build that made it
  /// makeRecorderHooks: the sink of `dem run`'s pictures (never null).
  FrameHooks* (*makeFrameHooks)(const FrameOptions& o, const World& world, double until);
  /// `dem render`: the checkpoint's state as one PNG; prints what it wrote.
  void (*renderCheckpoint)(const std::string& checkpoint, const render::ViewOptions& view, const std::string& png,
                           int level);
  /// `dem bench render`: prints the figures (JSON or text).
  void (*benchRender)(const render::BenchOptions& o, bool json);
  /// `dem compose`: videos side by side into one; prints what it wrote.
  void (*composeVideos)(const std::vector<std::string>& inputs, const std::vector<std::string>& labels,
                        const std::string& output, const std::string& preset, int crf);
};
inline constexpr int kRenderPluginVersion = 4;

/// The entry point the plugin exports (extern "C", so dlsym finds it by this name).
inline constexpr const char* kRenderPluginSymbol = "dem_render_plugin";
using RenderPluginEntry = const RenderPluginApi* (*)();

/// The loaded plugin (loaded on first use; throws dem::Error naming the file if it cannot be).
const RenderPluginApi& renderPlugin();

}  // namespace dem::app
