#include "render/options.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/error.hpp"

namespace dem::render {

ColourScheme parseColourScheme(const std::string& value, const std::string& option) {
  if (value == "layers") return ColourScheme::Layers;
  if (value == "halves") return ColourScheme::Halves;
  if (value == "speed") return ColourScheme::Speed;
  if (value == "age") return ColourScheme::Age;
  if (value == "size") return ColourScheme::Size;
  throw Error(option + ": '" + value + "' is not one of layers|halves|speed|age|size");
}

PanelKind parsePanelKind(const std::string& value, const std::string& option) {
  if (value == "none") return PanelKind::None;
  if (value == "auto") return PanelKind::Auto;
  if (value == "histogram") return PanelKind::Histogram;
  if (value == "discharge") return PanelKind::Discharge;
  if (value == "speed") return PanelKind::Speed;
  if (value == "surface") return PanelKind::Surface;
  throw Error(option + ": '" + value + "' is not one of none|auto|histogram|discharge|speed|surface");
}

int checkAa(int aa, const std::string& option) {
  if (aa != 1 && aa != 2 && aa != 4 && aa != 8)
    throw Error(option + ": " + std::to_string(aa) + " is not 1, 2, 4 or 8");
  return aa;
}

void parseAa(const std::string& value, ViewOptions& view, const std::string& option) {
  if (value == "edge") {
    view.aa = 1;
    view.edgeAa = true;
    return;
  }
  view.edgeAa = false;
  if (value.size() == 1 && value[0] >= '1' && value[0] <= '9') {
    view.aa = checkAa(value[0] - '0', option);
    return;
  }
  throw Error(option + ": '" + value + "' is not one of 1, 2, 4, 8 (samples per pixel) or edge");
}

void parseSize(const std::string& value, int& width, int& height, const std::string& option) {
  const auto x = value.find('x');
  char* end = nullptr;
  long w = 0, h = 0;
  bool ok = x != std::string::npos && x > 0;
  if (ok) {
    w = std::strtol(value.c_str(), &end, 10);
    ok = end == value.c_str() + x;
  }
  if (ok) {
    h = std::strtol(value.c_str() + x + 1, &end, 10);
    ok = *end == '\0' && end != value.c_str() + x + 1;
  }
  if (!ok || w <= 0 || h <= 0 || w > 16384 || h > 16384)
    throw Error(option + ": '" + value + "' is not WIDTHxHEIGHT (e.g. 1280x720)");
  if (w % 2 || h % 2) throw Error(option + ": '" + value + "' must have even width and height (yuv420p video)");
  width = static_cast<int>(w);
  height = static_cast<int>(h);
}

void autoFrameSize(double extentX, double extentY, int& width, int& height) {
  // Rounded to even sides (yuv420p); a degenerate extent counts as the other side's.
  const double ex = extentX > 0.0 && std::isfinite(extentX) ? extentX : 0.0;
  const double ey = extentY > 0.0 && std::isfinite(extentY) ? extentY : 0.0;
  const double aspect = ex > 0.0 && ey > 0.0 ? ex / ey : 1.0;
  auto even = [](double px, int most) {
    return std::clamp(2 * static_cast<int>(std::lround(px / 2.0)), kAutoMinSide, most);
  };
  if (aspect <= static_cast<double>(kAutoMaxWidth) / kAutoMaxHeight) {
    height = kAutoMaxHeight;
    width = even(kAutoMaxHeight * aspect, kAutoMaxWidth);
  } else {
    width = kAutoMaxWidth;
    height = even(kAutoMaxWidth / aspect, kAutoMaxHeight);
  }
}

const char* videoMuxer(const std::string& path, const std::string& option) {
  if (path == "-") return "mpegts";
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".mp4") return "mp4";
  if (ext == ".mkv") return "matroska";
  if (ext == ".ts") return "mpegts";
  throw Error(option + " " + path + ": " +
              (ext.empty() ? std::string("no extension") : "unknown extension '" + ext + "'") +
              " (use .mp4, .mkv, .ts, or - for MPEG-TS on standard output)");
}

const char* toString(ColourScheme scheme) {
  switch (scheme) {
    case ColourScheme::Layers:
      return "layers";
    case ColourScheme::Halves:
      return "halves";
    case ColourScheme::Speed:
      return "speed";
    case ColourScheme::Age:
      return "age";
    case ColourScheme::Size:
      return "size";
  }
  return "?";
}

const char* toString(PanelKind kind) {
  switch (kind) {
    case PanelKind::None:
      return "none";
    case PanelKind::Auto:
      return "auto";
    case PanelKind::Histogram:
      return "histogram";
    case PanelKind::Discharge:
      return "discharge";
    case PanelKind::Speed:
      return "speed";
    case PanelKind::Surface:
      return "surface";
  }
  return "?";
}

}  // namespace dem::render
