#include "core/scenario/probe.hpp"

#include <cmath>

#include "core/world.hpp"

namespace dem {

void SampledProbe::afterStep(const World& w, StepStatus) {
  if (!due(w)) return;
  sample(w);
  skip(w);
}

bool SampledProbe::due(const World& w) const { return w.time() + 0.5 * w.timeStep().dt >= next_; }

void SampledProbe::skip(const World& w) {
  next_ = start_ + (std::floor((w.time() + 0.5 * w.timeStep().dt - start_) / every_) + 1.0) * every_;
}

}  // namespace dem
