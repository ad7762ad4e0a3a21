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

/// A probe that samples every `every` seconds of simulated time from `start` on. The schedule
/// depends on the time alone, so the processes of a split run that do not sample keep it with
/// skip() while rank 0 samples the gathered world (apps/cmd_run.cpp).
class SampledProbe : public Probe {
 public:
  /// Samples when one is due, then moves the schedule past w's time.
  void afterStep(const World& w, StepStatus status) final;
  /// Whether a sample is due at w's time (within half a step).
  bool due(const World& w) const;
  /// Moves the schedule past w's time without sampling.
  void skip(const World& w);

 protected:
  SampledProbe(double every, double start) : every_(every), start_(start), next_(start) {}
  virtual void sample(const World& w) = 0;
  double every_, start_, next_;  // s
};

}  // namespace dem
