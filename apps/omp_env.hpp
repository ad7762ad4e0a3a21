#pragma once
/// OpenMP wait policy for a shared 2-core machine.
///
/// libgomp's default is to spin at barriers. When anything else runs (a build, the renderer's
/// encoder, a second job), a spinning thread holds a core the other needs and every barrier waits
/// for a time slice: measured on the 2-core dev machine under a concurrent build, the dryer at
/// 4500 grains ran 2 threads at 1.7e6 particle-steps/s vs 1.03e7 on 1 thread (6x slower);
/// with OMP_WAIT_POLICY=PASSIVE 2 threads ran 1.12e7, no worse than 1 thread. libgomp reads the
/// variable when it loads, before main(), so the program re-executes itself once with it set.
/// A user's own OMP_WAIT_POLICY is left alone.
#include <unistd.h>

#include <cstdlib>

namespace dem::app {

/// Call first in main(); returns only if no re-exec was needed or it failed.
inline void ensurePassiveOpenMpWait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  if (::setenv("OMP_WAIT_POLICY", "PASSIVE", 1) != 0) return;
  ::execv("/proc/self/exe", argv);  // on failure: carry on with the default policy
}

}  // namespace dem::app
