#pragma once
/// Videos side by side: `dem compose` (an A/B comparison, e.g. the dryer with and without its
/// guide plates, as one video).
#include <string>
#include <vector>

#include "render/video_writer.hpp"

namespace dem::render {

/// What composeVideos wrote.
struct ComposeResult {
  long frames = 0;
  int width = 0, height = 0;
  double fps = 0;
  std::string codec;
};

/// Decodes `inputs` frame by frame and writes them side by side, left to right, to `output`
/// (any path VideoWriter takes, "-" included), each tile labelled at its bottom left with
/// labels[k] where one is given and not empty. The inputs must have one height and one frame
/// rate (the first's is the output's); an input that ends first holds its last frame until the
/// longest ends. Throws dem::Error naming the input or the field; nothing is left under
/// `output` then.
ComposeResult composeVideos(const std::vector<std::string>& inputs, const std::vector<std::string>& labels,
                            const std::string& output, VideoOptions options);

}  // namespace dem::render
