/// `dem-bench`: the `dem bench pack|scaling` commands without the renderer, so the binary needs
/// no OSMesa, libpng or FFmpeg and can be carried to a bare many-core machine with the few
/// shared libraries it does need (scripts/device_scaling.sh stages them).
#include "commands.hpp"
#include "malloc_env.hpp"
#include "omp_env.hpp"
#include "process_comm.hpp"

int main(int argc, char** argv) {
  dem::app::ensurePassiveOpenMpWait(argv);  // as dem; scripts/device_scaling.sh sets ACTIVE itself
  dem::app::returnLargeBlocksToSystem();
  dem::app::startProcesses(&argc, &argv);
  CLI::App app{"dem-bench: the dem throughput benchmarks without the renderer"};
  app.require_subcommand(1);
  CLI::App* bench = app.add_subcommand("bench", "Throughput benchmarks (figures printed, not asserted)");
  bench->require_subcommand(1);
  dem::app::addBenchCommands(*bench);
  return dem::app::finishProcesses(dem::app::parseAndRun(app, argc, argv, "dem-bench"));
}
