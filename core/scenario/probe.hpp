#pragma once
/// The seam for measurements: a probe reads the world after every step (and knows from the
/// status whether the step rebuilt the list, added or removed grains), and never changes it.
/// A new measure is a new Probe, registered with World::addProbe; World holds no measure code.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dem {

class World;
enum class StepStatus : std::uint32_t;

/// A measurement fed by the world.
class Probe {
 public:
  virtual ~Probe() = default;
  /// Called at the end of every World::step(), with that step's status.
  virtual void afterStep(const World& world, StepStatus status) = 0;
  /// A probe whose readings must outlive a restart names them: a checkpoint written with it
  /// (World::writeCheckpoint) keeps saveState() under this name, and World::restoreProbe hands
  /// the bytes back to restoreState() after a restart. "" (the default): nothing to keep.
  virtual std::string stateName() const { return ""; }
  virtual std::vector<std::byte> saveState() const { return {}; }
  /// Throws dem::Error where the bytes are not a state saveState() wrote.
  virtual void restoreState(const std::vector<std::byte>& bytes) { (void)bytes; }
};

}  // namespace dem
