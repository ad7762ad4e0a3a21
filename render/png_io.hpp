#pragma once
/// PNG files through libpng.
#include <string>

#include "render/image.hpp"

namespace dem::render {

/// Writes `image` as 8-bit RGB to `path` through a temporary file in the same folder, renamed
/// into place when complete, so an interrupted run never leaves a half-written PNG.
/// level: zlib 0..9; the SUB filter is used (level 1 + SUB: ~30 ms per 720p frame, about the
/// size of level 6 at 2-4x its speed). Throws dem::Error naming the file and libpng's message.
void writePng(const std::string& path, const Image& image, int level = 1);

/// Reads any PNG as RGBA8. Throws dem::Error naming the file and libpng's message.
Image readPng(const std::string& path);

}  // namespace dem::render
