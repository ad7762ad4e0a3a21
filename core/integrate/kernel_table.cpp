/// Picks a kernel variant per run from the tables of each law (kernels_<law>.cpp).
#include "core/integrate/kernel_table.hpp"

#include "core/contact/laws.hpp"

namespace dem {

const KernelEntry& kernelFor(EffectSet set, KernelKind kind, LawKind law) {
  const LawTable& t = withLaw(law, [](auto l) -> const LawTable& { return lawTable<decltype(l)>(); });
  const auto& table = kind == KernelKind::Simd ? t.simd : kind == KernelKind::ScalarFp64 ? t.fp64 : t.scalar;
  return table[kernelIndex(set)];
}

}  // namespace dem
