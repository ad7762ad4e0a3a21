#pragma once
/// `dem bench render`: a synthetic dense packing rendered, encoded and written frame by frame.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/shapes.hpp"
#include "render/frame_input.hpp"
#include "render/options.hpp"

namespace dem::render {

/// A stand-in for the core's state: a jittered close packing (hexagonal layers, ABC stacked
/// along z) of d = 10 mm spheres in a tower 1.6x taller than wide, around three lozenge pipes,
/// coloured in 8 fill batches from the bottom up.
struct SyntheticPacking {
  std::vector<double> x, y, z;  // m
  std::vector<float> radius;
  std::vector<double> vx, vy, vz;
  std::vector<std::int16_t> tag;
  std::vector<std::uint32_t> id;
  std::vector<Wall> walls;
  Eigen::AlignedBox3d bounds;
  int batches = 8;

  /// n spheres, `depthLayers` close-packed layers deep.
  explicit SyntheticPacking(std::size_t n, int depthLayers = 10);
  /// The packing as a frame at `time`, shifted down by `drop` (m) so video frames differ.
  FrameInput frame(double time, double drop);

 private:
  std::vector<double> shiftedY_;
};

/// Settings of one benchmark run.
struct BenchOptions {
  std::size_t spheres = 100000;
  int frames = 10;  // measured frames, after one warm-up frame
  int depthLayers = 10;
  ViewOptions view;
  bool video = true;  // encode each frame (temporary MP4, removed)
  bool png = true;    // write each frame as PNG (temporary, removed)
  bool walls = true;  // draw the chamber walls and pipes
  int pngLevel = 1;
  std::string preset = "veryfast";
  std::string savePath;  // if set, the last frame is also written here as PNG
};

/// Per-stage figures in ms: the median over the measured frames (and the minimum of the frame).
struct BenchResult {
  std::size_t spheres = 0;
  int width = 0, height = 0, frames = 0;
  double msPerFrame = 0, minMsPerFrame = 0;  // prep + draw + readback + overlay
  double prepMs = 0, cullMs = 0, drawMs = 0, readbackMs = 0, overlayMs = 0, encodeMs = 0, pngMs = 0;
  double warmupMs = 0;   // first frame, shader compile included
  double submitted = 0;  // median spheres submitted after culling
  std::string path, codec, gl, depth, culling, view;
  std::string aa = "1";  // --aa: samples per pixel asked for, or edge
  int samples = 1;       // samples per pixel GL gave
};

/// Runs the benchmark. Throws dem::Error like the renderer does.
BenchResult runRenderBench(const BenchOptions& options);
/// One JSON object with every field of the result.
std::string toJson(const BenchResult& r);
/// Human-readable lines.
std::string toText(const BenchResult& r);

}  // namespace dem::render
