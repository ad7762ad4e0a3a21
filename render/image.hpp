#pragma once
/// An 8-bit RGBA image, rows top to bottom, tightly packed.
#include <cstdint>
#include <vector>

namespace dem::render {

/// RGBA8 pixels, row 0 at the top; alpha is 255 everywhere the renderer writes.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4

  /// Allocates (contents unspecified when growing).
  void resize(int w, int h) {
    width = w;
    height = h;
    rgba.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  }
  /// Pointer to pixel (x, y).
  std::uint8_t* at(int x, int y) { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
  const std::uint8_t* at(int x, int y) const { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
};

}  // namespace dem::render
