/// `dem run` and `dem info`: load a scene, drive the loop, write outputs, report.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <exception>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "core/analysis/discharge.hpp"
#include "core/analysis/energy.hpp"
#include "core/analysis/mixing.hpp"
#include "core/analysis/surface.hpp"
#include "core/simd/arch.hpp"
#include "core/contact/families.hpp"
#include "core/error.hpp"
#include "core/io/files.hpp"
#include "core/io/json.hpp"
#include "core/io/measures.hpp"
#include "core/io/vtk.hpp"
#include "core/scenes/fidelity.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"
#include "frame_hooks.hpp"
#include "pacer.hpp"
#include "render_plugin.hpp"
#include "process_comm.hpp"
#include "run_loop.hpp"

namespace dem::app {

namespace {

struct RunOptions {
  std::string scene;
  std::string out;
  std::string restart;
  // Not given: nullopt (a sentinel value such as -1 would let `--dt -1` pass unchecked).
  std::optional<double> until;
  std::optional<double> dt;
  int threads = -1;
  std::vector<std::string> sets;  // --set KEY=VALUE, in the order given
  bool realtime = false;          // --realtime: paced to the wall clock
  FrameOptions frames;
};

/// --realtime checks the clock every this many simulated seconds (or every frame interval
/// when shorter): sleeps of ~10 ms, smooth to the eye, and a clock read per check, not per step.
constexpr double kPaceCheck = 0.01;  // s

// A --set that is not KEY=VALUE is a usage error; one naming a field the scene cannot take
// is found when the scene loads (exit 1, as for the same mistake in the file).
std::vector<FieldOverride> fieldOverrides(const std::vector<std::string>& sets) {
  std::vector<FieldOverride> out;
  for (const std::string& s : sets) {
    try {
      out.push_back(parseFieldOverride(s));
    } catch (const Error& e) { throw UsageError(e.what()); }
  }
  return out;
}

void applyOverrides(SceneSpec& s, const RunOptions& o) {
  if (o.dt) s.simulation.dt = *o.dt;
  if (o.until) s.simulation.until = *o.until;
  if (o.threads >= 0) s.simulation.threads = o.threads;
}

/// "; N at the <when> G grains (...)" when a small scene uses fewer threads than it may, else "".
std::string threadsNote(const World& w, const char* when) {
  if (w.threadsUsed() >= w.threads() || w.particles().size() == 0) return {};
  return fmt::format("; {} at the {} {} grains (one thread per {} chunks of {})", w.threadsUsed(), when,
                     w.particles().size(), kChunksPerThread, kChunk);
}

/// Refuses a --dt or --until that is not a positive finite number (zero and negatives too).
void checkTimeOptions(const RunOptions& o) {
  if (o.dt && (!(*o.dt > 0.0) || !std::isfinite(*o.dt)))
    throw Error(fmt::format("--dt must be a positive number of seconds, got {}", *o.dt));
  if (o.until && (!(*o.until > 0.0) || !std::isfinite(*o.until)))
    throw Error(fmt::format("--until must be a positive number of seconds, got {}", *o.until));
}

/// The measures' summary: discharge, residence, FIFO, mixing, and a stall or blockage.
void printMeasures(const DischargeMeasures& m, const MixingProbe* mixing, const SurfaceProbe* surface,
                   const std::string& out, bool mixingLost) {
  std::printf("measures: %zu of %zu grains discharged", m.exited, m.placed);
  if (std::isfinite(m.flowRate)) std::printf(", %.4g grains/s (%.4g kg/s)", m.flowRate, m.massFlowRate);
  if (m.residence.all.count > 0)
    std::printf(", residence %.4g s +- %.3g s", m.residence.all.mean, m.residence.all.stddev);
  if (std::isfinite(m.fifo.gamma))
    std::printf(", FIFO index %.3f (%.2f %% of cross-batch pairs out of order)", m.fifo.gamma,
                100.0 * m.fifo.outOfOrder);
  if (mixing && !mixing->samples().empty() && std::isfinite(mixing->samples().back().all.index))
    std::printf(", Lacey %.3f at the end", mixing->samples().back().all.index);
  if (surface && std::isfinite(surface->meanDeg())) {
    std::printf(", surface at %.1f", surface->meanDeg());
    if (std::isfinite(surface->spreadDeg())) std::printf(" +- %.1f", surface->spreadDeg());
    std::printf(" degrees (%zu samples)", surface->samples().size());
  }
  std::printf("\n");
  if (mixingLost)
    std::printf(
        "note: mixing.csv is not continued: the checkpoint was written without the mixing measure, after the release "
        "that fixed its halves\n");
  if (m.blocked)
    std::printf(
        "blocked: no grain left after t = %.4g s (window %.3g s) with %zu grains above the outlet; the lowest at x = "
        "%.4g m, "
        "y = %.4g m, by wall '%s'\n",
        m.stalls.back().start, m.jamWindow, m.above, m.heldX, m.heldY, m.heldWall.c_str());
  else if (!m.stalls.empty())
    std::printf("stalls: %zu stretches of %.3g s or more without an exit (the first from t = %.4g s)\n",
                m.stalls.size(), m.jamWindow, m.stalls.front().start);
  std::printf("wrote %s/exits.csv, residence.csv,%s%s measures.json\n", out.c_str(),
              mixing ? " mixing.csv, mixing_rows.csv," : "", surface ? " surface.csv," : "");
}

void run(const RunOptions& o) {
  // Everything is validated before the first byte is written.
  checkTimeOptions(o);
  // Split over processes (mpirun): rank 0 writes every file; the others step and reduce.
  const bool lead = leadProcess();
  std::optional<World> world;
  bool restarted = !o.restart.empty();
  double until = 0.0;
  if (restarted) {
    world.emplace(World::readCheckpoint(o.restart));
    // Every process read the same file; each keeps its share (the run goes on bit for bit).
    world->distribute(processComm());
    if (o.dt) throw Error("--dt cannot change on --restart (the run would not continue bit for bit)");
    if (!o.sets.empty())
      throw Error(
          fmt::format("--set {}: fields cannot change on --restart (the checkpoint holds its scene)", o.sets.front()));
    until = o.until ? *o.until : world->spec().simulation.until;
    if (o.threads >= 0) world->setThreads(o.threads);
    world->checkRunTo(until, "--until");
  } else {
    if (o.scene.empty()) throw Error("dem run: a SCENE file (or --restart CHECKPOINT) is required");
    SceneSpec spec = loadScene(o.scene, fieldOverrides(o.sets));
    applyOverrides(spec, o);
    until = spec.simulation.until;
    world.emplace(std::move(spec), processComm());
  }
  World& w = *world;
  std::string out = o.out.empty() ? fmt::format("out/{}", w.spec().name) : o.out;
  FrameOptions frameOptions = o.frames;
  resolveFrameSize(frameOptions, w);
  resolveColour(frameOptions, w);
  validateFrameOptions(frameOptions, out);
  // --realtime: a video that plays at the run's own pace, unless an interval was given.
  if (o.realtime && frameOptions.frameInterval == 0.0) frameOptions.frameInterval = 1.0 / frameOptions.fps;
  // Pictures need the render plugin: loaded (or refused, by name) before anything is written.
  if (wantsPictures(frameOptions)) renderPlugin();
  if (frameOptions.video == "-") {
    // Standard output carries the video alone: the encoder gets a copy of its descriptor and
    // descriptor 1 becomes stderr, so every line (ours, the plugin's, a library's) goes there.
    std::fflush(stdout);
    const int fd = dup(STDOUT_FILENO);
    if (fd < 0 || dup2(STDERR_FILENO, STDOUT_FILENO) < 0)
      throw Error(fmt::format("--video -: cannot move the run's text off standard output: {}", std::strerror(errno)));
    frameOptions.videoFd = fd;
    // A viewer that closes the pipe makes the next write fail (an error naming the video)
    // instead of killing the run with SIGPIPE.
    signal(SIGPIPE, SIG_IGN);
  }
  // Checkpoints keep the mixing measure's labels and samples, so a restart continues
  // mixing.csv. A checkpoint that kept none (written without the measure) past the release
  // cannot recover the halves fixed there: mixing is left out then.
  const OutputSpec& os = w.spec().output;
  std::unique_ptr<MixingProbe> mixing;
  bool mixingLost = false;
  if (os.measures) {
    mixing = std::make_unique<MixingProbe>(w, os.mixingEvery, os.mixingCell, os.mixingBy);
    if (restarted && !w.restoreProbe(*mixing) && os.mixingBy == OutputSpec::MixingLabel::Halves &&
        w.time() > w.releaseTime()) {
      mixingLost = true;
      mixing.reset();
    }
  }
  std::unique_ptr<SurfaceProbe> surface;
  if (os.measures && os.surfaceEvery > 0.0) {
    surface = std::make_unique<SurfaceProbe>(w, os.surfaceEvery, os.surfaceFrom, os.surfaceColumn);
    if (restarted) w.restoreProbe(*surface);
  }
  std::vector<const Probe*> kept;
  if (mixing) kept.push_back(mixing.get());
  if (surface) kept.push_back(surface.get());
  std::error_code ec;
  const bool fresh = !std::filesystem::exists(out, ec);
  if (lead) prepareOutputDir(out, o.out.empty());
  // From here SIGINT and SIGTERM end the run as a normal end does (the video finished, the
  // checkpoint written) and exit 128 + the signal; installed before the video file exists.
  StopSignals stopSignals;
  std::unique_ptr<FrameHooks> frames;
  try {
    frames = makeFrameHooks(frameOptions, w, until);
  } catch (...) {
    // A picture output failed to open after the output folder was made (an encoder, a
    // --figures path that is a file): leave no empty or half-written folder behind.
    if (fresh) std::filesystem::remove_all(out, ec);
    throw;
  }

  // Split over processes the probe samples the world gathered to rank 0 when a sample is due
  // (in the step loop below); the others keep its schedule.
  std::vector<SampledProbe*> sampled;
  if (mixing) sampled.push_back(mixing.get());
  if (surface) sampled.push_back(surface.get());
  if (!w.distributed())
    for (SampledProbe* s : sampled) w.addProbe(*s);
  // One gather serves every probe due at this step.
  auto sampleSplit = [&](StepStatus st) {
    if (!w.distributed() || std::none_of(sampled.begin(), sampled.end(), [&](SampledProbe* s) { return s->due(w); }))
      return;
    const std::optional<World> whole = w.gathered();
    for (SampledProbe* s : sampled) {
      if (!s->due(w)) continue;
      if (whole)
        s->afterStep(*whole, st);
      else
        s->skip(w);
    }
  };
  // Every process takes the rows' reductions; rank 0 writes them.
  SeriesWriter series(lead ? out + "/series.csv" : "", restarted);
  auto due = [&](double every, double t) { return every > 0.0 ? std::floor(t / every + 1e-9) : -1.0; };
  double lastSeries = restarted ? due(os.seriesEvery, w.time()) : -1.0;
  double lastVtk = restarted ? due(os.vtkEvery, w.time()) : -1.0;
  double lastCkpt = due(os.checkpointEvery, w.time());
  int vtkCount = 0;
  EnergyWatch energy;  // from this run's first row (a restart's watch starts again)
  auto emit = [&]() {
    double t = w.time();
    if (double k = due(os.seriesEvery, t); k > lastSeries) {
      const std::optional<std::string> warning = energy.observe(t, series.row(w));
      if (warning && lead) {
        std::printf("warning: %s\n", warning->c_str());
        std::fflush(stdout);
      }
      lastSeries = k;
    }
    if (double k = due(os.vtkEvery, t); os.vtkEvery > 0.0 && k > lastVtk) {
      writeVtp(w, fmt::format("{}/snapshot_{:05d}.vtp", out, static_cast<int>(k)));
      lastVtk = k;
      ++vtkCount;
    }
    if (double k = due(os.checkpointEvery, t); os.checkpointEvery > 0.0 && k > lastCkpt) {
      w.writeCheckpoint(out + "/checkpoint.bin", kept);
      lastCkpt = k;
    }
  };

  Progress progress(until, o.realtime ? ProgressFactor::Show : ProgressFactor::Hide);
  double t0 = nowSeconds();
  const double time0 = w.time();
  // Paced from the loop's start and its simulated time (a restart's), the first frame included.
  std::optional<RealTimePacer> pacer;
  double waited = 0.0;  // s slept by the pacer
  // Split over processes rank 0 alone keeps the clock: the others wait for its halo messages.
  if (o.realtime && lead) {
    const double check = wantsPictures(frameOptions) && frameOptions.frameInterval > 0.0
                             ? std::min(kPaceCheck, frameOptions.frameInterval)
                             : kPaceCheck;
    pacer.emplace(time0, check, nowSeconds);
  }
  auto waitFor = [&](double seconds) {
    if (!(seconds > 0.0)) return;
    const double s = nowSeconds();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    waited += nowSeconds() - s;
  };
  std::uint64_t steps0 = w.steps();
  const std::uint64_t rebuilds0 = w.rebuilds();
  std::size_t overlapWarnings = 0;
  for (const std::string& warning : w.warnings()) std::printf("warning: %s\n", warning.c_str());
  std::fflush(stdout);
  // A non-finite kinetic energy (an infinite mass, a NaN velocity the step did not flag) must
  // not be written as a result with exit code 0: checked where the series is written.
  auto checkFinite = [&]() {
    if (!std::isfinite(w.diagnostics().kineticEnergy))
      throw Error(fmt::format("kinetic energy became non-finite at t = {:.6g} s (step {}): {}", w.time(), w.steps(),
                              w.nonFiniteReport()));
  };
  checkFinite();
  emit();
  if (frames) frames->frame(w);
  // A picture output that fails mid-run (a viewer gone from a --video - pipe, a full disk)
  // leaves a good state: it ends the loop, the checkpoint is written, then its error is told.
  struct FramesFailed {};
  std::exception_ptr framesError;
  TimedSteps timed;
  try {
    timed = stepTimed(w, until, progress, [&](StepStatus st) {
      if (any(st, StepStatus::LargeOverlap)) ++overlapWarnings;
      sampleSplit(st);
      if (due(os.seriesEvery, w.time()) > lastSeries) checkFinite();
      emit();
      if (frames) {
        try {
          frames->frame(w);
        } catch (...) {
          framesError = std::current_exception();
          throw FramesFailed{};
        }
      }
      if (pacer) waitFor(pacer->sleepFor(w.time()));
    });
  } catch (const FramesFailed&) {
    w.writeCheckpoint(out + "/checkpoint.bin", kept);
    try {
      std::rethrow_exception(framesError);
    } catch (const Error& e) {
      throw Error(fmt::format(
          "{} (at t = {:.4f} s; the checkpoint is written: continue with dem run --restart {}/checkpoint.bin)",
          e.what(), w.time(), out));
    }
  }
  if (!timed.failure.empty()) throw Error(timed.failure);
  // A paced run that reached its end does not end ahead of the clock (up to one check).
  if (pacer && !timed.stopSignal) waitFor(pacer->ahead(w.time()));
  // Before the last frame and the checkpoint: a non-finite state is never written as a result.
  checkFinite();
  const double simWall = timed.wall, particleSteps = timed.particleSteps;
  // The checkpoint before the video's end: a viewer gone from a --video - pipe fails the
  // video's last writes, and the run can still be continued.
  w.writeCheckpoint(out + "/checkpoint.bin", kept);
  if (frames) {
    frames->last(w);
    frames->finish();
  }
  // The real-time figures: from the loop's start to its end, pictures and encoding included.
  const double loopWall = nowSeconds() - t0, simulated = w.time() - time0;
  std::optional<DischargeMeasures> measures;
  if (os.measures) {
    // Split over processes: from the world gathered to rank 0 (the exits and the state at the end).
    const std::optional<World> whole = w.distributed() ? w.gathered() : std::nullopt;
    const World* m = w.distributed() ? (whole ? &*whole : nullptr) : &w;
    if (mixing && m) mixing->finish(*m);
    if (!w.distributed())
      for (SampledProbe* s : sampled) w.removeProbe(*s);
    if (m) {
      measures = measureDischarge(*m, os.jamWindow);
      writeMeasures(out, *m, *measures, mixing.get(), surface.get());
    }
  }
  double wall = nowSeconds() - t0;
  std::uint64_t steps = w.steps() - steps0;
  Diagnostics d = w.diagnostics();
  std::printf(
      "scene %s: t = %.4f s, %llu steps (dt = %.3g s, %llu neighbour-list builds), %zu grains, %zu discharged\n",
      w.spec().name.c_str(), w.time(), static_cast<unsigned long long>(steps), w.timeStep().dt,
      static_cast<unsigned long long>(w.rebuilds() - rebuilds0), w.grainCount(), d.discharged);
  std::printf("speed: %.0f steps/s, %.3g particle-steps/s on %d threads (%s kernels)%s",
              steps / std::max(simWall, 1e-9), particleSteps / std::max(simWall, 1e-9), w.threads(), archName(),
              threadsNote(w, "final").c_str());
  if (w.distributed())
    std::printf(" on each of %d processes (largest share %.3f of the mean; slabs chosen at %llu of %llu builds)",
                w.ranks(), w.imbalance(), static_cast<unsigned long long>(w.slabSplits()),
                static_cast<unsigned long long>(w.slabBuilds()));
  std::printf("\n");
  std::printf("wall time %.1f s: simulation %.0f %%", wall, 100.0 * simWall / std::max(wall, 1e-9));
  if (frames) frames->printShares(wall);
  if (o.realtime) std::printf(", waiting for the clock %.0f %%", 100.0 * waited / std::max(wall, 1e-9));
  std::printf(", output %.0f %%\n",
              100.0 * (wall - simWall - waited - (frames ? frames->seconds() : 0.0)) / std::max(wall, 1e-9));
  std::printf("%s\n", realTimeReport(simulated, loopWall, o.realtime ? Pacing::RealTime : Pacing::Free).c_str());
  std::printf("final: kinetic energy %.4g J, max overlap %.3g m, %zu contacts\n", d.kineticEnergy, d.maxOverlap,
              d.contacts);
  if (overlapWarnings)
    std::printf("warning: %zu steps had an overlap above 10 %% of a radius (stiffness too low or dt too large?)\n",
                overlapWarnings);
  std::printf("wrote %s/series.csv, %d VTK snapshots (%s/snapshot_*.%s), %s/checkpoint.bin\n", out.c_str(), vtkCount,
              out.c_str(), w.distributed() ? "pvtp, a .vtp piece per process" : "vtp", out.c_str());
  if (frames) frames->printOutputs();
  if (measures) printMeasures(*measures, mixing.get(), surface.get(), out, mixingLost);
  // What this run cost, for dem bench demos and scripts: run.json beside series.csv, with the
  // state hash (equal states, equal hashes: whatever the threads and processes).
  auto n = [](double v) { return jsonNumber(v, 6); };
  const std::uint64_t hash = w.stateHash();
  if (lead)
    writeFileAtomically(
        out + "/run.json",
        fmt::format(
            "{{\"scene\": {}, \"dimension\": {}, \"grains\": {}, \"time_s\": {}, \"simulated_s\": {}, \"steps\": {}, "
            "\"dt_s\": {}, \"threads\": {}, \"wall_s\": {}, \"sim_s\": {}, \"draw_s\": {}, \"encode_s\": {}, "
            "\"wait_s\": {}, \"steps_per_s\": {}, \"particle_steps_per_s\": {}, \"realtime_factor\": {}, "
            "\"paced\": {}, \"interrupted\": {}, \"ranks\": {}, \"energy_created_share\": {}, \"state_hash\": "
            "\"{:016x}\"}}\n",
            jsonString(w.spec().name), static_cast<int>(w.spec().simulation.dimension), w.grainCount(), n(w.time()),
            n(simulated), steps, n(w.timeStep().dt), w.threads(), n(loopWall), n(simWall),
            n(frames ? frames->drawSeconds() : 0.0), n(frames ? frames->encodeSeconds() : 0.0), n(waited),
            n(steps / std::max(simWall, 1e-9)), n(particleSteps / std::max(simWall, 1e-9)),
            n(simulated / std::max(loopWall, 1e-9)), o.realtime ? "true" : "false", timed.stopSignal ? "true" : "false",
            w.ranks(), n(energy.createdShare()), hash));
  if (timed.stopSignal) {
    // Everything above went to its files as at a normal end; the one line comes last.
    std::fflush(stdout);
    throw Interrupted(fmt::format("interrupted at t = {:.4f} s ({}); continue with dem run --restart {}/checkpoint.bin",
                                  w.time(), timed.stopSignal == SIGINT ? "SIGINT" : "SIGTERM", out),
                      128 + timed.stopSignal);
  }
}

void info(const std::string& path, const std::vector<std::string>& sets, bool json) {
  SceneSpec spec = loadScene(path, fieldOverrides(sets));
  World w(spec);
  const TimeStepInfo& ts = w.timeStep();
  std::size_t planned = w.plannedParticles();
  double perParticle =
      w.particles().size() ? static_cast<double>(w.stateBytes()) / static_cast<double>(w.particles().size()) : 0.0;
  auto names = effectNames(w.effects());
  // The lightest and heaviest grains, as the set-up derived their masses (disks in 2D).
  const GrainBody body = grainBody(spec.simulation);
  const double rMin = smallestRadius(spec), rMax = largestRadius(spec);
  const double mMin = body.mass(spec.grain.density, rMin), mMax = body.mass(spec.grain.density, rMax);
  if (json) {
    std::string list, periodic;
    for (std::size_t k = 0; k < names.size(); ++k) list += fmt::format("{}\"{}\"", k ? ", " : "", names[k]);
    for (int a = 0; a < 3; ++a)
      if (const SimulationSpec::Period& per = spec.simulation.periodic[a]; per.on)
        periodic += fmt::format("{}\"{}\": [{}, {}]", periodic.empty() ? "" : ", ", "xyz"[a], jsonNumber(per.lo),
                                jsonNumber(per.hi));
    std::printf(
        "{\"scene\": %s, \"particles\": %zu, \"effects\": [%s], \"dt\": %.6g, \"dt_stable\": %s, \"dt_damped\": %s, "
        "\"dt_packed\": %s, "
        "\"contact_time\": %s, \"walls\": %zu, \"dimension\": %d, \"arch\": \"%s\", \"threads\": %d, "
        "\"bytes_per_particle\": %.1f, \"memory_bytes\": %.0f, \"rotation_columns\": %s, \"law\": \"%s\", "
        "\"fidelity\": \"%s\", \"softening\": %g, \"grain_body\": \"%s\", \"thickness\": %s, "
        "\"grain_mass_min\": %s, \"grain_mass_max\": %s, \"periodic\": {%s}}\n",
        jsonString(spec.name).c_str(), planned, list.c_str(), ts.dt, jsonNumber(ts.dtStable).c_str(),
        jsonNumber(ts.dtDamped).c_str(), jsonNumber(ts.dtPacked).c_str(), jsonNumber(ts.contactTime).c_str(),
        w.walls().size(), static_cast<int>(spec.simulation.dimension), archName(), w.threads(), perParticle,
        perParticle * planned, w.particles().hasRotation() ? "true" : "false", lawName(w.pairLaw()),
        fidelityName(spec.simulation.fidelity), spec.simulation.softening,
        body.kind == GrainBody::Kind::Disk ? "disk" : "sphere",
        body.kind == GrainBody::Kind::Disk ? jsonNumber(body.thickness).c_str() : "null", jsonNumber(mMin).c_str(),
        jsonNumber(mMax).c_str(), periodic.c_str());
    return;
  }
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  std::printf("scene        %s (%s)\n", spec.name.c_str(), path.c_str());
  std::printf("particles    %zu planned (%zu in the first batches)\n", planned, w.particles().size());
  std::printf("walls        %zu\n", w.walls().size());
  // A mesh wall is one wall per part (split at its creases), its parts in a row: one line per mesh.
  const std::vector<Wall>& walls = w.walls();
  for (std::size_t k = 0; k < walls.size();) {
    const auto* m = std::get_if<Mesh>(&walls[k].shape);
    std::size_t parts = 1;
    while (m && k + parts < walls.size() && std::holds_alternative<Mesh>(walls[k + parts].shape) &&
           std::get<Mesh>(walls[k + parts].shape).mesh == m->mesh)
      ++parts;
    if (m)
      std::printf("mesh         '%s': %s, %zu triangles, %zu vertices, %zu part%s\n", walls[k].name.c_str(),
                  m->mesh->file.c_str(), m->mesh->faces.size(), m->mesh->vertices.size(), parts,
                  parts == 1 ? "" : "s (split at concave creases)");
    k += parts;
  }
  std::printf("effects      %s\n", list.empty() ? "(none)" : list.c_str());
  for (int a = 0; a < 3; ++a)
    if (const SimulationSpec::Period& per = spec.simulation.periodic[a]; per.on)
      std::printf("periodic     %c over [%g, %g] m (period %g m; walls are not repeated across it)\n", "xyz"[a], per.lo,
                  per.hi, per.hi - per.lo);
  const std::string shape =
      body.kind == GrainBody::Kind::Disk ? fmt::format("disks {:g} m thick", body.thickness) : "spheres";
  if (rMin == rMax)
    std::printf("grains       %s, r %.4g m: mass %.4g kg, inertia %.4g kg m^2\n", shape.c_str(), rMin, mMin,
                body.inertia(mMin, rMin));
  else
    std::printf("grains       %s, r %.4g .. %.4g m: mass %.4g .. %.4g kg\n", shape.c_str(), rMin, rMax, mMin, mMax);
  const SimulationSpec& sim = spec.simulation;
  std::printf("contact law  %s between grains; fidelity %s, softening %g, clip %s, friction history %s\n",
              lawName(w.pairLaw()), fidelityName(sim.fidelity), sim.softening, clipName(sim.clip),
              sim.frictionHistory ? "full" : "none");
  std::printf("contact time %.4g s (shortest family)\n", ts.contactTime);
  std::printf("dt           %.4g s (stable limit %.4g s of %s, %.1f steps per contact)\n", ts.dt, ts.dtStable,
              ts.stableBy.c_str(), ts.contactTime / ts.dt);
  std::printf(
      "limits       with damping %.4g s; packed-bed guideline %.4g s (%.2f sqrt(m/k), O'Sullivan & Bray 2004)\n",
      ts.dtDamped, ts.dtPacked, kPackedStepFactor);
  for (const std::string& warning : w.warnings()) std::printf("warning      %s\n", warning.c_str());
  std::printf("memory       ~%.0f bytes per particle, ~%.1f MB in all\n", perParticle, perParticle * planned / 1e6);
  std::printf("kernels      %s, %d threads%s\n", archName(), w.threads(), threadsNote(w, "first").c_str());
}

}  // namespace

void addSetOption(CLI::App& cmd, std::vector<std::string>& sets) {
  cmd.add_option("--set", sets,
                 "KEY=VALUE: set a scene field (repeatable): grain.friction=0.3, emitter.radius=0.004 (every "
                 "[[emitter]]), emitter.1.radius=... (the second), wall.NAME.FIELD=..., simulation.gravity=[0,-5,0]")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

void addRunCommands(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* r = app.add_subcommand("run", "Run a scene: series.csv, VTK snapshots, checkpoint (and frames/video)");
  r->add_option("scene", o->scene, "Scene file (TOML)");
  r->add_option("--out", o->out, "Output folder (default out/<scene name>)");
  r->add_option("--until", o->until, "End time, s (default: simulation.until)");
  r->add_option("--dt", o->dt, "Time step, s (default: the scene's, or derived)");
  r->add_option("--restart", o->restart, "Continue from a checkpoint written by dem run");
  r->add_option("--threads", o->threads, "Threads (0: all cores)")->check(CLI::NonNegativeNumber);
  r->add_flag("--realtime", o->realtime,
              "Pace the run to the wall clock (sleep when ahead, never skip simulated time; report how far behind it "
              "ended). Frames every 1/fps s unless --frame-interval. Ctrl-C or SIGTERM ends any run cleanly: video "
              "finished, checkpoint written (exit 130 / 143)");
  addSetOption(*r, o->sets);
  addFrameOptions(*r, o->frames);
  r->callback([o]() { run(*o); });

  auto path = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto json = std::make_shared<bool>(false);
  CLI::App* i = app.add_subcommand("info", "Describe a scene: particles, contact time, dt, effects, memory");
  i->add_option("scene", *path, "Scene file (TOML)")->required();
  addSetOption(*i, *sets);
  i->add_flag("--json", *json, "Machine-readable output");
  i->callback([path, sets, json]() { info(*path, *sets, *json); });
}

}  // namespace dem::app
