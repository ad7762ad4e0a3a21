/// `dem bench pack`: a settled, gravity-loaded packing timed after settling.
#include <algorithm>
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "core/error.hpp"
#include "core/scenes/packing.hpp"
#include "core/world.hpp"
#include "run_loop.hpp"

namespace dem::app {

namespace {

struct BenchOptions {
  std::size_t n = 20000;
  int threads = 1;
  int steps = 1000;
  int repeat = 3;
  double settle = 0.05;
  double friction = 0.0;
  bool json = false;
  std::string expectHash;
};

void benchPack(const BenchOptions& o) {
  PackingOptions po;
  po.particles = o.n;
  po.friction = o.friction;
  World w(packingScene(po));
  w.setThreads(o.threads);
  // Settle: the grains drop from a loose lattice and come to rest under gravity.
  double t0 = nowSeconds();
  w.advanceTo(o.settle);
  double settleWall = nowSeconds() - t0;
  double best = 1e300;
  std::uint64_t rebuilds0 = w.rebuilds();
  for (int r = 0; r < o.repeat; ++r) {
    double s = nowSeconds();
    for (int k = 0; k < o.steps; ++k) w.step();
    best = std::min(best, nowSeconds() - s);
  }
  Diagnostics d = w.diagnostics();
  double n = static_cast<double>(w.particles().size());
  double pps = n * o.steps / best;
  double pairContacts = static_cast<double>(d.contacts - d.wallContacts);
  double nsPerContact = best * 1e9 / o.steps / std::max(1.0, pairContacts);
  std::uint64_t hash = w.stateHash();
  std::string hashHex = fmt::format("{:016x}", hash);
  double bytes = static_cast<double>(w.stateBytes()) / n;
  if (o.json) {
    std::printf("{\"bench\": \"pack\", \"particles\": %zu, \"steps\": %d, \"repeat\": %d, \"threads\": %d, \"kernel\": \"scalar\", "
                "\"arch\": \"%s\", \"friction\": %g, \"dt\": %g, \"particle_steps_per_s\": %.6g, \"ns_per_contact\": %.4g, "
                "\"contacts_per_particle\": %.3f, \"bytes_per_particle\": %.1f, \"rebuilds\": %llu, \"settle_s\": %g, "
                "\"settle_wall_s\": %.2f, \"state_hash\": \"%s\"}\n",
                w.particles().size(), o.steps, o.repeat, w.threads(), archName(), o.friction, w.timeStep().dt, pps,
                nsPerContact, pairContacts / n, bytes, static_cast<unsigned long long>(w.rebuilds() - rebuilds0), o.settle,
                settleWall, hashHex.c_str());
  } else {
    std::printf("build: kernel scalar, arch %s, %d threads\n", archName(), w.threads());
    std::printf("pack: %zu grains, friction %g, %d steps x %d repeats (min), dt %g s\n", w.particles().size(), o.friction,
                o.steps, o.repeat, w.timeStep().dt);
    std::printf("  %.4g particle-steps/s, %.3g ns per contact, %.2f contacts per particle, %.0f bytes per particle\n", pps,
                nsPerContact, pairContacts / n, bytes);
    std::printf("  state_hash %s\n", hashHex.c_str());
  }
  if (!o.expectHash.empty() && o.expectHash != hashHex)
    throw Error(fmt::format("--expect-hash {}: state hash is {}", o.expectHash, hashHex));
}

}  // namespace

void addBenchCommands(CLI::App& bench) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* p = bench.add_subcommand("pack", "Settled dense packing in a walled box (paper Table 1 parameters)");
  p->add_option("--n", o->n, "Number of grains")->check(CLI::PositiveNumber);
  p->add_option("--threads", o->threads, "Threads (0: all cores)")->check(CLI::NonNegativeNumber);
  p->add_option("--steps", o->steps, "Timed steps per repeat")->check(CLI::PositiveNumber);
  p->add_option("--repeat", o->repeat, "Repeats (the minimum is reported)")->check(CLI::PositiveNumber);
  p->add_option("--settle", o->settle, "Simulated settling time before timing, s")->check(CLI::NonNegativeNumber);
  p->add_option("--friction", o->friction, "Coulomb friction (> 0 runs the history kernel)")->check(CLI::NonNegativeNumber);
  p->add_option("--expect-hash", o->expectHash, "Fail unless the final state hash equals this");
  p->add_flag("--json", o->json, "Print one JSON object");
  p->callback([o]() { benchPack(*o); });
}

}  // namespace dem::app
