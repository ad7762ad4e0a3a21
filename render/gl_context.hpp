#pragma once
/// The one owner of an OSMesa (Gallium llvmpipe) GL core-profile context.
#include <string>
#include <vector>

#include <GL/osmesa.h>

namespace dem::render {

/// Creates a GL 3.3+ core context and makes it current on the calling thread; renders go to
/// framebuffer objects, so the OSMesa buffer itself is a token 16x16.
class GlContext {
 public:
  /// Throws dem::Error when OSMesa cannot create a core profile (names the version asked).
  GlContext();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  /// Makes this context current on the calling thread (throws dem::Error on failure).
  void makeCurrent();
  /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6".
  const std::string& description() const { return description_; }

 private:
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
  std::string description_;
};

/// Throws dem::Error naming `what` when glGetError reports an error.
void checkGl(const char* what);

}  // namespace dem::render
