/// Instantiates every kernel variant and the table that picks one per run.
#include "core/integrate/kernels.hpp"

#include <array>
#include <utility>

namespace dem {

namespace {
template <std::uint32_t Bits, KernelKind K>
constexpr KernelEntry entry() {
  constexpr EffectSet e{Bits};
  if constexpr (K == KernelKind::Simd) return {&kickDrift<e>, &computeForcesSimd<e>};
  else return {&kickDrift<e>, &computeForces<e>};
}
template <KernelKind K, std::size_t... I>
constexpr std::array<KernelEntry, sizeof...(I)> makeTable(std::index_sequence<I...>) {
  return {entry<static_cast<std::uint32_t>(I), K>()...};
}
constexpr auto kScalarTable = makeTable<KernelKind::Scalar>(std::make_index_sequence<kKernelVariants>{});
constexpr auto kSimdTable = makeTable<KernelKind::Simd>(std::make_index_sequence<kKernelVariants>{});
}  // namespace

const KernelEntry& kernelFor(EffectSet set, KernelKind kind) {
  return (kind == KernelKind::Simd ? kSimdTable : kScalarTable)[set.bits & kKernelEffectMask];
}

}  // namespace dem
