#include "render/overlay.hpp"

#include <algorithm>
#include <cstdio>

namespace dem::render {

namespace {

constexpr int kGlyphW = 5, kGlyphH = 7;
constexpr int kAdvance = kGlyphW + 1;
constexpr int kLine = kGlyphH + 3;

// ASCII 32..126, 7 rows of 5 columns each, '#' = ink. Drawn for this project.
constexpr const char* kGlyphs[95] = {
    "..................................." /*   */, "..#....#....#....#....#.........#.." /* ! */,
    ".#.#..#.#.........................." /* " */, ".#.#..#.#.#####.#.#.#####.#.#..#.#." /* # */,
    "..#...####.#....###....#.####...#.." /* $ */, "##...##..#...#...#...#...#..##...##" /* % */,
    ".##..#..#.#.#...#...#.#.##..#..##.#" /* & */, "..#....#..........................." /* ' */,
    "...#...#...#....#....#.....#.....#." /* ( */, ".#.....#.....#....#....#...#...#..." /* ) */,
    ".......#..#.#.#.###.#.#.#..#......." /* * */, ".......#....#..#####..#....#......." /* + */,
    "....................##....#...#...." /* , */, "...............#####..............." /* - */,
    "..........................##...##.." /* . */, ".........#...#...#...#...#........." /* / */,
    ".###.#...##..###.#.###..##...#.###." /* 0 */, "..#...##....#....#....#....#...###." /* 1 */,
    ".###.#...#....#...#...#...#...#####" /* 2 */, "#####...#...#.....#.....##...#.###." /* 3 */,
    "...#...##..#.#.#..#.#####...#....#." /* 4 */, "######....####.....#....##...#.###." /* 5 */,
    "..##..#...#....####.#...##...#.###." /* 6 */, "#####....#...#...#...#....#....#..." /* 7 */,
    ".###.#...##...#.###.#...##...#.###." /* 8 */, ".###.#...##...#.####....#...#..##.." /* 9 */,
    "......##...##.......##...##........" /* : */, "......##...##.......##....#...#...." /* ; */,
    "...#...#...#...#.....#.....#.....#." /* < */, "..........#####.....#####.........." /* = */,
    ".#.....#.....#.....#...#...#...#..." /* > */, ".###.#...#....#...#...#.........#.." /* ? */,
    ".###.#...#....#.##.##.#.##.#.#.###." /* @ */, ".###.#...##...#######...##...##...#" /* A */,
    "####.#...##...#####.#...##...#####." /* B */, ".###.#...##....#....#....#...#.###." /* C */,
    "###..#..#.#...##...##...##..#.###.." /* D */, "######....#....####.#....#....#####" /* E */,
    "######....#....####.#....#....#...." /* F */, ".###.#...##....#.####...##...#.####" /* G */,
    "#...##...##...#######...##...##...#" /* H */, ".###...#....#....#....#....#...###." /* I */,
    "..###...#....#....#....#.#..#..##.." /* J */, "#...##..#.#.#..##...#.#..#..#.#...#" /* K */,
    "#....#....#....#....#....#....#####" /* L */, "#...###.###.#.##.#.##...##...##...#" /* M */,
    "#...##...###..##.#.##..###...##...#" /* N */, ".###.#...##...##...##...##...#.###." /* O */,
    "####.#...##...#####.#....#....#...." /* P */, ".###.#...##...##...##.#.##..#..##.#" /* Q */,
    "####.#...##...#####.#.#..#..#.#...#" /* R */, ".#####....#.....###.....#....#####." /* S */,
    "#####..#....#....#....#....#....#.." /* T */, "#...##...##...##...##...##...#.###." /* U */,
    "#...##...##...##...##...#.#.#...#.." /* V */, "#...##...##...##.#.##.#.##.#.#.#.#." /* W */,
    "#...##...#.#.#...#...#.#.#...##...#" /* X */, "#...##...#.#.#...#....#....#....#.." /* Y */,
    "#####....#...#...#...#...#....#####" /* Z */, ".###..#....#....#....#....#....###." /* [ */,
    ".....#.....#.....#.....#.....#....." /* \ */, ".###....#....#....#....#....#..###." /* ] */,
    "..#...#.#.#...#...................." /* ^ */, "..............................#####" /* _ */,
    ".#.....#..........................." /* ` */, "...........###.....#.#####...#.####" /* a */,
    "#....#....#.##.##..##...##...#####." /* b */, "...........###.#....#....#...#.###." /* c */,
    "....#....#.##.##..###...##...#.####" /* d */, "...........###.#...#######.....###." /* e */,
    "..##..#..#.#...###...#....#....#..." /* f */, "...........#####...#.####....#.###." /* g */,
    "#....#....#.##.##..##...##...##...#" /* h */, "..#........##....#....#....#...###." /* i */,
    "...#........##....#....#.#..#..##.." /* j */, "#....#....#..#.#.#..##...#.#..#..#." /* k */,
    ".##....#....#....#....#....#...###." /* l */, "..........##.#.#.#.##.#.##...##...#" /* m */,
    "..........#.##.##..##...##...##...#" /* n */, "...........###.#...##...##...#.###." /* o */,
    "..........####.#...#####.#....#...." /* p */, "...........##.##..##.####....#....#" /* q */,
    "..........#.##.##..##....#....#...." /* r */, "...........###.#.....###.....#####." /* s */,
    ".#....#...###...#....#....#..#..##." /* t */, "..........#...##...##...##..##.##.#" /* u */,
    "..........#...##...##...#.#.#...#.." /* v */, "..........#...##...##.#.##.#.#.#.#." /* w */,
    "..........#...#.#.#...#...#.#.#...#" /* x */, "..........#...##...#.####....#.###." /* y */,
    "..........#####...#...#...#...#####" /* z */, "...#...#....#...#......#....#....#." /* { */,
    "..#....#....#....#....#....#....#.." /* | */, ".#.....#....#.....#...#....#...#..." /* } */,
    "...........#...#.#.#...#..........." /* ~ */};

const char* glyph(char c) {
  unsigned u = static_cast<unsigned char>(c);
  if (u < 32 || u > 126) u = '?';
  return kGlyphs[u - 32];
}

}  // namespace

void fillRect(Image& image, int x0, int y0, int w, int h, Rgb c, int alpha) {
  int x1 = std::min(image.width, x0 + w), y1 = std::min(image.height, y0 + h);
  x0 = std::max(0, x0);
  y0 = std::max(0, y0);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      std::uint8_t* p = image.at(x, y);
      p[0] = static_cast<std::uint8_t>((c.r * alpha + p[0] * (255 - alpha)) / 255);
      p[1] = static_cast<std::uint8_t>((c.g * alpha + p[1] * (255 - alpha)) / 255);
      p[2] = static_cast<std::uint8_t>((c.b * alpha + p[2] * (255 - alpha)) / 255);
      p[3] = 255;
    }
}

void drawBox(Image& image, int x, int y, int w, int h, int scale) {
  fillRect(image, x, y, w, h, {255, 255, 255}, 215);
  const Rgb edge{120, 120, 120};
  fillRect(image, x, y, w, std::max(1, scale / 2), edge, 255);
  fillRect(image, x, y + h - std::max(1, scale / 2), w, std::max(1, scale / 2), edge, 255);
  fillRect(image, x, y, std::max(1, scale / 2), h, edge, 255);
  fillRect(image, x + w - std::max(1, scale / 2), y, std::max(1, scale / 2), h, edge, 255);
}

int textHeight(int scale) { return kGlyphH * scale; }

int overlayScale(const Image& image) { return std::max(1, image.height / 360); }

namespace {
constexpr Rgb kInk{20, 20, 20};
}  // namespace

int textWidth(const std::string& text, int scale) {
  return text.empty() ? 0 : static_cast<int>(text.size()) * kAdvance * scale - scale;
}

void drawText(Image& image, int x, int y, const std::string& text, Rgb colour, int scale) {
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char* g = glyph(text[k]);
    int gx = x + static_cast<int>(k) * kAdvance * scale;
    for (int row = 0; row < kGlyphH; ++row)
      for (int col = 0; col < kGlyphW; ++col)
        if (g[row * kGlyphW + col] == '#')
          fillRect(image, gx + col * scale, y + row * scale, scale, scale, colour, 255);
  }
}

void drawOverlay(Image& image, double time, const Legend& legend) {
  const int s = overlayScale(image);
  const int pad = 3 * s;
  // Sim time, top left.
  char buf[64];
  std::snprintf(buf, sizeof buf, "t = %.3f s", time);
  std::string clock = buf;
  drawBox(image, pad, pad, textWidth(clock, s) + 2 * pad, kGlyphH * s + 2 * pad, s);
  drawText(image, 2 * pad, 2 * pad, clock, kInk, s);

  // Legend, top right: title, then swatches or a ramp with its end values.
  int width = textWidth(legend.title, s);
  const int swatch = kGlyphH * s;
  const int rampW = 60 * s;
  int rows = 1;
  if (legend.ramp.empty()) {
    for (const auto& [c, label] : legend.categories) width = std::max(width, swatch + 2 * s + textWidth(label, s));
    rows += static_cast<int>(legend.categories.size());
  } else {
    width = std::max({width, rampW, textWidth(legend.rampLow + "  " + legend.rampHigh, s)});
    rows += 2;
  }
  const int h = rows * kLine * s - 3 * s + 2 * pad;
  const int x0 = image.width - pad - width - 2 * pad, y0 = pad;
  drawBox(image, x0, y0, width + 2 * pad, h, s);
  int x = x0 + pad, y = y0 + pad;
  drawText(image, x, y, legend.title, kInk, s);
  y += kLine * s;
  if (legend.ramp.empty()) {
    for (const auto& [c, label] : legend.categories) {
      fillRect(image, x, y, swatch, swatch, c, 255);
      drawText(image, x + swatch + 2 * s, y, label, kInk, s);
      y += kLine * s;
    }
  } else {
    const int n = static_cast<int>(legend.ramp.size());
    for (int i = 0; i < rampW; ++i) fillRect(image, x + i, y, 1, swatch, legend.ramp[i * n / rampW], 255);
    y += kLine * s;
    drawText(image, x, y, legend.rampLow, kInk, s);
    drawText(image, x + width - textWidth(legend.rampHigh, s), y, legend.rampHigh, kInk, s);
  }
}

}  // namespace dem::render
