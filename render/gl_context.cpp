#include "render/gl_context.hpp"

#include <string>

#include "core/error.hpp"
#include "render/gl.hpp"

namespace dem::render {

namespace {
constexpr int kTokenSize = 16;  // px; the OSMesa buffer is never rendered to

const char* glErrorName(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "unknown GL error";
  }
}
}  // namespace

void checkGl(const char* what) {
  GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw Error(std::string("OpenGL: ") + what + ": " + glErrorName(e));
}

GlContext::GlContext() : buffer_(kTokenSize * kTokenSize * 4) {
  // Core profile 3.3 is what the shaders need (texture buffers, gl_VertexID, point sprites);
  // Mesa returns its highest compatible core version (4.5 on llvmpipe 22.3).
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  context_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!context_)
    throw Error(
        "OSMesa: OSMesaCreateContextAttribs failed for an OpenGL 3.3 core profile "
        "(needs Mesa's Gallium OSMesa, e.g. Debian libosmesa6 with llvmpipe)");
  makeCurrent();
  const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  description_ = std::string(renderer ? renderer : "?") + ", " + (version ? version : "?");
}

GlContext::~GlContext() {
  if (context_) OSMesaDestroyContext(context_);
}

void GlContext::makeCurrent() {
  if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kTokenSize, kTokenSize))
    throw Error("OSMesa: OSMesaMakeCurrent failed");
}

}  // namespace dem::render
