#include "core/simd/arch.hpp"

#include "core/simd/wide.hpp"

namespace dem {

const char* archName() { return Arch::name(); }

}  // namespace dem
