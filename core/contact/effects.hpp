#pragma once
/// The effects a scene calls for. The stepper is instantiated per set and picked once per
/// run, so a frictionless scene runs code with no tangential or rotational work at all.
#include <cstdint>
#include <string>
#include <vector>

namespace dem {

/// One effect; the bits of an EffectSet.
enum class Effect : std::uint32_t {
  Gravity = 1u << 0,        ///< a body force g on every particle (gravity != 0)
  NormalDamping = 1u << 1,  ///< the viscous term of Eq. 3 (mu_n > 0 or restitution < 1)
  Friction = 1u << 2,       ///< Eq. 4: tangential history, Coulomb cap and rotation (friction > 0)
  Planar2D = 1u << 3,       ///< disks: motion confined to the xy plane (dimension = 2)
  MovingWalls = 1u << 4,    ///< some wall has a velocity (the metering bottom) or turns
  /// A rolling-resistance torque (rolling_friction > 0; only with Friction, whose spins it
  /// brakes): docs/MODEL.md, Rolling resistance.
  RollingResistance = 1u << 5,
  /// Friction without tangential history ([simulation] friction_history = "none"; only with
  /// Friction): no slip columns, a viscous stick capped by Coulomb (docs/MODEL.md, History-free
  /// friction).
  HistoryFree = 1u << 6,
};

/// A set of effects, usable as a template argument.
struct EffectSet {
  std::uint32_t bits = 0;
  constexpr bool has(Effect e) const { return (bits & static_cast<std::uint32_t>(e)) != 0; }
  constexpr EffectSet with(Effect e) const { return {bits | static_cast<std::uint32_t>(e)}; }
  constexpr bool operator==(const EffectSet&) const = default;
};

/// Number of kernel table entries: the four low bits, times RollingResistance (entry bit 4),
/// times HistoryFree (entry bit 5). MovingWalls only changes wall data, not code.
inline constexpr std::size_t kKernelVariants = 64;

/// Whether a set's kernels keep tangential history (slip columns): friction with history.
constexpr bool keepsHistory(EffectSet set) { return set.has(Effect::Friction) && !set.has(Effect::HistoryFree); }

/// The table entry of a set's kernel bits: bits 0-3 as they are, RollingResistance as bit 4,
/// HistoryFree as bit 5.
constexpr std::size_t kernelIndex(EffectSet set) {
  return (set.bits & 0xFu) | (set.has(Effect::RollingResistance) ? 16u : 0u) |
         (set.has(Effect::HistoryFree) ? 32u : 0u);
}
/// The kernel bits of table entry `index` (kernelIndex's inverse). An entry with the rolling or
/// the history-free bit but no Friction cannot occur (the scene refuses the first and drops the
/// second); it names the variant without that bit, so no kernel is built for it.
constexpr std::uint32_t kernelBits(std::size_t index) {
  const std::uint32_t low = static_cast<std::uint32_t>(index) & 0xFu;
  const bool friction = (low & static_cast<std::uint32_t>(Effect::Friction)) != 0;
  const bool rolling = (index & 16u) != 0 && friction, historyFree = (index & 32u) != 0 && friction;
  return low | (rolling ? static_cast<std::uint32_t>(Effect::RollingResistance) : 0u) |
         (historyFree ? static_cast<std::uint32_t>(Effect::HistoryFree) : 0u);
}

/// Names of the effects in a set, in bit order ("gravity", "normal_damping", ...).
std::vector<std::string> effectNames(EffectSet set);

}  // namespace dem
