/// `dem-bench`: the `dem bench pack|scaling` commands without the renderer, so the binary needs
/// no OSMesa, libpng or FFmpeg and can be carried to a bare many-core machine with the few
/// shared libraries it does need (scripts/device_scaling.sh stages them).
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dem-bench: the dem throughput benchmarks without the renderer"};
  app.require_subcommand(1);
  CLI::App* bench = app.add_subcommand("bench", "Throughput benchmarks (figures printed, not asserted)");
  bench->require_subcommand(1);
  dem::app::addBenchCommands(*bench);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : dem::app::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem-bench: error: %s\n", e.what());
    return dem::app::kExitFailure;
  }
  return 0;
}
