#include "core/scenario/release.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/validate.hpp"

namespace dem {

Release::Release(const ReleaseSpec& spec, const std::vector<Wall>& walls) : spec_(spec) {
  if (spec_.action == ReleaseSpec::Action::None) return;
  auto it = std::find_if(walls.begin(), walls.end(), [&](const Wall& w) { return w.name == spec_.wall; });
  if (it == walls.end()) throw Error(fmt::format("release.wall: no wall named '{}'", spec_.wall));
  requireNonNegative(spec_.time, "release.time");
}

void Release::apply(std::vector<Wall>& walls) {
  released_ = true;
  for (Wall& w : walls)
    if (w.name == spec_.wall) {
      if (spec_.action == ReleaseSpec::Action::Remove)
        w.active = false;
      else
        w.velocity = spec_.velocity;
    }
}

}  // namespace dem
