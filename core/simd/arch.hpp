#pragma once
/// The SIMD architecture the kernels were compiled for, by name, for reports (dem info, the
/// bench JSON) without the SIMD headers.

namespace dem {

/// "avx512bw", "avx2", "sse2" or "scalar".
const char* archName();

}  // namespace dem
