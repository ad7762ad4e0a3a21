/// The `dem` command line: parse, dispatch, turn errors into one line and an exit code.
#include "commands.hpp"
#include "malloc_env.hpp"
#include "omp_env.hpp"
#include "process_comm.hpp"

int main(int argc, char** argv) {
  dem::app::ensurePassiveOpenMpWait(argv);
  dem::app::returnLargeBlocksToSystem();
  dem::app::startProcesses(&argc, &argv);
  CLI::App app{"dem: a SIMD discrete element engine with a headless renderer"};
  app.require_subcommand(1);
  dem::app::addRunCommands(app);
  dem::app::addRenderCommands(app);
  dem::app::addAccuracyCommands(app);
  dem::app::addReportCommands(app);
  dem::app::addSweepCommands(app);
  CLI::App* bench = app.add_subcommand("bench", "Throughput benchmarks (figures printed, not asserted)");
  bench->require_subcommand(1);
  dem::app::addBenchCommands(*bench);
  dem::app::addBenchRenderCommands(*bench);
  dem::app::addBenchDemosCommand(*bench);
  return dem::app::finishProcesses(dem::app::parseAndRun(app, argc, argv, "dem"));
}
