// Domain decomposition under mpirun: the same state hash on 1, 2 and 3 processes (slabs that
// move at every build, grains that migrate with their friction history, contacts across the
// slab boundaries), and the refusals of what a split world does not do yet. Skipped, with a
// message, where the build has no MPI.
#include <regex>
#include <string>

#include <catch2/catch.hpp>

#include "support/helpers.hpp"

using namespace dem::test;

namespace {

#ifdef DEM_MPIEXEC
/// `mpirun -np R dem ARGS`, as root too (CI runs as root), more processes than cores allowed.
RunResult mpiDem(int ranks, const std::string& args) {
  return runProgram(std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 ") +
                        DEM_MPIEXEC + " -np " + std::to_string(ranks) + " " + DEM_EXE,
                    args);
}
#endif

std::string field(const std::string& json, const std::string& key) {
  std::smatch m;
  if (std::regex_search(json, m, std::regex("\"" + key + "\": *\"?([^,\"}]*)"))) return m[1];
  return "";
}

}  // namespace

TEST_CASE("mpi: the bench pack gives one process's state hash on 2 and 3 processes", "[mpi]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI (install libopenmpi-dev and openmpi-bin, configure with DEM_MPI=auto or on)");
#else
  for (const char* mu : {"0", "0.5"}) {
    // Settling from the loose lattice: grains fall, spread and spin across the slab bounds.
    const std::string args = std::string("bench pack --n 3000 --settle 0.02 --steps 40 --repeat 1 --json --friction ") + mu;
    RunResult one = runDem(args);
    REQUIRE(one.exitCode == 0);
    const std::string hash = field(one.output, "state_hash");
    REQUIRE(hash.size() == 16);
    for (int ranks : {2, 3}) {
      RunResult split = mpiDem(ranks, args);
      INFO(split.output);
      REQUIRE(split.exitCode == 0);
      CHECK(field(split.output, "ranks") == std::to_string(ranks));
      CHECK(field(split.output, "particles") == field(one.output, "particles"));
      CHECK(field(split.output, "state_hash") == hash);
    }
  }
#endif
}

TEST_CASE("mpi: a split world refuses what it does not do yet, by name, on every process", "[mpi]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  RunResult r = mpiDem(2, "bench pack --n 2000 --settle 0.001 --steps 1 --repeat 1 --cache " + scratchDir("mpi_cache"));
  CHECK(r.exitCode != 0);
  CHECK(r.output.find("--cache") != std::string::npos);
#endif
}
