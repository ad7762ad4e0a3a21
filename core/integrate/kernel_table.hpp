#pragma once
/// The kernel variants of one law, instantiated in core/integrate/kernels_<law>.cpp (one file a
/// law, so the build compiles them in parallel) and picked by kernelFor.
#include <array>
#include <utility>

#include "core/contact/laws.hpp"
#include "core/integrate/stepper.hpp"

namespace dem {

/// The variants of Law: one per effect bits, per kernel kind.
struct LawTable {
  std::array<KernelEntry, kKernelVariants> scalar, simd, fp64;
};
template <class Law>
const LawTable& lawTable();
template <>
const LawTable& lawTable<LinearLaw>();
template <>
const LawTable& lawTable<LinearPairLaw>();
template <>
const LawTable& lawTable<HertzMindlinLaw>();

}  // namespace dem

#ifdef DEM_KERNEL_INSTANCES
#include "core/integrate/kernels.hpp"
namespace dem::detail {
template <class Law, std::uint32_t Bits, KernelKind K>
constexpr KernelEntry entry() {
  constexpr EffectSet e{Bits};
  // The drift reads neither the rolling nor the history bit: its variants share one drift.
  constexpr EffectSet d{Bits & ~(static_cast<std::uint32_t>(Effect::RollingResistance) |
                                 static_cast<std::uint32_t>(Effect::HistoryFree))};
  if constexpr (K == KernelKind::Simd)
    return {&kickDrift<d>, &computeForcesSimd<Law, e>};
  else if constexpr (K == KernelKind::ScalarFp64)
    return {&kickDrift<d>, &computeForces<Law, e, double>};
  else
    return {&kickDrift<d>, &computeForces<Law, e, float>};
}
template <class Law, KernelKind K, std::size_t... I>
constexpr std::array<KernelEntry, sizeof...(I)> makeTable(std::index_sequence<I...>) {
  return {entry<Law, kernelBits(I), K>()...};
}
}  // namespace dem::detail
/// Defines lawTable<Law>: every combination of the kernel bits that can occur (rolling
/// resistance only with friction: 24 variants), every kernel kind.
#define DEM_LAW_TABLE(Law)                                                                            \
  template <>                                                                                         \
  const LawTable& lawTable<Law>() {                                                                   \
    static constexpr LawTable kTable{                                                                 \
        detail::makeTable<Law, KernelKind::Scalar>(std::make_index_sequence<kKernelVariants>{}),      \
        detail::makeTable<Law, KernelKind::Simd>(std::make_index_sequence<kKernelVariants>{}),        \
        detail::makeTable<Law, KernelKind::ScalarFp64>(std::make_index_sequence<kKernelVariants>{})}; \
    return kTable;                                                                                    \
  }
#endif
