// Small-size throughput benchmark in the suite: prints figures, asserts only what noise cannot flip.
#include <chrono>
#include <cstdio>

#include <catch2/catch.hpp>

#include "core/scenes/packing.hpp"
#include "core/world.hpp"
#include "support/helpers.hpp"

using namespace dem;

TEST_CASE("bench: packing throughput at small size, 1 vs 2 threads", "[bench]") {
  for (double mu : {0.0, 0.5}) {
    PackingOptions po;
    po.particles = 8000;
    po.friction = mu;
    double rate[2];
    std::uint64_t hash[2];
    for (int t = 1; t <= 2; ++t) {
      World w(packingScene(po));
      w.setThreads(t);
      for (int k = 0; k < 200; ++k) w.step();  // warm-up
      auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < 400; ++k) w.step();
      double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rate[t - 1] = 400.0 * static_cast<double>(w.particles().size()) / s;
      hash[t - 1] = w.stateHash();
    }
    std::printf("bench pack n=8000 friction=%.1f (%s): 1 thread %.3g particle-steps/s, 2 threads %.3g (x%.2f)\n", mu,
                archName(), rate[0], rate[1], rate[1] / rate[0]);
    CHECK(hash[0] == hash[1]);
  }
}
