#pragma once
/// A run's energy account watched for energy the model cannot make. Every dissipative term of
/// the model (the dashpots, friction, rolling resistance, the clip) only takes energy away, so
/// the dissipated share of the account (EnergyBudget::dissipated) never falls in a sound run;
/// where it does, the integrator created that energy: a step too coarse for the contacts (the
/// contact's start and end within a step, a stiff wall), or a blow-up under way.
#include <optional>
#include <string>

#include "core/world.hpp"

namespace dem {

class EnergyWatch {
 public:
  /// The share of the energy that moved (below) that may be created before a warning. An
  /// elastic gas at a dt of a fiftieth of the contact time keeps its account within 0.2 %;
  /// restitution at such a step is off by a few per cent per contact, both ways.
  static constexpr double kTolerance = 0.02;

  /// Takes one series row. Returns a warning, once a run, when the dissipated energy has
  /// fallen below its largest value so far by more than kTolerance of the energy that moved:
  /// the largest kinetic plus elastic energy seen, the walls' work (its size) and that largest
  /// dissipated value.
  std::optional<std::string> observe(double time, const EnergyBudget& b);

  /// The largest fall of the dissipated energy so far, J, and its share of the energy that
  /// moved (0 for a sound run).
  double created() const { return created_; }
  double createdShare() const { return share_; }

 private:
  bool started_ = false, warned_ = false;
  double highest_ = 0.0, lively_ = 0.0, created_ = 0.0, share_ = 0.0;
};

}  // namespace dem
