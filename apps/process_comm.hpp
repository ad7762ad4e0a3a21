#pragma once
/// The processes a run is split over: `mpirun -np R dem ...` in a build with MPI (DEM_MPI)
/// gives every command one communicator; a plain `dem` is one process and never starts MPI.
#include "core/parallel/comm.hpp"

namespace dem::app {

/// Starts MPI when this process was launched by mpirun (main calls it first).
void startProcesses(int* argc, char*** argv);
/// The communicator, or nullptr for one process.
const Comm* processComm();
/// Processes in the run (1 without mpirun).
int processCount();
/// Whether this process prints and writes the run's results (rank 0, or the only one).
bool leadProcess();
/// Ends the run with `code`: a failure on one of several processes ends them all (the others
/// would wait for it in the next collective), success finalises MPI.
int finishProcesses(int code);

}  // namespace dem::app
