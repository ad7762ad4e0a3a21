#pragma once
/// Errors at the boundaries (scene files, CLI, libraries) and hot-path invariants.
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace dem {

/// The one exception type: its message names the field or file, the value and the cause.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dem

/// Invariant that must hold in every build; aborts with the location (never throws on the hot path).
#define DEM_ASSERT(cond)                                                                \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "%s:%d: assertion failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                     \
    }                                                                                   \
  } while (0)

/// O(n) consistency check, compiled only with -DDEM_VALIDATE=ON.
#ifdef DEM_VALIDATE_ENABLED
#define DEM_VALIDATE(cond) DEM_ASSERT(cond)
#else
#define DEM_VALIDATE(cond) ((void)0)
#endif
