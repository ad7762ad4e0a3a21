/// The `dem` command line: parse, dispatch, turn errors into one line and an exit code.
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "core/error.hpp"
#include "omp_env.hpp"

int main(int argc, char** argv) {
  dem::app::ensurePassiveOpenMpWait(argv);
  CLI::App app{"dem: a SIMD discrete element engine with a headless renderer"};
  app.require_subcommand(1);
  dem::app::addRunCommands(app);
  dem::app::addRenderCommands(app);
  CLI::App* bench = app.add_subcommand("bench", "Throughput benchmarks (figures printed, not asserted)");
  bench->require_subcommand(1);
  dem::app::addBenchCommands(*bench);
  dem::app::addBenchRenderCommands(*bench);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : dem::app::kExitUsage;
  } catch (const dem::Error& e) {
    std::fprintf(stderr, "dem: error: %s\n", e.what());
    return dem::app::kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem: error: %s\n", e.what());
    return dem::app::kExitFailure;
  }
  return 0;
}
