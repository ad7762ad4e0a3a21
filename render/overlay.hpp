#pragma once
/// Text and legend drawn on the CPU into a finished frame, with a small embedded 5x7 font.
#include <string>

#include "render/colour.hpp"
#include "render/image.hpp"

namespace dem::render {

/// Draws `text` with its top-left corner at (x, y), each font pixel `scale` px square.
/// Characters outside printable ASCII draw as '?'. Clipped to the image.
void drawText(Image& image, int x, int y, const std::string& text, Rgb colour, int scale);
/// Width in px of `text` at `scale`.
int textWidth(const std::string& text, int scale);
/// Height in px of one line of text at `scale` (the glyph's 7 rows).
int textHeight(int scale);
/// Blends `colour` over the w x h rectangle at (x, y) with `alpha` (0..255). Clipped.
void fillRect(Image& image, int x, int y, int w, int h, Rgb colour, int alpha);
/// The overlay's translucent white box with a grey edge.
void drawBox(Image& image, int x, int y, int w, int h, int scale);
/// The overlay's font scale for an image (2 at 720p).
int overlayScale(const Image& image);

/// Draws the sim time (top left) and the legend (top right) on translucent white panels.
/// Font scale follows the image height (2 at 720p).
void drawOverlay(Image& image, double time, const Legend& legend);

}  // namespace dem::render
