/// `dem accuracy SCENE`: what accuracy costs in time. Runs the scene at the reference fidelity,
/// as written (the baseline for speed-ups) and with one knob changed at a time, each for the
/// same simulated time, and prints each run's speed and its errors against the reference in the
/// observables that fit the scene (core/analysis/observables.hpp).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "gnuplot.hpp"
#include "core/analysis/observables.hpp"
#include "core/error.hpp"
#include "core/scenes/fidelity.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"
#include "run_loop.hpp"

namespace dem::app {

namespace {

struct AccuracyOptions {
  std::string scene;
  std::vector<std::string> vary;
  // Not given: nullopt (a NaN sentinel would let `--until nan` pass as "the scene's").
  std::optional<double> until;
  int threads = -1;  // < 0: the scene's
  bool json = false;
  std::string csv;
  std::string plot;
};

/// A knob and the values it is run at.
struct Vary {
  std::string knob;
  std::vector<std::string> values;
};

/// Without --vary: seven knobs, one to three values each that differ from the defaults (a
/// row that repeats the scene as written would only cost time). dt_safety stays below the
/// stable limit of an undamped linear contact (2 / pi of the contact time); a refused value is a
/// row anyway. The fp64 kernel runs at the scalar reference's speed (4-5x slower than SIMD), so
/// flows leave it out of the default set (the dryer's would take about three minutes);
/// `--vary precision=fp64` asks for it. A scene with friction also runs without its history.
std::vector<Vary> defaultVary(ProbeKind kind, bool friction) {
  std::vector<Vary> v = {
      {"softening", {"10", "100", "1000"}}, {"dt_safety", {"0.1", "0.2"}}, {"skin", {"0.2", "1.6"}},
      {"clip", {"cap", "force"}},           {"law", {"hertz_mindlin"}},    {"fidelity", {"fast", "interactive"}}};
  if (kind == ProbeKind::Impact) {
    v[1].values.insert(v[1].values.begin(), "0.05");
    v.push_back({"precision", {"fp64"}});
  }
  if (friction) v.push_back({"friction_history", {"none"}});
  return v;
}

/// One run of the scene: what was measured and what it cost.
struct RunResult {
  std::string knob, value;  // "reference" / "as_written" (value empty) for those two
  std::string error;        // non-empty: the run was refused or went non-finite
  double dt = kNaN;         // s
  std::uint64_t steps = 0;
  std::uint64_t rebuilds = 0;
  double wall = 0.0;  // s, inside World::step() only
  double particleSteps = 0.0;
  double speedup = kNaN;  // wall time of the scene as written / this run's
  FlowObservables flow;
  ImpactObservables impact;
  std::vector<ObservableError> errors;  // against the reference
  std::vector<ObservableError> closed;  // impacts: against the closed forms
  double pps() const { return wall > 0.0 ? particleSteps / wall : kNaN; }
  std::string label() const { return value.empty() ? knob : knob + "=" + value; }
};

/// Splits "KNOB=V1,V2,..." (usage error otherwise).
Vary parseVary(const std::string& item) {
  const std::size_t eq = item.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
    throw UsageError(fmt::format("--vary '{}': expected KNOB=V1,V2,...", item));
  Vary v;
  v.knob = item.substr(0, eq);
  const std::string rest = item.substr(eq + 1);
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = rest.find(',', start);
    const std::string value = rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (value.empty()) throw UsageError(fmt::format("--vary '{}': an empty value", item));
    v.values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return v;
}

/// Runs w to `until`, timing only the steps, and measures it with the probe that fits `kind`.
/// A non-finite state ends the run with r.error set.
void simulate(World& w, ProbeKind kind, double until, RunResult& r, const std::string& label) {
  const bool tty = isatty(STDERR_FILENO) != 0;
  if (tty) std::fprintf(stderr, "accuracy: %s (dt %.3g s)\n", label.c_str(), w.timeStep().dt);
  std::optional<FlowProbe> flow;
  std::optional<ImpactProbe> impact;
  if (kind == ProbeKind::Flow) {
    // Samples at the scene's series interval, at least ten over the run.
    const double every =
        std::min(w.spec().output.seriesEvery > 0.0 ? w.spec().output.seriesEvery : until, until / 10.0);
    flow.emplace(w.spec(), every);
    flow->sample(w);
  } else {
    impact.emplace(w);
    impact->sample(w);
  }
  // The world feeds the probe after every step from here on (inside the timed step: a sample
  // is a few comparisons per step, a bed height every sample interval).
  Probe& probe = flow ? static_cast<Probe&>(*flow) : static_cast<Probe&>(*impact);
  w.addProbe(probe);
  Progress progress(until);
  const std::uint64_t steps0 = w.steps(), rebuilds0 = w.rebuilds();
  const TimedSteps timed = stepTimed(w, until, progress, [](StepStatus) {});
  r.wall = timed.wall;
  r.particleSteps = timed.particleSteps;
  r.error = timed.failure;
  w.removeProbe(probe);
  r.dt = w.timeStep().dt;
  r.steps = w.steps() - steps0;
  r.rebuilds = w.rebuilds() - rebuilds0;
  if (!r.error.empty()) return;
  if (flow)
    r.flow = flow->finish(w);
  else
    r.impact = impact->finish(w);
}

// ---- Output -------------------------------------------------------------------------------

std::string jsonErrors(const std::vector<ObservableError>& errors) {
  std::string s = "{";
  for (std::size_t k = 0; k < errors.size(); ++k)
    s += fmt::format("{}{}: {}", k ? ", " : "", jsonString(errors[k].name), jsonNumber(errors[k].value));
  return s + "}";
}

std::string jsonObservables(const RunResult& r, ProbeKind kind) {
  if (kind == ProbeKind::Flow) {
    const FlowObservables& f = r.flow;
    std::string curve, batches;
    for (std::size_t k = 0; k < f.discharged.size(); ++k) curve += fmt::format("{}{}", k ? ", " : "", f.discharged[k]);
    for (std::size_t k = 0; k < f.residence.batches.size(); ++k) {
      const ResidenceStats& b = f.residence.batches[k];
      batches += fmt::format("{}{{\"tag\": {}, \"count\": {}, \"mean\": {}, \"stddev\": {}}}", k ? ", " : "", b.tag,
                             b.count, jsonNumber(b.mean), jsonNumber(b.stddev));
    }
    return fmt::format(
        "{{\"grains\": {}, \"discharged\": {}, \"discharge_curve\": [{}], \"residence_count\": {}, "
        "\"residence_mean\": {}, \"residence_spread\": {}, \"batches\": [{}], \"bed_height\": {}, "
        "\"max_overlap\": {}, \"kinetic_energy\": {}, \"fifo\": {}, \"lacey\": {}}}",
        f.grains, f.discharged.empty() ? 0 : f.discharged.back(), curve, f.residence.all.count,
        jsonNumber(f.residence.all.count ? f.residence.all.mean : kNaN),
        jsonNumber(f.residence.all.count ? f.residence.all.stddev : kNaN), batches, jsonNumber(f.bedHeight),
        jsonNumber(f.maxOverlap), jsonNumber(f.kineticEnergy), jsonNumber(f.fifo), jsonNumber(f.lacey));
  }
  const ImpactObservables& m = r.impact;
  return fmt::format(
      "{{\"target\": {}, \"law\": \"{}\", \"impact_speed\": {}, \"rebound_speed\": {}, \"restitution\": {}, "
      "\"contact_time\": {}, \"peak_overlap\": {}, \"asked_restitution\": {}, \"closed_contact_time\": {}, "
      "\"closed_peak_overlap\": {}, \"note\": {}}}",
      m.wall ? jsonString("wall " + m.wallName) : std::string("\"grain\""), lawName(m.law), jsonNumber(m.impactSpeed),
      jsonNumber(m.reboundSpeed), jsonNumber(m.restitution), jsonNumber(m.contactTime), jsonNumber(m.peakOverlap),
      jsonNumber(m.askedRestitution), jsonNumber(m.closedContactTime), jsonNumber(m.closedPeakOverlap),
      jsonString(m.note));
}

/// A run as JSON: its cost, and, unless it failed, its observables and errors (the reference
/// has none against itself, so it has no "errors" key).
std::string jsonRun(const RunResult& r, ProbeKind kind) {
  std::string s = fmt::format(
      "{{\"knob\": {}, \"value\": {}, \"dt\": {}, \"steps\": {}, \"rebuilds\": {}, \"wall_s\": {}, "
      "\"particle_steps_per_s\": {}, \"speedup\": {}",
      jsonString(r.knob), jsonString(r.value), jsonNumber(r.dt), r.steps, r.rebuilds, jsonNumber(r.wall),
      jsonNumber(r.pps()), jsonNumber(r.speedup));
  if (!r.error.empty()) return s + ", \"error\": " + jsonString(r.error) + "}";
  s += ", \"observables\": " + jsonObservables(r, kind);
  if (!r.errors.empty()) s += ", \"errors\": " + jsonErrors(r.errors);
  if (kind == ProbeKind::Impact) s += ", \"closed_form_errors\": " + jsonErrors(r.closed);
  return s + "}";
}

/// An error as a percentage, "-" where unknown.
std::string percent(double v) {
  if (!std::isfinite(v)) return "-";
  return 100.0 * v >= 1000.0 ? fmt::format("{:.0f} %", 100.0 * v) : fmt::format("{:.3g} %", 100.0 * v);
}

/// An error column of the table, the CSV and the plot: the error at `index` of what
/// flowErrors or impactErrors return (closed: closedFormErrors), under the name they give it.
struct ErrorColumn {
  std::size_t index;
  std::string name;
  bool closed;
};

/// The columns, in the library's order. Their names come from the functions themselves (called
/// on empty observables; the list does not depend on the values), so a renamed or added error
/// is a renamed or added column, never a blank one.
std::vector<ErrorColumn> errorColumns(ProbeKind kind) {
  std::vector<ErrorColumn> cols;
  auto add = [&cols](const std::vector<ObservableError>& errors, bool closed) {
    for (std::size_t k = 0; k < errors.size(); ++k) cols.push_back({k, errors[k].name, closed});
  };
  if (kind == ProbeKind::Flow) {
    add(flowErrors(FlowObservables{}, FlowObservables{}), false);
  } else {
    add(impactErrors(ImpactObservables{}, ImpactObservables{}), false);
    add(closedFormErrors(ImpactObservables{}), true);
  }
  return cols;
}

/// A column's table header: a short form of the library's name where one is known (the name
/// itself otherwise), "/closed" for the closed forms.
std::string header(const ErrorColumn& c) {
  static const std::pair<const char*, const char*> kShort[] = {
      {"residence_mean", "res.mean"}, {"residence_spread", "res.spread"}, {"bed_height", "bed h"},
      {"max_overlap", "max ovl"},     {"kinetic_energy", "KE"},           {"restitution", "e"},
      {"contact_time", "t_c"},        {"peak_overlap", "peak"},           {"mixing", "mix"}};
  std::string h = c.name;
  for (const auto& [name, shortName] : kShort)
    if (c.name == name) h = shortName;
  return c.closed ? h + "/closed" : h;
}

/// The run's value in column c; NaN where it has none (the reference against itself).
double errorOf(const RunResult& r, const ErrorColumn& c) {
  const std::vector<ObservableError>& errors = c.closed ? r.closed : r.errors;
  return c.index < errors.size() ? errors[c.index].value : kNaN;
}

void printTable(const std::string& scene, ProbeKind kind, double until, int threads, const RunResult& ref,
                const std::vector<const RunResult*>& runs) {
  std::printf(
      "dem accuracy: %s (%s), %.4g s simulated, up to %d threads; errors against the reference (fidelity = "
      "reference)\n",
      scene.c_str(), probeKindName(kind), until, threads);
  if (kind == ProbeKind::Flow) {
    const FlowObservables& f = ref.flow;
    std::printf(
        "reference: %zu grains discharged by %.4g s, residence %.4g s (sd %.3g s) over %zu grains, bed height %.4g m "
        "above y = %g, largest overlap %.3g m, kinetic energy %.4g J, FIFO index %.3g, Lacey %.3g\n",
        f.discharged.empty() ? 0 : f.discharged.back(), until, f.residence.all.mean, f.residence.all.stddev,
        f.residence.all.count, f.bedHeight, f.datum, f.maxOverlap, f.kineticEnergy, f.fifo, f.lacey);
    std::printf(
        "discharge: max over the %.3g s samples of |N(t) - N_ref(t)| / N_ref(end); residence (pooled over batches), "
        "bed height (95th percentile of y, at the end), largest overlap, kinetic energy (at the end): relative; "
        "fifo (gamma) and mixing (Lacey at the end): absolute differences\n",
        f.every);
  } else {
    const ImpactObservables& m = ref.impact;
    std::printf(
        "reference (%s law, against %s): e = %.5g (asked %.5g), t_c = %.5g s (closed form %.5g s), peak overlap %.5g m "
        "(closed form %.5g m) at %.4g m/s%s%s\n",
        lawName(m.law), m.wall ? ("wall " + m.wallName).c_str() : "a grain", m.restitution, m.askedRestitution,
        m.contactTime, m.closedContactTime, m.peakOverlap, m.closedPeakOverlap, m.impactSpeed,
        m.note.empty() ? "" : "; ", m.note.c_str());
    std::printf("errors relative to the reference run (e, t_c, peak) and to the closed forms (/closed)\n");
  }
  const std::vector<ErrorColumn> cols = errorColumns(kind);
  std::printf("\n%-16s %-13s %10s %9s %8s %10s %8s", "knob", "value", "dt s", "steps", "wall s", "p-steps/s",
              "speed-up");
  for (const ErrorColumn& c : cols) std::printf(" %11s", header(c).c_str());
  std::printf("\n");
  for (const RunResult* r : runs) {
    const std::string value = r->value.empty() ? "-" : r->value;
    if (!r->error.empty() && r->steps == 0) {
      std::printf("%-16s %-13s refused: %s\n", r->knob.c_str(), value.c_str(), r->error.c_str());
      continue;
    }
    std::printf("%-16s %-13s %10.3g %9llu %8.3g %10.3g %7.2fx", r->knob.c_str(), value.c_str(), r->dt,
                static_cast<unsigned long long>(r->steps), r->wall, r->pps(), r->speedup);
    if (!r->error.empty()) {
      std::printf("  failed: %s\n", r->error.c_str());
      continue;
    }
    for (const ErrorColumn& c : cols) std::printf(" %11s", percent(errorOf(*r, c)).c_str());
    std::printf("\n");
  }
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csvNumber(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : ""; }

void writeCsv(const std::string& path, ProbeKind kind, const std::vector<const RunResult*>& runs) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error(fmt::format("--csv {}: cannot open for writing", path));
  const std::vector<ErrorColumn> cols = errorColumns(kind);
  std::fprintf(f, "knob,value,dt,steps,rebuilds,wall_s,particle_steps_per_s,speedup");
  for (const ErrorColumn& c : cols) std::fprintf(f, ",%s%s", c.closed ? "closed_" : "", c.name.c_str());
  std::fprintf(f, ",error\n");
  for (const RunResult* r : runs) {
    std::fprintf(f, "%s,%s,%s,%llu,%llu,%s,%s,%s", csvField(r->knob).c_str(), csvField(r->value).c_str(),
                 csvNumber(r->dt).c_str(), static_cast<unsigned long long>(r->steps),
                 static_cast<unsigned long long>(r->rebuilds), csvNumber(r->wall).c_str(), csvNumber(r->pps()).c_str(),
                 csvNumber(r->speedup).c_str());
    for (const ErrorColumn& c : cols) std::fprintf(f, ",%s", r->error.empty() ? csvNumber(errorOf(*r, c)).c_str() : "");
    std::fprintf(f, ",%s\n", csvField(r->error).c_str());
  }
  if (std::fclose(f) != 0) throw Error(fmt::format("--csv {}: write failed", path));
}

/// The scene's main error against wall time on log axes, one point per run, the Pareto front
/// (runs that no other run beats on both) marked and joined; drawn by gnuplot from a script and
/// data written to a temporary folder.
void writePlot(const std::string& path, const std::string& scene, ProbeKind kind, double until,
               const std::vector<const RunResult*>& runs) {
  // The main error: a flow's first (discharge), an impact's first against the closed forms
  // (restitution against the asked value).
  const std::vector<ErrorColumn> cols = errorColumns(kind);
  const auto found = std::find_if(cols.begin(), cols.end(),
                                  [&](const ErrorColumn& c) { return c.closed == (kind == ProbeKind::Impact); });
  if (found == cols.end())
    throw Error(fmt::format("--plot {}: the {} observables have no error to draw", path, probeKindName(kind)));
  const ErrorColumn mainError = *found;
  struct Point {
    double wall, error;
    std::string label;
  };
  std::vector<Point> points;
  for (const RunResult* r : runs) {
    if (!r->error.empty() || r->knob == "reference") continue;
    const double e = errorOf(*r, mainError);
    if (std::isfinite(e) && r->wall > 0.0) points.push_back({r->wall, e, r->label()});
  }
  if (points.empty()) throw Error(fmt::format("--plot {}: no run has a finite {} error to draw", path, mainError.name));
  // Log axes: an error of exactly 0 is drawn at a floor below the smallest non-zero one.
  double smallest = 1e-3;
  for (const Point& p : points)
    if (p.error > 0.0) smallest = std::min(smallest, p.error);
  const double floor = smallest / 10.0;
  bool floored = false;
  for (Point& p : points)
    if (p.error <= 0.0) p.error = floor, floored = true;
  std::vector<Point> front;
  for (const Point& p : points) {
    bool beaten = false;
    for (const Point& q : points)
      beaten = beaten || (q.wall <= p.wall && q.error <= p.error && (q.wall < p.wall || q.error < p.error));
    if (!beaten) front.push_back(p);
  }
  std::sort(front.begin(), front.end(), [](const Point& a, const Point& b) { return a.wall < b.wall; });
  double xlo = points[0].wall, xhi = xlo, ylo = points[0].error, yhi = ylo;
  for (const Point& p : points) {
    xlo = std::min(xlo, p.wall), xhi = std::max(xhi, p.wall);
    ylo = std::min(ylo, p.error), yhi = std::max(yhi, p.error);
  }

  const ScratchDir scratch("dem-accuracy", fmt::format("--plot {}", path));
  const std::string dir = scratch.path();
  // Runs that give the same error at about the same time (knob values equal to the scene's
  // own) share one label instead of drawing theirs over each other.
  std::vector<std::string> labels(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::size_t j = 0;
    while (j < i && !(labels[j].size() && points[j].error == points[i].error &&
                      points[i].wall < 1.25 * points[j].wall && points[j].wall < 1.25 * points[i].wall))
      ++j;
    labels[j] += (labels[j].empty() ? "" : ", ") + points[i].label;
  }
  std::string data, frontData;
  for (std::size_t i = 0; i < points.size(); ++i)
    data += fmt::format("{:.6g} {:.6g} \"{}\"\n", points[i].wall, points[i].error, labels[i]);
  for (const Point& p : front) frontData += fmt::format("{:.6g} {:.6g}\n", p.wall, p.error);
  scratch.write("points.dat", data);
  scratch.write("front.dat", frontData);
  const std::string ylabel = kind == ProbeKind::Flow ? "discharge error: max_t |N(t) - N_ref(t)| / N_ref(end)"
                                                     : "restitution error against the asked value";
  const std::string script = fmt::format(
      "set terminal pngcairo size 1100,750 noenhanced font 'sans,10'\n"
      "set output {}\n"
      "set title {}\n"
      "set logscale xy\n"
      "set xrange [{:.6g}:{:.6g}]\n"
      "set yrange [{:.6g}:{:.6g}]\n"
      "set xlabel 'wall time, s (simulation only)'\n"
      "set ylabel {}\n"
      "set grid xtics ytics mxtics mytics\n"
      "set key top right\n"
      "plot {} using 1:2 with points pt 7 ps 1.3 lc rgb '#1f77b4' title 'runs', \\\n"
      "     {} using 1:2:3 with labels left offset char 0.8,0.5 font ',8' notitle, \\\n"
      "     {} using 1:2 with linespoints lw 2 pt 6 ps 2.2 lc rgb '#d62728' title 'Pareto front (not beaten on "
      "both)'\n",
      gnuplotQuoted(path),
      gnuplotQuoted(fmt::format("dem accuracy: {} ({}), {:.4g} s simulated", scene, probeKindName(kind), until)),
      xlo / 2.0, xhi * 4.0, ylo / 3.0, yhi * 3.0,
      gnuplotQuoted(ylabel + (floored ? fmt::format(" (0 drawn at {:.2g})", floor) : std::string())),
      gnuplotQuoted(dir + "/points.dat"), gnuplotQuoted(dir + "/points.dat"), gnuplotQuoted(dir + "/front.dat"));
  runGnuplot(scratch.write("plot.gp", script), fmt::format("--plot {}", path));
}

// ---- The command ------------------------------------------------------------------------

void accuracy(const AccuracyOptions& o) {
  // Every argument is checked before anything runs or is written.
  if (o.until && !(*o.until > 0.0 && std::isfinite(*o.until)))
    throw UsageError(fmt::format("--until must be > 0 s, got {}", *o.until));
  if (!o.plot.empty()) {
    if (o.plot.size() < 5 || o.plot.substr(o.plot.size() - 4) != ".png")
      throw UsageError(fmt::format("--plot {}: must name a .png file", o.plot));
    if (!onPath("gnuplot")) throw Error("--plot needs gnuplot, which is not on PATH (Debian package gnuplot-nox)");
    checkOutputFile(o.plot, "--plot");
  }
  if (!o.csv.empty()) checkOutputFile(o.csv, "--csv");

  SceneSpec scene = loadScene(o.scene);
  if (o.until) scene.simulation.until = *o.until;
  if (o.threads >= 0) scene.simulation.threads = o.threads;
  const double until = scene.simulation.until;
  const ProbeKind kind = probeKindOf(scene);

  std::vector<Vary> vary;
  for (const std::string& item : o.vary) vary.push_back(parseVary(item));
  if (vary.empty()) vary = defaultVary(kind, hasFriction(scene));
  // Each value applied to a copy now, so that an unknown knob or a bad value stops the command
  // before the first run.
  struct Variant {
    std::string knob, value;
    SceneSpec spec;
  };
  std::vector<Variant> variants;
  for (const Vary& v : vary) {
    for (const std::string& value : v.values) {
      Variant var{v.knob, value, scene};
      try {
        applyKnob(var.spec, v.knob, value);
      } catch (const Error& e) { throw UsageError(fmt::format("--vary {}={}: {}", v.knob, value, e.what())); }
      variants.push_back(std::move(var));
    }
  }

  // The reference and the scene as written must build (their errors end the command).
  SceneSpec refSpec = scene;
  applyFidelity(refSpec, Fidelity::Reference);
  World refWorld(refSpec);
  World asWritten(scene);
  if (kind == ProbeKind::Impact) {
    // Built only to be refused now, before the reference runs: ImpactProbe's constructor throws
    // unless the scene is two grains, or one grain and plane walls.
    [[maybe_unused]] const ImpactProbe refusesAnyOtherScene(asWritten);
  }
  const int threads = asWritten.threads();

  RunResult ref;
  ref.knob = "reference";
  simulate(refWorld, kind, until, ref, "reference");
  if (!ref.error.empty()) throw Error("the reference run failed: " + ref.error);
  if (kind == ProbeKind::Impact && std::isnan(ref.impact.restitution))
    throw Error(fmt::format("the reference run measured no complete impact: {}", ref.impact.note));
  RunResult base;
  base.knob = "as_written";
  simulate(asWritten, kind, until, base, "as written");
  if (!base.error.empty()) throw Error("the scene as written failed: " + base.error);

  std::vector<RunResult> rows;
  for (std::size_t k = 0; k < variants.size(); ++k) {
    RunResult r;
    r.knob = variants[k].knob;
    r.value = variants[k].value;
    try {
      World w(std::move(variants[k].spec));
      simulate(w, kind, until, r, fmt::format("[{}/{}] {}", k + 1, variants.size(), r.label()));
    } catch (const std::exception& e) {
      // A refused variant (dt past the stable limit, a law the scene's inputs do not fit) is a row.
      r.error = e.what();
    }
    rows.push_back(std::move(r));
  }

  // Speed-ups against the scene as written and errors against the reference.
  std::vector<RunResult*> all = {&ref, &base};
  for (RunResult& r : rows) all.push_back(&r);
  for (RunResult* r : all) {
    if (r->wall > 0.0) r->speedup = base.wall / r->wall;
    if (!r->error.empty()) continue;
    // The reference has no errors against itself; an impact's closed forms apply to it too.
    if (kind == ProbeKind::Flow) {
      if (r != &ref) r->errors = flowErrors(r->flow, ref.flow);
    } else {
      if (r != &ref) r->errors = impactErrors(r->impact, ref.impact);
      r->closed = closedFormErrors(r->impact);
    }
  }
  const std::vector<const RunResult*> printed(all.begin(), all.end());

  if (o.json) {
    std::printf("{\"scene\": %s, \"kind\": \"%s\", \"until\": %s, \"threads\": %d,\n", jsonString(scene.name).c_str(),
                probeKindName(kind), jsonNumber(until).c_str(), threads);
    std::printf(" \"reference\": %s,\n", jsonRun(ref, kind).c_str());
    std::printf(" \"as_written\": %s,\n", jsonRun(base, kind).c_str());
    std::printf(" \"rows\": [\n");
    for (std::size_t k = 0; k < rows.size(); ++k)
      std::printf("  %s%s\n", jsonRun(rows[k], kind).c_str(), k + 1 < rows.size() ? "," : "");
    std::printf(" ]}\n");
  } else {
    printTable(scene.name, kind, until, threads, ref, printed);
  }
  std::fflush(stdout);
  if (!o.csv.empty()) writeCsv(o.csv, kind, printed);
  if (!o.plot.empty()) writePlot(o.plot, scene.name, kind, until, printed);
}

}  // namespace

void addAccuracyCommands(CLI::App& app) {
  auto o = std::make_shared<AccuracyOptions>();
  std::string knobs;
  for (const KnobInfo& k : accuracyKnobs()) knobs += fmt::format("\n  {:<10} {}", k.name, k.help);
  CLI::App* a = app.add_subcommand(
      "accuracy",
      "What accuracy costs in time: the scene at the reference fidelity, as written, and with one knob changed at a "
      "time, each for the same simulated time; wall time (simulation only), particle-steps/s, speed-up against the "
      "scene as written and errors against the reference.\n"
      "Flows: discharge = max over the sample times of |N(t) - N_ref(t)| / N_ref(end) (grains out by t, from the "
      "exit records); residence time mean and spread (pooled over batches); bed height (95th percentile of the grain "
      "centres' y, at the end); largest overlap; kinetic energy at the end: relative. fifo (the first-in-first-out "
      "index, gamma) and mixing (Lacey's index at the end): absolute differences.\n"
      "Binary impacts (one grain and plane walls, or two grains, no emitters): restitution, contact time and peak "
      "overlap, relative to the reference run and to the closed forms (linear law; undamped Hertz; damped Hertz: "
      "restitution only).\n"
      "Knobs:" +
          knobs);
  a->add_option("scene", o->scene, "Scene file (TOML)")->required();
  std::string defaults;
  for (const Vary& v : defaultVary(ProbeKind::Impact, true)) {
    defaults += " " + v.knob + "=";
    for (std::size_t k = 0; k < v.values.size(); ++k) defaults += (k ? "," : "") + v.values[k];
  }
  a->add_option(
       "--vary", o->vary,
       "KNOB=V1,V2,...: run each value (repeatable); default" + defaults +
           " (flows: without dt_safety=0.05 and precision; friction_history only where the scene has friction)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  a->add_option("--until", o->until, "Simulated time of every run, s (default: simulation.until)");
  a->add_option("--threads", o->threads, "Threads (0: all cores; default: the scene's)")->check(CLI::NonNegativeNumber);
  a->add_flag("--json", o->json, "Print one JSON object instead of the table");
  a->add_option("--csv", o->csv, "Also write the rows (reference and as written first) to this CSV file");
  a->add_option("--plot", o->plot,
                "Also draw the main error (discharge; impacts: restitution against the asked value) "
                "against wall time with the Pareto front, to this PNG (needs gnuplot)");
  a->callback([o]() { accuracy(*o); });
}

}  // namespace dem::app
