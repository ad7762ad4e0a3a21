#include "process_comm.hpp"

#include <cstdio>
#include <memory>

#ifdef DEM_HAVE_MPI
#include "core/parallel/mpi_comm.hpp"
#endif

namespace dem::app {

namespace {
#ifdef DEM_HAVE_MPI
std::unique_ptr<MpiComm>& comm() {
  static std::unique_ptr<MpiComm> c;
  return c;
}
#endif
}  // namespace

void startProcesses([[maybe_unused]] int* argc, [[maybe_unused]] char*** argv) {
#ifdef DEM_HAVE_MPI
  if (!launchedByMpi()) return;
  comm() = std::make_unique<MpiComm>(argc, argv);
  // Rank 0 prints the run's results; the others' standard output would repeat them. Their
  // errors still reach standard error.
  if (comm()->rank() != 0 && std::freopen("/dev/null", "w", stdout) == nullptr) std::fclose(stdout);
#endif
}

const Comm* processComm() {
#ifdef DEM_HAVE_MPI
  return comm().get();
#else
  return nullptr;
#endif
}

int processCount() { return processComm() ? processComm()->size() : 1; }

bool leadProcess() { return processComm() == nullptr || processComm()->rank() == 0; }

int finishProcesses(int code) {
#ifdef DEM_HAVE_MPI
  if (comm() && comm()->size() > 1 && code != 0) comm()->abort(code);
  comm().reset();
#endif
  return code;
}

}  // namespace dem::app
