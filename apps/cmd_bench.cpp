/// `dem bench pack` and `dem bench scaling`: a settled, gravity-loaded packing timed after
/// settling. Every figure names the build's SIMD arch, the kernel and the thread count.
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <memory>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "core/error.hpp"
#include "core/scenes/packing.hpp"
#include "core/simd/arch.hpp"
#include "core/world.hpp"
#include "process_comm.hpp"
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
  double rollingFriction = 0.0;
  std::string frictionHistory = "full";
  std::string kernel = "simd";
  bool json = false;
  std::string expectHash;
  std::string sizes = "10000,100000,1000000";
  std::string cache;       // folder for settled checkpoints (reused across runs)
  std::string lammpsData;  // write the settled packing as a LAMMPS data file
};

KernelKind parseKernel(const std::string& k) {
  if (k == "simd") return KernelKind::Simd;
  if (k == "scalar") return KernelKind::Scalar;
  if (k == "fp64") return KernelKind::ScalarFp64;
  throw Error(fmt::format("--kernel must be simd, scalar or fp64, got '{}'", k));
}

/// Peak resident set of this process so far, bytes.
double peakRssBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}

/// The peak before any grain exists: what the binary and its libraries cost (dem maps the render
/// libraries, ~77 MB with libLLVM; dem-bench ~5 MB), printed beside the per-grain figure.
double startupRssBytes() {
  static const double startup = peakRssBytes();
  return startup;
}

struct PackResult {
  std::size_t particles = 0;
  std::size_t own = 0;  // this process's grains (all of them on one process)
  int ranks = 1;
  double imbalance = 1.0;
  std::size_t ghosts = 0;  // rank 0's
  int threads = 1, threadsUsed = 1;
  double pps = 0, nsPerContact = 0, contactsPerParticle = 0, bytesPerParticle = 0, rssPerParticle = 0;
  double settleWall = 0, dt = 0;
  std::uint64_t rebuilds = 0;
  std::string hash;
  StateBytes parts;  // at the end of the timed steps
};

/// bytes_per_particle by part, as a JSON object (per own grain, one decimal).
std::string partsJson(const StateBytes& b, double n) {
  return fmt::format(
      "{{\"particles\": {:.1f}, \"records\": {:.1f}, \"neighbor_list\": {:.1f}, \"history\": {:.1f}, "
      "\"walls\": {:.1f}}}",
      b.particles / n, b.records / n, b.list / n, b.history / n, b.walls / n);
}

/// The settled packing's positions as a LAMMPS atom_style sphere data file (same box, same
/// grains), so scripts/lammps_compare.sh times LAMMPS on the very state this engine times.
void writeLammpsData(const World& w, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error(fmt::format("--lammps-data {}: cannot open for writing", path));
  const Particles& p = w.particles();
  Eigen::AlignedBox3d box = w.bounds();
  double top = box.min().y();
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.py(i) + 2.0 * static_cast<double>(p.rec[i].radius));
  std::fprintf(f, "dem settled packing, %zu grains, t = %.6g s\n\n%zu atoms\n1 atom types\n\n", p.size(), w.time(),
               p.size());
  std::fprintf(f, "%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n\nAtoms # sphere\n\n", box.min().x(),
               box.max().x(), box.min().y(), top, box.min().z(), box.max().z());
  for (std::size_t i = 0; i < p.size(); ++i) {
    double r = static_cast<double>(p.rec[i].radius), m = 1.0 / static_cast<double>(p.rec[i].invMass);
    double rho = m / sphereMass(1.0, r);
    std::fprintf(f, "%u 1 %.9g %.9g %.17g %.17g %.17g\n", p.id[i] + 1, 2.0 * r, rho, p.px(i), p.py(i), p.pz(i));
  }
  std::fprintf(f, "\nVelocities\n\n");
  for (std::size_t i = 0; i < p.size(); ++i)
    std::fprintf(f, "%u %.9g %.9g %.9g 0 0 0\n", p.id[i] + 1, p.vx[i], p.vy[i], p.vz[i]);
  if (std::fclose(f) != 0) throw Error(fmt::format("--lammps-data {}: write failed", path));
}

/// The packing settled for o.settle s, from o.cache when it holds one (settling a tall column
/// takes far longer than timing it). Split over processes, each reads the one file and keeps its
/// share (the state any process count settles to is the same, bit for bit), and a packing
/// settled split is written as one process's checkpoint.
World settledPack(const BenchOptions& o, std::size_t n, double& settleWall) {
  std::string file;
  if (!o.cache.empty()) {
    std::filesystem::create_directories(o.cache);
    file = o.rollingFriction > 0.0
               ? fmt::format("{}/pack_n{}_mu{}_mr{}_t{}", o.cache, n, o.friction, o.rollingFriction, o.settle)
               : fmt::format("{}/pack_n{}_mu{}_t{}", o.cache, n, o.friction, o.settle);
    file += o.frictionHistory == "none" ? "_nohistory.ckpt" : ".ckpt";
    std::optional<World> cached;
    std::string failure;
    if (std::filesystem::exists(file)) {
      try {
        cached.emplace(World::readCheckpoint(file));
      } catch (const std::exception& e) {  // dem::Error, or a corrupt file's bad_alloc
        failure = e.what();
      }
    }
    // Split over processes all read it or all settle: one that settled alone would wait in
    // collectives the others never enter.
    std::uint8_t missing = cached ? 0 : 1;
    if (const Comm* comm = processComm()) comm->anyOf(&missing, 1);
    if (missing == 0) {
      settleWall = 0;
      cached->distribute(processComm());
      return std::move(*cached);
    }
    // A cache written by another version: settle again and replace it.
    if (!failure.empty()) std::fprintf(stderr, "bench: %s; settling again\n", failure.c_str());
  }
  PackingOptions po;
  po.particles = n;
  po.friction = o.friction;
  po.rollingFriction = o.rollingFriction;
  po.frictionHistory = o.frictionHistory != "none";
  World w(packingScene(po), processComm());
  w.setThreads(o.threads);
  // Settle: the grains drop from a loose lattice and come to rest under gravity.
  double t0 = nowSeconds();
  w.advanceTo(o.settle);
  settleWall = nowSeconds() - t0;
  if (!file.empty()) w.writeCheckpoint(file);
  return w;
}

PackResult runPack(const BenchOptions& o, std::size_t n) {
  PackResult r;
  World w = settledPack(o, n, r.settleWall);
  w.setThreads(o.threads);
  w.setKernel(parseKernel(o.kernel));
  if (!o.lammpsData.empty()) {
    if (w.distributed()) throw UsageError("--lammps-data: writes one process's packing; leave mpirun out");
    writeLammpsData(w, o.lammpsData);
  }
  double best = 1e300;
  std::uint64_t rebuilds0 = w.rebuilds();
  for (int k = 0; k < o.repeat; ++k) {
    double s = nowSeconds();
    for (int step = 0; step < o.steps; ++step) w.step();
    best = std::min(best, nowSeconds() - s);
  }
  Diagnostics d = w.diagnostics();
  double np = static_cast<double>(w.grainCount());
  double pairContacts = static_cast<double>(d.contacts - d.wallContacts);
  r.particles = w.grainCount();
  r.ranks = w.ranks();
  r.imbalance = w.imbalance();
  r.ghosts = w.ghostCount();
  r.threads = w.threads();
  r.threadsUsed = w.threadsUsed();
  r.pps = np * o.steps / best;
  r.nsPerContact = best * 1e9 / o.steps / std::max(1.0, pairContacts);
  r.contactsPerParticle = pairContacts / np;
  // Split over processes: this process's bytes over its own grains.
  r.parts = w.stateParts();
  const double own = static_cast<double>(std::max<std::size_t>(1, w.ownRange().second - w.ownRange().first));
  r.own = static_cast<std::size_t>(own);
  r.bytesPerParticle = static_cast<double>(r.parts.total()) / own;
  r.rssPerParticle = peakRssBytes() / own;
  r.rebuilds = w.rebuilds() - rebuilds0;
  r.dt = w.timeStep().dt;
  r.hash = fmt::format("{:016x}", w.stateHash());
  return r;
}

void benchPack(const BenchOptions& o) {
  startupRssBytes();
  PackResult r = runPack(o, o.n);
  if (!leadProcess()) return;
  if (o.json) {
    std::printf(
        "{\"bench\": \"pack\", \"particles\": %zu, \"steps\": %d, \"repeat\": %d, \"ranks\": %d, \"imbalance\": %.3f, "
        "\"ghosts\": %zu, \"threads\": %d, \"threads_used\": %d, \"kernel\": \"%s\", "
        "\"arch\": \"%s\", \"friction\": %g, \"rolling_friction\": %g, \"friction_history\": \"%s\", \"dt\": %g, "
        "\"particle_steps_per_s\": %.6g, \"ns_per_contact\": %.4g, "
        "\"contacts_per_particle\": %.3f, \"bytes_per_particle\": %.1f, \"bytes_by_part\": %s, "
        "\"peak_rss_per_particle\": %.1f, \"startup_rss_mb\": %.1f, "
        "\"rebuilds\": %llu, \"settle_s\": %g, \"settle_wall_s\": %.2f, \"state_hash\": \"%s\"}\n",
        r.particles, o.steps, o.repeat, r.ranks, r.imbalance, r.ghosts, r.threads, r.threadsUsed, o.kernel.c_str(),
        archName(), o.friction, o.rollingFriction, o.frictionHistory.c_str(), r.dt, r.pps, r.nsPerContact,
        r.contactsPerParticle, r.bytesPerParticle, partsJson(r.parts, static_cast<double>(r.own)).c_str(),
        r.rssPerParticle, startupRssBytes() / 1048576.0, static_cast<unsigned long long>(r.rebuilds), o.settle,
        r.settleWall, r.hash.c_str());
  } else {
    std::printf("build: kernel %s, arch %s, %d threads (%d used at this size)", o.kernel.c_str(), archName(), r.threads,
                r.threadsUsed);
    if (r.ranks > 1)
      std::printf(" on each of %d processes (largest share %.3f of the mean; %zu ghosts on rank 0)", r.ranks,
                  r.imbalance, r.ghosts);
    std::printf("\n");
    std::printf(
        "pack: %zu grains, friction %g, rolling friction %g, friction history %s, %d steps x %d repeats (min), "
        "dt %g s\n",
        r.particles, o.friction, o.rollingFriction, o.frictionHistory.c_str(), o.steps, o.repeat, r.dt);
    std::printf(
        "  %.4g particle-steps/s, %.3g ns per contact, %.2f contacts per particle, %.0f bytes per particle "
        "(peak RSS %.0f, of which %.0f MB at start-up)\n",
        r.pps, r.nsPerContact, r.contactsPerParticle, r.bytesPerParticle, r.rssPerParticle,
        startupRssBytes() / 1048576.0);
    const double np = static_cast<double>(r.particles);
    std::printf(
        "  bytes per particle by part: particles %.1f, records %.1f, neighbour list %.1f, slip history %.1f, walls "
        "%.1f\n",
        r.parts.particles / np, r.parts.records / np, r.parts.list / np, r.parts.history / np, r.parts.walls / np);
    std::printf("  state_hash %s\n", r.hash.c_str());
  }
  if (!o.expectHash.empty() && o.expectHash != r.hash)
    throw Error(fmt::format("--expect-hash {}: state hash is {}", o.expectHash, r.hash));
}

void benchScaling(const BenchOptions& o) {
  if (processCount() > 1) throw UsageError("bench scaling times one process; under mpirun run bench pack per size");
  startupRssBytes();
  std::vector<std::size_t> sizes;
  std::stringstream ss(o.sizes);
  for (std::string item; std::getline(ss, item, ',');) {
    char* end = nullptr;
    unsigned long long v = std::strtoull(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v == 0)
      throw Error(fmt::format("--sizes: '{}' is not a positive integer", item));
    sizes.push_back(static_cast<std::size_t>(v));
  }
  std::printf("build: kernel %s, arch %s, %d threads, friction %g, settle %g s, %d steps x %d repeats (min)\n",
              o.kernel.c_str(), archName(), o.threads, o.friction, o.settle, o.steps, o.repeat);
  std::printf("start-up RSS %.1f MB (the binary and its libraries; included in peakRSS B/p)\n",
              startupRssBytes() / 1048576.0);
  std::printf("%10s %16s %12s %12s %14s %12s %10s %8s\n", "particles", "particle-steps/s", "ns/p-step", "contacts/p",
              "state B/p", "peakRSS B/p", "rebuilds", "threads");
  for (std::size_t n : sizes) {
    PackResult r = runPack(o, n);
    std::printf("%10zu %16.4g %12.2f %12.2f %14.1f %12.1f %10llu %8d\n", r.particles, r.pps, 1e9 / r.pps,
                r.contactsPerParticle, r.bytesPerParticle, r.rssPerParticle,
                static_cast<unsigned long long>(r.rebuilds), r.threadsUsed);
    std::fflush(stdout);
  }
}

void addCommon(CLI::App* p, const std::shared_ptr<BenchOptions>& o) {
  p->add_option("--threads", o->threads, "Threads (0: all cores)")->check(CLI::NonNegativeNumber);
  p->add_option("--steps", o->steps, "Timed steps per repeat")->check(CLI::PositiveNumber);
  p->add_option("--repeat", o->repeat, "Repeats (the minimum is reported)")->check(CLI::PositiveNumber);
  p->add_option("--settle", o->settle, "Simulated settling time before timing, s")->check(CLI::NonNegativeNumber);
  p->add_option("--friction", o->friction, "Coulomb friction (> 0 runs the history kernel)")
      ->check(CLI::NonNegativeNumber);
  p->add_option(
       "--rolling-friction", o->rollingFriction,
       "Rolling friction mu_r, grains and walls (> 0 runs the rolling-resistance kernel; needs --friction > 0)")
      ->check(CLI::NonNegativeNumber);
  p->add_option("--friction-history", o->frictionHistory,
                "Tangential slip per contact: full (default) or none (a capped viscous stick; needs --friction > 0)")
      ->check(CLI::IsMember({"full", "none"}));
  p->add_option("--cache", o->cache, "Folder for settled checkpoints, reused when present");
  p->add_option("--kernel", o->kernel,
                "Force kernel: simd (default), scalar (the reference) or fp64 (the scalar kernel in double)")
      ->check(CLI::IsMember({"simd", "scalar", "fp64"}));
}

}  // namespace

void addBenchCommands(CLI::App& bench) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* p = bench.add_subcommand("pack", "Settled dense packing in a walled box (paper Table 1 parameters)");
  p->add_option("--n", o->n, "Number of grains")->check(CLI::PositiveNumber);
  addCommon(p, o);
  p->add_option("--expect-hash", o->expectHash, "Fail unless the final state hash equals this");
  p->add_flag("--json", o->json, "Print one JSON object");
  p->add_option("--lammps-data", o->lammpsData, "Also write the settled packing as a LAMMPS data file");
  p->callback([o]() { benchPack(*o); });

  auto so = std::make_shared<BenchOptions>();
  so->steps = 200;
  so->repeat = 2;
  so->settle = 0.01;
  CLI::App* s = bench.add_subcommand("scaling", "Particle-steps/s and bytes per particle over packing sizes");
  s->add_option("--sizes", so->sizes, "Comma-separated particle counts (default 10000,100000,1000000)");
  addCommon(s, so);
  s->callback([so]() { benchScaling(*so); });
}

}  // namespace dem::app
