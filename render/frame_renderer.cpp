#include "render/frame_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "render/camera.hpp"
#include "render/colour.hpp"
#include "render/culling.hpp"
#include "render/gl.hpp"
#include "render/gl_context.hpp"
#include "render/overlay.hpp"
#include "render/panel.hpp"
#include "render/wall_mesh.hpp"

namespace dem::render {

FrameTimings& FrameTimings::operator+=(const FrameTimings& o) {
  prepMs += o.prepMs;
  cullMs += o.cullMs;
  drawMs += o.drawMs;
  readbackMs += o.readbackMs;
  overlayMs += o.overlayMs;
  encodeMs += o.encodeMs;
  pngMs += o.pngMs;
  submitted += o.submitted;
  return *this;
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kPointsUpTo = 50000;  // spheres submitted; see render()

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Impostor shaders. POINTS: one vertex per sphere, gl_PointSize covers the disk and
// gl_PointCoord gives the position on it (ortho only). QUADS: glDrawArrays(6 N) pulls the
// sphere from a texture buffer by gl_VertexID (the issue's probe: instanced quads were
// 1.15-1.6x slower from 100k up). EXACT writes the ray-cast depth; without it the whole disk
// sits at the sphere's front point.
constexpr const char* kSphereVs = R"(
uniform mat4 uView;
uniform mat4 uProj;
uniform float uPixelsPerMetre;
uniform float uFocalPx;  // perspective: px per unit of tan off the axis
#if POINTS
layout(location = 0) in vec4 aSphere;
layout(location = 1) in vec4 aColour;
flat out float vScale;
#else
uniform samplerBuffer uSpheres;
uniform samplerBuffer uColours;
out vec2 vLocal;
out vec3 vEye;
#endif
flat out vec3 vColour;
flat out vec4 vCentre;
void main() {
#if POINTS
  vec4 s = aSphere;
  vec4 col = aColour;
#else
  int i = gl_VertexID / 6;
  int k = gl_VertexID - 6 * i;
  vec4 s = texelFetch(uSpheres, i);
  vec4 col = texelFetch(uColours, i);
#endif
  vColour = col.rgb;
  vec3 c = (uView * vec4(s.xyz, 1.0)).xyz;
  float r = s.w;
  vCentre = vec4(c, r);
#if POINTS
  float diam = 2.0 * r * uPixelsPerMetre;
  // A 2 px margin keeps the disk exact (diam + 0.25 lost 0.5 % of edge pixels) and costs no
  // measurable time: per-point setup, not fragments, is what points pay for.
  float size = ceil(diam) + 2.0;
  gl_PointSize = size;
  vScale = size / max(diam, 1e-6);
  gl_Position = uProj * vec4(c.xy, c.z + r, 1.0);
#else
  const vec2 corners[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));
  vec2 q = corners[k];
#if EDGE
  // Edge anti-aliasing draws a fringe outside the silhouette (up to ~0.6 px): the quad a pixel larger.
  q *= ORTHO == 1 ? 1.0 + 1.0 / max(r * uPixelsPerMetre, 1e-6) : 1.0 + length(c) / max(r * uFocalPx, 1e-6);
#endif
#if ORTHO
  vLocal = q;
  vEye = vec3(0.0);
  gl_Position = uProj * vec4(c.xy + q * r, c.z + r, 1.0);
#else
  // Billboard through the centre, facing the eye, big enough for the silhouette cone.
  float d = length(c);
  float h = r * d / sqrt(max(d * d - r * r, 1e-12));
  vec3 w = -c / max(d, 1e-12);
  vec3 u = abs(w.y) < 0.99 ? normalize(cross(vec3(0.0, 1.0, 0.0), w)) : vec3(1.0, 0.0, 0.0);
  vec3 v = cross(w, u);
  vec3 p = c + (u * q.x + v * q.y) * h;
  vLocal = q;
  vEye = p;
  gl_Position = uProj * vec4(p, 1.0);
#endif
#endif
}
)";

// Edge anti-aliasing: the pixel's coverage from the signed distance to the silhouette,
// f / |grad f| px (f > 0 inside), and the way out of it (-grad f); the read-back blends such a
// pixel with its neighbour that way (resolveEdges). Derivatives are taken before any discard.
constexpr const char* kEdgeCover =
    "#define EDGE_COVER vec2 g = vec2(dFdx(f), dFdy(f)); "
    "float cover = clamp(0.5 + f / max(length(g), 1e-12), 0.0, 1.0); "
    "if (cover <= 0.0) discard;\n";

constexpr const char* kSphereFs = R"(
uniform mat4 uProj;
uniform float uNear;
uniform float uFar;
uniform vec3 uLight;
#if SAMPLES > 1
// Each sample's offset from the pixel centre, in px (glGetMultisamplefv's positions - 0.5).
uniform vec2 uSampleOffset[SAMPLES];
#endif
flat in vec3 vColour;
flat in vec4 vCentre;
#if POINTS
flat in float vScale;
#else
in vec2 vLocal;
in vec3 vEye;
#endif
out vec4 fragColour;
void main() {
#if ORTHO
#if POINTS
  // gl_PointCoord's t runs down the window; with the flipped projection that is world up.
  vec2 q = (gl_PointCoord * 2.0 - 1.0) * vScale;
#else
  vec2 q = vLocal;
#endif
  float rr = dot(q, q);
#if EDGE
  float f = 1.0 - rr;  // > 0 inside the disk
  EDGE_COVER
#endif
#if SAMPLES > 1
  // Multisampling: the shader runs once per pixel and says which samples the disk covers;
  // shading and depth are those of the nearest point of the disk to the pixel centre.
  vec2 qx = dFdx(q), qy = dFdy(q);
  int mask = 0;
  for (int k = 0; k < SAMPLES; ++k) {
    vec2 p = q + qx * uSampleOffset[k].x + qy * uSampleOffset[k].y;
    if (dot(p, p) <= 1.0) mask |= 1 << k;
  }
  if (mask == 0) discard;
  gl_SampleMask[0] = mask;
#endif
#if SAMPLES > 1 || EDGE
  if (rr > 1.0) {
    q *= inversesqrt(rr);
    rr = 1.0;
  }
#else
  if (rr > 1.0) discard;
#endif
  vec3 n = vec3(q, sqrt(max(1.0 - rr, 0.0)));
#if EXACT
  gl_FragDepth = (-(vCentre.z + vCentre.w * n.z) - uNear) / (uFar - uNear);
#endif
  vec3 toEye = vec3(0.0, 0.0, 1.0);
#else
  vec3 d = normalize(vEye);
  vec3 c = vCentre.xyz;
  float b = dot(d, c);
  float disc = b * b - dot(c, c) + vCentre.w * vCentre.w;
#if EDGE
  float f = disc;  // > 0 inside the silhouette
  EDGE_COVER
#endif
#if SAMPLES > 1
  vec3 ex = dFdx(vEye), ey = dFdy(vEye);
  int mask = 0;
  for (int k = 0; k < SAMPLES; ++k) {
    vec3 dk = normalize(vEye + ex * uSampleOffset[k].x + ey * uSampleOffset[k].y);
    float bk = dot(dk, c);
    if (bk * bk - dot(c, c) + vCentre.w * vCentre.w >= 0.0) mask |= 1 << k;
  }
  if (mask == 0) discard;
  gl_SampleMask[0] = mask;
#endif
#if SAMPLES > 1 || EDGE
  disc = max(disc, 0.0);
#else
  if (disc < 0.0) discard;
#endif
  vec3 hit = d * (b - sqrt(disc));
  vec3 n = (hit - c) / vCentre.w;
  vec4 clip = uProj * vec4(hit, 1.0);
  gl_FragDepth = clip.z / clip.w * 0.5 + 0.5;
  vec3 toEye = -d;
#endif
  float diffuse = max(dot(n, uLight), 0.0);
  float spec = pow(max(dot(n, normalize(uLight + toEye)), 0.0), 40.0);
  vec3 colour = vColour * (0.3 + 0.7 * diffuse) + vec3(0.22 * spec);
#if EDGE
  float alpha = 1.0;
  // Alpha carries both: 1 for a covered pixel, else (16 octant + level) / 255, level 0..15.
  if (cover < 31.0 / 32.0) {
    // The octant of -g, counted anticlockwise from +x: 0.41421 is tan(22.5 degrees).
    vec2 o = -g;
    float ax = abs(o.x), ay = abs(o.y), octant;
    if (ay < 0.41421356 * ax)
      octant = o.x > 0.0 ? 0.0 : 4.0;
    else if (ax < 0.41421356 * ay)
      octant = o.y > 0.0 ? 2.0 : 6.0;
    else
      octant = o.x > 0.0 ? (o.y > 0.0 ? 1.0 : 7.0) : (o.y > 0.0 ? 3.0 : 5.0);
    alpha = (16.0 * octant + min(floor(cover * 16.0), 15.0)) / 255.0;
  }
  fragColour = vec4(colour, alpha);
#else
  fragColour = vec4(colour, 1.0);
#endif
}
)";

constexpr const char* kWallVs = R"(
uniform mat4 uView;
uniform mat4 uProj;
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec3 aColour;
out vec3 vNormal;
out vec3 vColour;
void main() {
  vNormal = mat3(uView) * aNormal;
  vColour = aColour;
  gl_Position = uProj * (uView * vec4(aPos, 1.0));
}
)";

constexpr const char* kWallFs = R"(
uniform vec3 uLight;
in vec3 vNormal;
in vec3 vColour;
out vec4 fragColour;
void main() {
  float diffuse = abs(dot(normalize(vNormal), uLight));
  fragColour = vec4(vColour * (0.55 + 0.45 * diffuse), 1.0);
}
)";

GLuint compile(GLenum type, const std::string& source, const char* name) {
  GLuint shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw Error(std::string("OpenGL: shader ") + name + " does not compile: " + log);
  }
  return shader;
}

GLuint link(const std::string& defines, const char* vs, const char* fs, const char* name) {
  const std::string head = "#version 330 core\n" + defines;
  GLuint v = compile(GL_VERTEX_SHADER, head + vs, name);
  GLuint f = compile(GL_FRAGMENT_SHADER, head + fs, name);
  GLuint program = glCreateProgram();
  glAttachShader(program, v);
  glAttachShader(program, f);
  glLinkProgram(program);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    glDeleteProgram(program);
    throw Error(std::string("OpenGL: shader ") + name + " does not link: " + log);
  }
  return program;
}

// Edge anti-aliasing's resolve: a pixel whose alpha holds an octant and a coverage level (the
// sphere shader's fringe and rim) is blended with its neighbour in that octant, as drawn: what
// lies behind the silhouette there. Window y is the image's row. Rows y - 1 and y are kept as
// drawn (`rows`) while row y is blended; row y + 1 is not touched yet.
void resolveEdges(Image& image, std::vector<std::uint8_t>& rows) {
  static constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1}, kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
  const int w = image.width, h = image.height;
  const std::size_t stride = static_cast<std::size_t>(w) * 4;
  rows.resize(2 * stride);
  std::uint8_t* drawn[2] = {rows.data(), rows.data() + stride};  // rows y - 1 and y as drawn
  for (int y = 0; y < h; ++y) {
    std::uint8_t* row = image.rgba.data() + y * stride;
    std::swap(drawn[0], drawn[1]);
    std::memcpy(drawn[1], row, stride);
    for (int x = 0; x < w; ++x) {
      if ((x & 7) == 0 && x + 8 <= w) {  // skip 8 covered pixels at once
        std::uint32_t all = ~0u;
        for (int k = 0; k < 8; ++k) {
          std::uint32_t p;
          std::memcpy(&p, drawn[1] + 4 * static_cast<std::size_t>(x + k), 4);
          all &= p;
        }
        if ((all >> 24) == 255) {  // little-endian RGBA: alpha is the top byte
          x += 7;
          continue;
        }
      }
      const unsigned a = drawn[1][4 * x + 3];
      if (a == 255) continue;
      const unsigned octant = (a >> 4) & 7, weight = 2 * (a & 15) + 1;  // coverage in 32nds
      const int nx = std::clamp(x + kDx[octant], 0, w - 1), ny = std::clamp(y + kDy[octant], 0, h - 1);
      const std::uint8_t* behind = (ny == y  ? drawn[1]
                                    : ny < y ? drawn[0]
                                             : image.rgba.data() + ny * stride) +
                                   4 * static_cast<std::size_t>(nx);
      const std::uint8_t* front = drawn[1] + 4 * static_cast<std::size_t>(x);
      std::uint8_t* out = row + 4 * static_cast<std::size_t>(x);
      for (int c = 0; c < 3; ++c)
        out[c] = static_cast<std::uint8_t>((weight * front[c] + (32 - weight) * behind[c] + 16) >> 5);
      out[3] = 255;
    }
  }
}

void setMatrix(GLuint program, const char* name, const Eigen::Matrix4d& m) {
  Eigen::Matrix4f f = m.cast<float>();
  glUniformMatrix4fv(glGetUniformLocation(program, name), 1, GL_FALSE, f.data());
}

}  // namespace

struct FrameRenderer::Impl {
  ViewOptions options;
  GlContext context;
  Colourer colourer;
  OcclusionCuller culler;
  PlotPanel panel;
  Image image;
  const char* lastPath = "points";

  GLuint fbo = 0, colourRb = 0, depthRb = 0;
  // Multisampling (aa > 1): drawn into msFbo, resolved into fbo by a blit.
  GLuint msFbo = 0, msColourRb = 0, msDepthRb = 0;
  int samples = 1;                   // per pixel, as GL gave them (at least aa)
  std::vector<float> sampleOffsets;  // x, y per sample: its position in the pixel - 0.5
  GLuint vao = 0, sphereBuf = 0, colourBuf = 0, wallBuf = 0, wallVao = 0;
  GLuint sphereTex = 0, colourTex = 0;
  GLuint programs[2][2][2] = {};  // [points][ortho][exact], built on first use
  GLuint wallProgram = 0;
  float maxPointSize = 64;

  // Per-frame scratch, kept to avoid allocation.
  std::vector<std::uint32_t> colours, keep, packedColours;
  std::vector<float> packed;
  std::vector<ScreenSphere> screen;
  std::vector<WallVertex> wallVertices;
  std::vector<std::uint8_t> drawnRows;  // edge anti-aliasing: two rows as drawn, for resolveEdges

  explicit Impl(const ViewOptions& view) : options(view), colourer(view), panel(view.panel) {
    if (view.width <= 0 || view.height <= 0 || view.width > 16384 || view.height > 16384)
      throw Error("render: size " + std::to_string(view.width) + "x" + std::to_string(view.height) +
                  " not in 1..16384");
    checkAa(view.aa, "render: aa");
    if (view.edgeAa && view.aa > 1)
      throw Error("render: edge anti-aliasing and aa " + std::to_string(view.aa) + " samples exclude each other");
    image.resize(view.width, view.height);
    const ViewOptions& o = view;
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(1, &colourRb);
    glBindRenderbuffer(GL_RENDERBUFFER, colourRb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, o.width, o.height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colourRb);
    glGenRenderbuffers(1, &depthRb);
    glBindRenderbuffer(GL_RENDERBUFFER, depthRb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, o.width, o.height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depthRb);
    GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw Error("OpenGL: framebuffer " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                  " incomplete (status " + std::to_string(status) + ")");
    if (view.aa > 1) multisample(view.aa);
    glViewport(0, 0, o.width, o.height);

    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &sphereBuf);
    glGenBuffers(1, &colourBuf);
    glBindBuffer(GL_ARRAY_BUFFER, sphereBuf);
    glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 16, nullptr);
    glEnableVertexAttribArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, colourBuf);
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, 4, nullptr);
    glEnableVertexAttribArray(1);
    glGenTextures(1, &sphereTex);
    glGenTextures(1, &colourTex);

    glGenVertexArrays(1, &wallVao);
    glBindVertexArray(wallVao);
    glGenBuffers(1, &wallBuf);
    glBindBuffer(GL_ARRAY_BUFFER, wallBuf);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(WallVertex), nullptr);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(WallVertex), reinterpret_cast<void*>(12));
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, sizeof(WallVertex), reinterpret_cast<void*>(24));
    for (GLuint a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
    glBindVertexArray(0);

    wallProgram = link("", kWallVs, kWallFs, "walls");
    GLfloat range[2] = {1, 64};
    glGetFloatv(GL_POINT_SIZE_RANGE, range);
    maxPointSize = range[1];
    glEnable(GL_PROGRAM_POINT_SIZE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    checkGl("renderer setup");
  }

  ~Impl() {
    try {
      context.makeCurrent();
    } catch (const Error&) {
      return;  // the context goes with its objects
    }
    for (auto& a : programs)
      for (auto& b : a)
        for (GLuint p : b)
          if (p) glDeleteProgram(p);
    glDeleteProgram(wallProgram);
    glDeleteTextures(1, &sphereTex);
    glDeleteTextures(1, &colourTex);
    GLuint buffers[] = {sphereBuf, colourBuf, wallBuf};
    glDeleteBuffers(3, buffers);
    glDeleteVertexArrays(1, &vao);
    glDeleteVertexArrays(1, &wallVao);
    GLuint renderbuffers[] = {colourRb, depthRb, msColourRb, msDepthRb};
    glDeleteRenderbuffers(4, renderbuffers);
    GLuint framebuffers[] = {fbo, msFbo};
    glDeleteFramebuffers(2, framebuffers);
  }

  /// The multisampled framebuffer, its sample count and the samples' places in a pixel.
  void multisample(int aa) {
    GLint maxSamples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
    if (aa > maxSamples)
      throw Error("render: aa " + std::to_string(aa) + " is more samples than this OpenGL offers (" +
                  std::to_string(maxSamples) + ")");
    const ViewOptions& o = options;
    glGenFramebuffers(1, &msFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, msFbo);
    glGenRenderbuffers(1, &msColourRb);
    glBindRenderbuffer(GL_RENDERBUFFER, msColourRb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, aa, GL_RGBA8, o.width, o.height);
    glGetRenderbufferParameteriv(GL_RENDERBUFFER, GL_RENDERBUFFER_SAMPLES, &samples);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msColourRb);
    glGenRenderbuffers(1, &msDepthRb);
    glBindRenderbuffer(GL_RENDERBUFFER, msDepthRb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, o.width, o.height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msDepthRb);
    GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE || samples < aa || samples > 32)
      throw Error("OpenGL: multisampled framebuffer " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                  " with " + std::to_string(aa) + " samples incomplete (status " + std::to_string(status) +
                  ", samples " + std::to_string(samples) + ")");
    sampleOffsets.resize(2 * static_cast<std::size_t>(samples));
    for (int k = 0; k < samples; ++k) {
      GLfloat pos[2] = {0.5f, 0.5f};
      glGetMultisamplefv(GL_SAMPLE_POSITION, static_cast<GLuint>(k), pos);
      sampleOffsets[2 * k] = pos[0] - 0.5f;
      sampleOffsets[2 * k + 1] = pos[1] - 0.5f;
    }
    glEnable(GL_MULTISAMPLE);
    checkGl("multisampled framebuffer");
  }

  GLuint sphereProgram(bool points, bool ortho, bool exact) {
    GLuint& p = programs[points][ortho][exact];
    if (!p) {
      std::string defs = std::string("#define POINTS ") + (points ? "1" : "0") + "\n#define ORTHO " +
                         (ortho ? "1" : "0") + "\n#define EXACT " + (exact ? "1" : "0") + "\n#define SAMPLES " +
                         std::to_string(samples) + "\n#define EDGE " + (options.edgeAa ? "1" : "0") + "\n";
      if (options.edgeAa) defs += kEdgeCover;
      // gl_SampleMask is GLSL 4.00's, or 3.30's with this extension.
      if (samples > 1) defs = "#extension GL_ARB_sample_shading : require\n" + defs;
      p = link(defs, kSphereVs, kSphereFs, points ? "spheres (points)" : "spheres (quads)");
    }
    return p;
  }

  /// The orbit view's spheres for the culler. A sphere of radius r whose centre is at distance d
  /// from the eye, at angle theta off the view axis, is seen within the cone of half-angle
  /// alpha = asin(r / d) about its centre's ray; on the image that cone is an ellipse about the
  /// projected centre, stretched outwards: no point of it lies further from the centre than
  /// F (tan(theta + alpha) - tan(theta)), and every point within F sin(alpha) of it is inside
  /// (F: pixels per unit of tan). The GPU's ray-sphere test runs in fp32, where b^2 - |c|^2 + r^2
  /// loses about 6e-8 d^2 / r^2 of the silhouette: the disks give way by that much again.
  void perspectiveSpheres(const Camera& cam, const SphereView& s, std::vector<ScreenSphere>& out) const {
    const double w = options.width, h = options.height;
    const double fx = cam.proj(0, 0) * 0.5 * w, fy = cam.proj(1, 1) * 0.5 * h;  // fy < 0: the flip
    const double fMax = std::max(std::abs(fx), std::abs(fy)), fMin = std::min(std::abs(fx), std::abs(fy));
    const Eigen::Matrix4d& v = cam.view;
    for (std::size_t i = 0; i < s.count; ++i) {
      const double px = s.x[i] - cam.origin.x(), py = s.y[i] - cam.origin.y(), pz = s.z[i] - cam.origin.z();
      const double ex = v(0, 0) * px + v(0, 1) * py + v(0, 2) * pz + v(0, 3);
      const double ey = v(1, 0) * px + v(1, 1) * py + v(1, 2) * pz + v(1, 3);
      const double ez = -(v(2, 0) * px + v(2, 1) * py + v(2, 2) * pz + v(2, 3));  // along the view, > 0 ahead
      const double r = static_cast<double>(s.radius[i]);
      const double lateral = std::hypot(ex, ey), d = std::hypot(lateral, ez);
      ScreenSphere& o = out[i];
      // The radius a hair larger (a depth step of the 24-bit buffer is ~1e-7 of the depth
      // range): a sphere is culled only when it is behind by more than the buffer resolves.
      o.depth = static_cast<float>(-d);
      o.radius = static_cast<float>(r + 1e-6 * d);
      if (!(ez > r) || !(d > r)) {  // at or behind the eye's plane: never culled, never occludes
        o.sx = static_cast<float>(0.5 * w);
        o.sy = static_cast<float>(0.5 * h);
        o.rpx = static_cast<float>(w + h);
        o.rocc = 0.0f;
        continue;
      }
      o.sx = static_cast<float>(0.5 * w + fx * ex / ez);
      o.sy = static_cast<float>(0.5 * h + fy * ey / ez);
      const double alpha = std::asin(r / d), theta = std::atan2(lateral, ez);
      const double slack = 1.0 + 6e-8 * (d * d) / (r * r);
      const double outer = theta + alpha < 1.5 ? fMax * (std::tan(theta + alpha) - lateral / ez) : w + h;
      o.rpx = static_cast<float>(outer * slack + 0.05);
      o.rocc = static_cast<float>(std::max(0.0, fMin * std::sin(alpha) * (2.0 - slack) - 0.05));
    }
  }

  const Image& render(const FrameInput& frame, FrameTimings* t) {
    context.makeCurrent();
    FrameTimings local;
    auto t0 = Clock::now();
    const SphereView& s = frame.spheres;
    const std::size_t n = s.count;
    if (n > 0 && (!s.x || !s.y || !s.z || !s.radius))
      throw Error("render: sphere view has null x, y, z or radius columns for " + std::to_string(n) + " spheres");

    // Camera from the bounds; the largest radius pads the depth range.
    float maxRadius = 0;
    for (std::size_t i = 0; i < n; ++i) maxRadius = std::max(maxRadius, s.radius[i]);
    const Camera cam = frameCamera(options, frame.bounds, maxRadius);
    const bool ortho = cam.ortho;

    // Colours, then the spheres that may be seen, packed relative to the camera origin.
    colours.resize(n);
    colourer.colour(frame, colours);
    keep.clear();
    const float ox = static_cast<float>(cam.origin.x()), oy = static_cast<float>(cam.origin.y()),
                oz = static_cast<float>(cam.origin.z());
    if (options.culling == Culling::On) {
      auto tc = Clock::now();
      screen.resize(n);
      if (ortho) {
        const double ppm = cam.pixelsPerMetre;
        for (std::size_t i = 0; i < n; ++i) {
          const float rpx = static_cast<float>(static_cast<double>(s.radius[i]) * ppm);
          screen[i] = {static_cast<float>((s.x[i] - cam.origin.x() - cam.left) * ppm),
                       static_cast<float>((cam.top - (s.y[i] - cam.origin.y())) * ppm),
                       rpx,
                       static_cast<float>(s.z[i] - cam.origin.z()),
                       s.radius[i],
                       rpx};
        }
      } else {
        perspectiveSpheres(cam, s, screen);
      }
      // With multisampling a sphere may show at a sample and not at the pixel's centre.
      // Edge anti-aliasing's fringe reaches ~0.6 px past the silhouette.
      culler.cull(screen, options.width, options.height, keep, sampleOffsets, options.edgeAa ? 0.7f : 0.0f);
      local.cullMs = msSince(tc);
    } else {
      keep.resize(n);
      for (std::size_t i = 0; i < n; ++i) keep[i] = static_cast<std::uint32_t>(i);
    }
    const std::size_t m = keep.size();
    packed.resize(m * 4);
    packedColours.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      std::uint32_t i = keep[k];
      packed[4 * k + 0] = static_cast<float>(s.x[i]) - ox;
      packed[4 * k + 1] = static_cast<float>(s.y[i]) - oy;
      packed[4 * k + 2] = static_cast<float>(s.z[i]) - oz;
      packed[4 * k + 3] = s.radius[i];
      packedColours[k] = colours[i];
    }
    local.submitted = m;

    // Points carry one vertex per sphere instead of six, but llvmpipe sets each point up on
    // its own; unculled 1280x720 draws (ms, points/quads): 10k 33/44, 20k 71/90, 40k 87/142,
    // 70k 132/83, 100k 183/114. So Auto takes points up to 50k submitted spheres.
    const bool fitsPoint =
        2.0 * static_cast<double>(maxRadius) * cam.pixelsPerMetre + 3.0 <= static_cast<double>(maxPointSize);
    // With multisampling llvmpipe's gl_PointCoord sits ~0.6 px off the pixel centre (a rim
    // test against edge anti-aliasing showed it), so samples take the quads.
    const bool points = ortho && fitsPoint && samples == 1 &&
                        (options.path == SpherePath::Points || (options.path == SpherePath::Auto && m <= kPointsUpTo));
    lastPath = points ? "points" : "quads";

    // Walls: planes get a slab 2 px thick so edge-on ones show as lines.
    std::vector<const Wall*> active;
    for (const Wall& w : frame.walls)
      if (w.active) active.push_back(&w);
    wallVertices.clear();
    Eigen::AlignedBox3d box = frame.bounds.isEmpty() ? Eigen::AlignedBox3d(cam.origin, cam.origin) : frame.bounds;
    double thickness = ortho ? 2.0 / cam.pixelsPerMetre : 2e-3 * box.sizes().norm();
    appendWallMeshes(active, box, cam.origin, cam.eye, ortho, thickness, wallVertices);

    glBindBuffer(GL_ARRAY_BUFFER, sphereBuf);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(packed.size() * sizeof(float)), packed.data(),
                 GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, colourBuf);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(m * 4), packedColours.data(), GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, wallBuf);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(wallVertices.size() * sizeof(WallVertex)),
                 wallVertices.data(), GL_STREAM_DRAW);
    local.prepMs = msSince(t0);

    // Draw.
    auto t1 = Clock::now();
    glBindFramebuffer(GL_FRAMEBUFFER, samples > 1 ? msFbo : fbo);
    glViewport(0, 0, options.width, options.height);
    glClearColor(1, 1, 1, 1);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    Eigen::Vector3d light = Eigen::Vector3d(-0.35, 0.55, 0.75).normalized();  // eye space, upper left
    const Eigen::Vector3f lightF = light.cast<float>();
    if (m > 0) {
      const bool exact = !ortho || options.depth == DepthMode::Exact;
      GLuint p = sphereProgram(points, ortho, exact);
      glUseProgram(p);
      setMatrix(p, "uView", cam.view);
      setMatrix(p, "uProj", cam.proj);
      glUniform1f(glGetUniformLocation(p, "uPixelsPerMetre"), static_cast<float>(cam.pixelsPerMetre));
      glUniform1f(glGetUniformLocation(p, "uFocalPx"),
                  static_cast<float>(std::max(std::abs(cam.proj(0, 0)) * 0.5 * options.width,
                                              std::abs(cam.proj(1, 1)) * 0.5 * options.height)));
      glUniform1f(glGetUniformLocation(p, "uNear"), static_cast<float>(cam.nearPlane));
      glUniform1f(glGetUniformLocation(p, "uFar"), static_cast<float>(cam.farPlane));
      glUniform3fv(glGetUniformLocation(p, "uLight"), 1, lightF.data());
      if (samples > 1) glUniform2fv(glGetUniformLocation(p, "uSampleOffset"), samples, sampleOffsets.data());
      glBindVertexArray(vao);
      if (points) {
        glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(m));
      } else {
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_BUFFER, sphereTex);
        glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, sphereBuf);
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_BUFFER, colourTex);
        glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA8, colourBuf);
        glUniform1i(glGetUniformLocation(p, "uSpheres"), 0);
        glUniform1i(glGetUniformLocation(p, "uColours"), 1);
        glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(6 * m));
      }
    }
    if (!wallVertices.empty()) {
      glUseProgram(wallProgram);
      setMatrix(wallProgram, "uView", cam.view);
      setMatrix(wallProgram, "uProj", cam.proj);
      glUniform3fv(glGetUniformLocation(wallProgram, "uLight"), 1, lightF.data());
      glBindVertexArray(wallVao);
      // Drawn after the spheres so early depth tests drop wall fragments behind the bed, and
      // with back faces culled (the projection's y flip makes front faces clockwise). Walls
      // cost fill rate only: a full 1280x720 frame of wall is ~5 ms on llvmpipe, both ways.
      glEnable(GL_CULL_FACE);
      glFrontFace(GL_CW);
      glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(wallVertices.size()));
      glDisable(GL_CULL_FACE);
    }
    glFinish();
    local.drawMs = msSince(t1);

    // Resolve the samples (their mean) and read back; rows come top first (the projection is
    // flipped). The overlay and panel are drawn on the frame afterwards, unsampled.
    auto t2 = Clock::now();
    if (samples > 1) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, msFbo);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
      glBlitFramebuffer(0, 0, options.width, options.height, 0, 0, options.width, options.height, GL_COLOR_BUFFER_BIT,
                        GL_NEAREST);
      glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    }
    glReadPixels(0, 0, options.width, options.height, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
    checkGl("draw and glReadPixels");
    if (options.edgeAa) resolveEdges(image, drawnRows);
    local.readbackMs = msSince(t2);

    auto t3 = Clock::now();
    if (options.overlay == Overlay::On) drawOverlay(image, frame.time, colourer.legend(frame));
    panel.draw(image, frame);
    local.overlayMs = msSince(t3);
    if (t) *t = local;
    return image;
  }
};

FrameRenderer::FrameRenderer(const ViewOptions& options) : impl_(std::make_unique<Impl>(options)) {}
FrameRenderer::~FrameRenderer() = default;
const Image& FrameRenderer::render(const FrameInput& frame, FrameTimings* timings) {
  return impl_->render(frame, timings);
}
const ViewOptions& FrameRenderer::options() const { return impl_->options; }
const char* FrameRenderer::lastPath() const { return impl_->lastPath; }
const std::string& FrameRenderer::glDescription() const { return impl_->context.description(); }
int FrameRenderer::samples() const { return impl_->samples; }

}  // namespace dem::render
