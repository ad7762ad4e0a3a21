// Small-size throughput benchmark in the suite: prints figures, asserts only what noise cannot flip
// (equal state hashes: scalar vs SIMD and 1 vs 2 threads; the kernels agree bit for bit).
#include <chrono>
#include <cstdio>

#include <catch2/catch.hpp>

#include "core/scenes/packing.hpp"
#include "core/simd/arch.hpp"
#include "core/world.hpp"
#include "support/helpers.hpp"

using namespace dem;

TEST_CASE("bench: packing throughput at small size, scalar vs SIMD, 1 vs 2 threads", "[bench]") {
  for (double mu : {0.0, 0.5}) {
    PackingOptions po;
    po.particles = 8000;
    po.friction = mu;
    struct Case {
      KernelKind kind;
      int threads;
      double rate;
      std::uint64_t hash;
    };
    Case cases[] = {{KernelKind::Scalar, 1, 0, 0},
                    {KernelKind::Simd, 1, 0, 0},
                    {KernelKind::Scalar, 2, 0, 0},
                    {KernelKind::Simd, 2, 0, 0}};
    for (Case& c : cases) {
      World w(packingScene(po));
      w.setKernel(c.kind);
      w.setThreads(c.threads);
      REQUIRE(w.threadsUsed() == c.threads);
      for (int k = 0; k < 200; ++k) w.step();  // warm-up
      auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < 400; ++k) w.step();
      double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      c.rate = 400.0 * static_cast<double>(w.particles().size()) / s;
      c.hash = w.stateHash();
    }
    std::printf(
        "bench pack n=8000 friction=%.1f (arch %s): particle-steps/s scalar 1t %.3g, simd 1t %.3g (x%.2f), "
        "scalar 2t %.3g, simd 2t %.3g (x%.2f vs simd 1t)\n",
        mu, archName(), cases[0].rate, cases[1].rate, cases[1].rate / cases[0].rate, cases[2].rate, cases[3].rate,
        cases[3].rate / cases[1].rate);
    CHECK(cases[0].hash == cases[1].hash);
    CHECK(cases[1].hash == cases[2].hash);
    CHECK(cases[2].hash == cases[3].hash);
  }
}
