#pragma once
/// Large blocks go back to the system as soon as they are freed.
///
/// glibc maps a large block of its own and unmaps it when freed, but once such a block has been
/// freed it raises that threshold to the block's size (up to 32 MB), and later blocks come from
/// the heap, where memory freed below the top stays resident. A rebuild frees and allocates
/// columns of several MB (the sort's copies, the kept slip history), so at 1M grains with
/// friction 0.5 a run that settles (rebuilds) peaked at 365 B a grain of RSS against 324 B of
/// state; with the threshold fixed at 1 MB it peaked at 327 B (dev machine, the same run). Every
/// column of a few-thousand-grain scene is smaller than 1 MB, so those are unaffected. A
/// threshold the user sets (MALLOC_MMAP_THRESHOLD_, or mmap_threshold in GLIBC_TUNABLES) is left
/// alone.
#include <cstdlib>
#include <cstring>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace dem::app {

/// Call at the start of main().
inline void returnLargeBlocksToSystem() {
#if defined(__GLIBC__)
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") != nullptr) return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::strstr(tunables, "mmap_threshold") != nullptr) return;
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
#endif
}

}  // namespace dem::app
