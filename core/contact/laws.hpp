#pragma once
/// Every contact law the kernels are instantiated for, and the dispatch from a LawKind to its
/// type. A new law is a header with a struct of the LinearLaw interface, one entry in LawKind
/// and forEachLaw, and an instantiation file (core/integrate/kernels_<law>.cpp).
#include "core/contact/coefficients.hpp"
#include "core/contact/hertz_mindlin_law.hpp"
#include "core/contact/linear_law.hpp"

namespace dem {

/// Calls f(Law{}) with the law type of kind k.
template <class F>
inline decltype(auto) withLaw(LawKind k, F&& f) {
  switch (k) {
    case LawKind::LinearPair:
      return f(LinearPairLaw{});
    case LawKind::HertzMindlin:
      return f(HertzMindlinLaw{});
    case LawKind::Linear:
      break;
  }
  return f(LinearLaw{});
}

}  // namespace dem
