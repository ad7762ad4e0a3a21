#pragma once
/// Options of the renderer, the recorder and the one-shot PNG function.
#include <limits>
#include <string>

namespace dem::render {

/// How spheres are coloured.
enum class ColourScheme {
  Layers,  ///< by fill batch (paper Fig. 3): ordered bands show first-in first-out
  Halves,  ///< red/green by left/right half at a moment (paper Fig. 4): lateral mixing
  Speed,   ///< by |v|, 0..speedMax
  Age,     ///< by time spent in the scene since release (residence time during discharge)
  Size,    ///< by radius, the frame's smallest to its largest: size segregation
};

/// Colour set; ColourBlind uses Okabe-Ito categories and viridis ramps.
enum class Palette { Standard, ColourBlind };

/// Camera.
enum class ViewKind {
  Front,  ///< orthographic, looking along -z at the xy plane (the paper's figures)
  Orbit,  ///< perspective, orbiting the bounds' centre
};

/// How sphere depth is written. Exact ray-casts the surface (gl_FragDepth); Flat writes the
/// sphere's front point for the whole disk, so where spheres interpenetrate the nearer centre
/// wins instead of the true intersection curve (faster: early depth test, no gl_FragDepth).
enum class DepthMode { Exact, Flat };

/// Which primitive carries the impostors. Auto picks Points for the front view when every
/// sphere fits the largest point size, else Quads.
enum class SpherePath { Auto, Points, Quads };

/// Whether spheres hidden behind nearer ones (front and orbit views) or outside the view are
/// dropped on the CPU before submission. Culled frames are pixel-identical with Exact depth.
enum class Culling { On, Off };

/// Whether the sim time and the colour legend are drawn.
enum class Overlay { On, Off };

/// Which plot the panel at the bottom right draws from the frame's own grains (render/panel.hpp).
enum class PanelKind {
  None,       ///< no panel
  Auto,       ///< Histogram when the scene has one, else Discharge when it has an outlet, else Surface when it
              ///< samples its surface, else Speed without gravity, else None
  Histogram,  ///< grains per x-bin over the scene's histogram range, with the binomial C(n,k)/2^n
  Discharge,  ///< grains that crossed the outlet against time
  Speed,      ///< mean grain speed against time
  Surface,    ///< the free surface's angle seen along z against time (a drum's dynamic angle)
};

/// Everything that decides what one frame looks like.
struct ViewOptions {
  int width = 1280;  // px, even for video
  int height = 720;  // px, even for video
  ViewKind view = ViewKind::Front;
  double orbitYaw = 35.0;    // degrees about +y, Orbit only
  double orbitPitch = 25.0;  // degrees above the horizon, Orbit only
  double margin = 0.04;      // fraction of the frame left around the bounds
  ColourScheme colour = ColourScheme::Layers;
  Palette palette = Palette::Standard;
  /// s: left/right are fixed per particle id at the first frame with time >= this;
  /// NaN means at FrameInput::releaseTime. Before it, halves follow the current x.
  double halvesTime = std::numeric_limits<double>::quiet_NaN();
  double speedMax = 0.0;  // m/s, top of the speed ramp; 0 = sqrt(2 g H) of the bounds' height, or without
                          // gravity (PanelSpec::weightless) twice the first frame's mean speed
  double ageMax = 0.0;    // s, top of the age ramp; 0 = time since release
  DepthMode depth = DepthMode::Exact;
  SpherePath path = SpherePath::Auto;
  Culling culling = Culling::On;
  Overlay overlay = Overlay::On;
  PanelKind panel = PanelKind::None;
  /// Anti-aliasing: samples per pixel by GL multisampling (1, 2, 4 or 8; GL may give more than
  /// asked, llvmpipe 4 for 2). The sphere shader runs once per pixel and sets the samples its
  /// disk covers, so the cost is in sample memory, not in shading.
  int aa = 1;
  /// Edge anti-aliasing (with aa 1): each sphere's shader works out how much of a pixel on its
  /// rim its disk covers, and the read-back blends that pixel with the neighbour outside it.
  /// Walls and crossings of spheres stay as drawn. Costs 1.2-1.5x the frame at 100k spheres.
  bool edgeAa = false;
};

/// Video and PNG frame output of a run.
struct RecorderOptions {
  ViewOptions view;
  std::string videoPath;            // .mp4, .mkv or .ts file, or "-" (MPEG-TS to videoFd); empty = none
  int videoFd = 1;                  // the descriptor a "-" video goes to (standard output unless moved)
  int fps = 30;                     // frames per second of the video
  int crf = 23;                     // x264 constant rate factor (lower = better, bigger); mpeg4 maps it to qscale
  std::string preset = "veryfast";  // x264 preset
  std::string framesDir;            // PNG frames go here as frame_000000.png; empty = none
  int every = 1;                    // write a PNG every N-th frame added
  int pngLevel = 1;                 // zlib level 0..9 (1 with the SUB filter: ~2x faster than 6, same size)
};

/// Parses "layers|halves|speed|age|size"; throws dem::Error naming `option` and the value.
ColourScheme parseColourScheme(const std::string& value, const std::string& option = "--color");
/// Parses "none|auto|histogram|discharge|speed|surface"; throws dem::Error naming `option` and the value.
PanelKind parsePanelKind(const std::string& value, const std::string& option = "--panel");
/// Checks a sample count (1, 2, 4 or 8); throws dem::Error naming `option` and the value.
int checkAa(int aa, const std::string& option = "--aa");
/// The --aa option's help, shared by the commands that draw.
inline constexpr const char* kAaHelp =
    "Anti-aliasing: 1 (none, default), edge (sphere rims blended by their coverage: 1.2-1.5x the frame at 100k "
    "spheres, more at 10k), or 2, 4, 8 samples per pixel by GL multisampling (llvmpipe gives 4 for 2; "
    "2.5-3.5x the frame; walls smoothed too)";
/// Parses "1|2|4|8" (multisampling's samples per pixel) or "edge" (edge anti-aliasing) into
/// view.aa and view.edgeAa; throws dem::Error naming `option` and the value.
void parseAa(const std::string& value, ViewOptions& view, const std::string& option = "--aa");
/// Parses "WxH" (both positive and even); throws dem::Error naming `option` and the value.
void parseSize(const std::string& value, int& width, int& height, const std::string& option = "--size");
/// The largest frame `autoFrameSize` gives.
inline constexpr int kAutoMaxWidth = 1280, kAutoMaxHeight = 720;
/// The narrowest side it gives (px): the overlay's time and legend still fit.
inline constexpr int kAutoMinSide = 64;
/// `--size auto` for the front view: the largest frame within kAutoMaxWidth x kAutoMaxHeight
/// with the aspect of a scene `extentX` by `extentY` (m) wide and tall, even sides of at least
/// kAutoMinSide. The front camera adds the same fraction of margin to both sides, so the margin
/// does not change the aspect: a tall scene fills the height, a wide one the width.
void autoFrameSize(double extentX, double extentY, int& width, int& height);

/// The libavformat muxer a video path asks for: "mpegts" for "-" (standard output) and
/// ".ts", "mp4" for ".mp4", "matroska" for ".mkv" (extensions in any case). Throws dem::Error
/// naming `option` and the path for any other extension or none.
const char* videoMuxer(const std::string& path, const std::string& option = "--video");

/// Name of a scheme ("layers", ...).
const char* toString(ColourScheme scheme);
/// Name of a panel kind ("none", "histogram", ...).
const char* toString(PanelKind kind);

}  // namespace dem::render
