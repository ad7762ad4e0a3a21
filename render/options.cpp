#include "render/options.hpp"

#include <cstdlib>

#include "core/error.hpp"

namespace dem::render {

ColourScheme parseColourScheme(const std::string& value, const std::string& option) {
  if (value == "layers") return ColourScheme::Layers;
  if (value == "halves") return ColourScheme::Halves;
  if (value == "speed") return ColourScheme::Speed;
  if (value == "age") return ColourScheme::Age;
  throw Error(option + ": '" + value + "' is not one of layers|halves|speed|age");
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

const char* toString(ColourScheme scheme) {
  switch (scheme) {
    case ColourScheme::Layers: return "layers";
    case ColourScheme::Halves: return "halves";
    case ColourScheme::Speed: return "speed";
    case ColourScheme::Age: return "age";
  }
  return "?";
}

}  // namespace dem::render
