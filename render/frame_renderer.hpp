#pragma once
/// Draws one frame: walls as meshes, spheres as ray-cast impostors, then reads it back and
/// draws the overlay.
#include <cstddef>
#include <memory>
#include <string>

#include "render/frame_input.hpp"
#include "render/image.hpp"
#include "render/options.hpp"

namespace dem::render {

/// Milliseconds spent per stage of a frame (wall clock, in the calling thread).
struct FrameTimings {
  double prepMs = 0;          // colour, cull, convert and upload (CPU)
  double cullMs = 0;          // of which occlusion culling
  double drawMs = 0;          // GL draw calls through glFinish
  double readbackMs = 0;      // glReadPixels into the Image
  double overlayMs = 0;       // time and legend
  double encodeMs = 0;        // video (Recorder only)
  double pngMs = 0;           // PNG frame (Recorder only)
  std::size_t submitted = 0;  // spheres drawn after culling

  /// prep + draw + readback + overlay: the cost of having the picture.
  double frameMs() const { return prepMs + drawMs + readbackMs + overlayMs; }
  FrameTimings& operator+=(const FrameTimings& o);
};

/// Owns the GL context and everything on it. Not thread-safe; one per thread.
class FrameRenderer {
 public:
  /// Creates the context, shaders and framebuffer. Throws dem::Error (OSMesa, shader logs).
  explicit FrameRenderer(const ViewOptions& options);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  /// Renders `frame`; the image stays valid until the next call. Colour state (halves, age)
  /// carries over between calls.
  const Image& render(const FrameInput& frame, FrameTimings* timings = nullptr);

  /// The options in use.
  const ViewOptions& options() const;
  /// "points" or "quads": the path the last frame took.
  const char* lastPath() const;
  /// GL renderer and version string.
  const std::string& glDescription() const;
  /// Samples per pixel GL draws with: 1, or at least the options' aa.
  int samples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dem::render
