/// Instantiates every kernel variant and the table that picks one per run.
#include "core/integrate/kernels.hpp"

#include <array>
#include <utility>

namespace dem {

namespace {
template <std::uint32_t Bits>
constexpr KernelEntry entry() {
  constexpr EffectSet e{Bits};
  return {&kickDrift<e>, &kick<e>, &computeForces<e>};
}
template <std::size_t... I>
constexpr std::array<KernelEntry, sizeof...(I)> makeTable(std::index_sequence<I...>) {
  return {entry<static_cast<std::uint32_t>(I)>()...};
}
constexpr auto kTable = makeTable(std::make_index_sequence<kKernelVariants>{});
}  // namespace

const KernelEntry& kernelFor(EffectSet set) { return kTable[set.bits & kKernelEffectMask]; }

}  // namespace dem
