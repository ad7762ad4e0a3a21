// Our own Catch2 main, with benchmarking enabled for the [.bench] cases.
#define CATCH_CONFIG_RUNNER
#define CATCH_CONFIG_ENABLE_BENCHMARKING
#include <catch2/catch.hpp>

#include "apps/omp_env.hpp"

int main(int argc, char** argv) {
  dem::app::ensurePassiveOpenMpWait(argv);
  return Catch::Session().run(argc, argv);
}
