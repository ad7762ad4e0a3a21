#include "render/compose.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include <fmt/format.h>

#include "core/error.hpp"
#include "render/overlay.hpp"

namespace dem::render {

ComposeResult composeVideos(const std::vector<std::string>& inputs, const std::vector<std::string>& labels,
                            const std::string& output, VideoOptions options) {
  if (inputs.size() < 2) throw Error(fmt::format("dem compose: give two videos or more, got {}", inputs.size()));
  if (labels.size() > inputs.size())
    throw Error(fmt::format("--labels: {} labels for {} videos", labels.size(), inputs.size()));
  std::vector<std::unique_ptr<VideoReader>> readers;
  for (const std::string& path : inputs) readers.push_back(std::make_unique<VideoReader>(path));
  const int height = readers[0]->height();
  const double fps = readers[0]->fps();
  int width = 0;
  for (std::size_t k = 0; k < readers.size(); ++k) {
    const VideoReader& r = *readers[k];
    if (r.height() != height)
      throw Error(fmt::format("video {}: {} px high, but {} is {} px: the videos must have one height", inputs[k],
                              r.height(), inputs[0], height));
    if (std::abs(r.fps() - fps) > 1e-6 * fps)
      throw Error(fmt::format("video {}: {:g} frames/s, but {} has {:g}: the videos must have one frame rate",
                              inputs[k], r.fps(), inputs[0], fps));
    width += r.width();
  }
  if (!(fps >= 1.0)) throw Error(fmt::format("video {}: no frame rate in the container", inputs[0]));
  options.width = width + (width % 2);  // yuv420p: even (the pad column stays black)
  options.height = height + (height % 2);
  options.fps = static_cast<int>(std::lround(fps));
  std::vector<Image> tiles(readers.size());
  std::vector<bool> ended(readers.size(), false);
  // The first frame of every input before the output opens: an empty input is an error, not
  // an empty file.
  for (std::size_t k = 0; k < readers.size(); ++k)
    if (!readers[k]->next(tiles[k])) throw Error(fmt::format("video {}: holds no frame", inputs[k]));
  VideoWriter writer(output, options);
  Image frame;
  frame.resize(options.width, options.height);
  for (;;) {
    std::fill(frame.rgba.begin(), frame.rgba.end(), std::uint8_t{0});
    for (std::size_t i = 3; i < frame.rgba.size(); i += 4) frame.rgba[i] = 255;
    int x0 = 0;
    for (std::size_t k = 0; k < tiles.size(); ++k) {
      const Image& t = tiles[k];
      for (int y = 0; y < t.height; ++y)
        std::memcpy(frame.at(x0, y), t.at(0, y), static_cast<std::size_t>(t.width) * 4);
      if (k < labels.size() && !labels[k].empty()) {
        const int s = overlayScale(frame), pad = 3 * s;
        const int w = textWidth(labels[k], s) + 2 * pad, h = textHeight(s) + 2 * pad;
        const int bx = x0 + 2 * s, by = t.height - h - 2 * s;
        drawBox(frame, bx, by, w, h, s);
        drawText(frame, bx + pad, by + pad, labels[k], Rgb{20, 20, 20}, s);
      }
      x0 += t.width;
    }
    writer.addFrame(frame);
    bool any = false;
    for (std::size_t k = 0; k < readers.size(); ++k) {
      if (ended[k]) continue;
      Image next;
      if (readers[k]->next(next)) {
        if (next.width != tiles[k].width || next.height != tiles[k].height)
          throw Error(fmt::format("video {}: its frames change size ({}x{} to {}x{})", inputs[k], tiles[k].width,
                                  tiles[k].height, next.width, next.height));
        tiles[k] = std::move(next);
        any = true;
      } else {
        ended[k] = true;
      }
    }
    if (!any) break;
  }
  writer.finish();
  return {writer.frames(), options.width, options.height, fps, writer.codecName()};
}

}  // namespace dem::render
