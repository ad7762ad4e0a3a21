/// Frame hooks: no renderer wired yet; `dem run` writes no pictures.
#include "frame_hooks.hpp"

namespace dem::app {

void addFrameOptions(CLI::App&, FrameOptions&) {}

std::unique_ptr<FrameHooks> makeFrameHooks(const FrameOptions&, const World&) { return nullptr; }

}  // namespace dem::app
