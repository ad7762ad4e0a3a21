/// What both fuzz targets do with a world they got: hash it, then step it a few times as a run
/// would, stopping where the run stops (a non-finite state, which `dem run` reports and exits on).
#pragma once

#include <cstddef>

#include "core/world.hpp"

namespace dem::fuzz {

/// Steps per input: enough for a rebuild, an emitter batch or a release to fall due in a small
/// scene, few enough that an input stays well under a millisecond for the tiny seed scenes.
constexpr int kSteps = 20;
/// Neighbour slots past which stepping stops: a step costs a pass over them, and a fuzzed size
/// ratio of thousands (one grain of 60 m among 4 mm ones: every grain in one grid cell) makes
/// millions, slow under the sanitizers but not a hang.
constexpr std::size_t kMaxSlots = 200000;

inline void stepBriefly(World& world) {
  (void)world.stateHash();
  for (int k = 0; k < kSteps && world.neighborSlots() <= kMaxSlots; ++k)
    if (any(world.step(), StepStatus::NonFinite)) {
      (void)world.nonFiniteReport();
      return;
    }
  (void)world.stateHash();
}

}  // namespace dem::fuzz
