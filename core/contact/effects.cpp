#include "core/contact/effects.hpp"

#include <iterator>

namespace dem {

std::vector<std::string> effectNames(EffectSet set) {
  static const char* kNames[] = {"gravity",      "normal_damping",     "friction",    "planar_2d",
                                 "moving_walls", "rolling_resistance", "history_free"};
  std::vector<std::string> out;
  for (std::uint32_t b = 0; b < std::size(kNames); ++b)
    if (set.bits & (1u << b)) out.emplace_back(kNames[b]);
  return out;
}

}  // namespace dem
