/// `dem sweep SCENE --set KEY=V1,V2,...`: each point of the product of the values runs as a
/// child `dem run` (this same program), J at a time, and leaves one row in DIR/sweep.csv.
/// A point with an ok row is not run again, so an interrupted or partly failed sweep resumes
/// with the same command. `--emit-array slurm` writes a Slurm job array instead, whose tasks
/// run `--point I` each; `--collect DIR` gathers their rows.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "child_process.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "core/scenes/fidelity.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/scenes/sweep.hpp"
#include "run_loop.hpp"

namespace dem::app {

namespace {

namespace fs = std::filesystem;

struct SweepOptions {
  std::string scene;
  std::vector<std::string> sets;  // KEY=V1,V2,..., in the order given (the columns' order)
  int seeds = 0;
  int jobs = 1;
  std::string out;
  std::optional<double> until;
  std::optional<double> dt;
  std::optional<int> threads;
  std::string fidelity;
  std::string emitArray;
  std::optional<long long> point;
  std::string collect;
};

// A sweep checked through: its points, what every child gets, the table's columns.
struct Sweep {
  SweepPlan plan;
  std::vector<FieldOverride> fixed;  // --fidelity, before each point's own overrides
  std::vector<std::string> runArgs;  // --until, --dt, --threads of every child
  std::vector<std::string> columns;
  std::size_t jobs = 1;
};

// SIGINT, SIGTERM and SIGCHLD, blocked while a sweep runs and taken by sigwaitinfo: a stop
// or a child's end that comes between two checks stays pending, never lost (a handler and a
// blocking waitpid would miss a stop that came just before the wait).
class Signals {
 public:
  Signals() {
    sigemptyset(&set_);
    for (int sig : {SIGINT, SIGTERM, SIGCHLD}) sigaddset(&set_, sig);
    sigprocmask(SIG_BLOCK, &set_, &old_);
  }
  ~Signals() {
    // A second Ctrl-C still pending must not kill the program as the mask is restored.
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGINT);
    sigaddset(&stop, SIGTERM);
    const timespec zero{0, 0};
    while (sigtimedwait(&stop, nullptr, &zero) > 0) {}
    sigprocmask(SIG_SETMASK, &old_, nullptr);
  }
  Signals(const Signals&) = delete;
  Signals& operator=(const Signals&) = delete;

  /// Sleeps until a signal of the set; true when it asks to stop (SIGINT, SIGTERM).
  bool wait() {
    const int sig = sigwaitinfo(&set_, nullptr);
    return sig == SIGINT || sig == SIGTERM;
  }

 private:
  sigset_t set_{}, old_{};
};

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (std::size_t k = 0; k < v.size(); ++k) out += (k ? sep : "") + v[k];
  return out;
}

// "1 point", "12 points".
std::string pointCount(std::size_t n) { return fmt::format("{} point{}", n, n == 1 ? "" : "s"); }

std::string runName(std::size_t index) { return fmt::format("{:04d}", index); }

// The key of a point in sweep.csv: its axis cells (never holding the separator, a control character).
std::string rowKey(const std::vector<std::string>& cells, std::size_t axes) {
  return joined(std::vector<std::string>(cells.begin(), cells.begin() + static_cast<std::ptrdiff_t>(axes)), "\x1f");
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// Writes `text` to `path` through a temporary file and a rename: a reader never sees half a file.
void writeWhole(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    if (!f.flush()) throw Error(fmt::format("{}: cannot write", tmp));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw Error(fmt::format("{}: cannot write: {}", path, ec.message()));
}

void checkPositive(const std::optional<double>& v, const char* option) {
  if (v && (!(*v > 0.0) || !std::isfinite(*v)))
    throw UsageError(fmt::format("{} must be a positive number of seconds, got {}", option, *v));
}

// Every check before anything is written: the options, the axes and each point's scene.
Sweep prepare(const SweepOptions& o) {
  if (o.scene.empty()) throw UsageError("dem sweep: a SCENE file is required");
  if (o.sets.empty()) throw UsageError("dem sweep: at least one --set KEY=V1,V2,... is required");
  if (o.out.empty()) throw UsageError("dem sweep: --out DIR is required (the runs and sweep.csv go there)");
  if (o.jobs < 0) throw UsageError(fmt::format("--jobs must be >= 0 (0: one per core), got {}", o.jobs));
  if (o.seeds < 0) throw UsageError(fmt::format("--seeds must be >= 0, got {}", o.seeds));
  if (o.threads && *o.threads < 0)
    throw UsageError(fmt::format("--threads must be >= 0 (0: all cores), got {}", *o.threads));
  checkPositive(o.until, "--until");
  checkPositive(o.dt, "--dt");
  if (!o.emitArray.empty() && o.emitArray != "slurm")
    throw UsageError(fmt::format("--emit-array must be slurm, got '{}'", o.emitArray));
  if (!o.emitArray.empty() && o.point)
    throw UsageError("--point runs one task of an array: it cannot be given with --emit-array");
  if (!o.fidelity.empty()) {
    try {
      parseFidelity(o.fidelity, "--fidelity");
    } catch (const Error& e) { throw UsageError(e.what()); }
  }

  std::vector<SweepAxis> axes;
  try {
    for (const std::string& s : o.sets) axes.push_back(parseSweepAxis(s));
    if (o.seeds > 0) {
      for (const SweepAxis& a : axes)
        if (a.key == "simulation.seed")
          throw Error(fmt::format("--seeds {}: --set {}=... sets the seed too", o.seeds, a.key));
      axes.push_back(seedAxis(o.seeds));
    }
    for (const SweepAxis& a : axes)
      if (!o.fidelity.empty() && a.key == "simulation.fidelity")
        throw Error(fmt::format("--fidelity {}: --set {}=... sets the fidelity too", o.fidelity, a.key));
  } catch (const UsageError&) { throw; } catch (const Error& e) {
    throw UsageError(e.what());
  }
  Sweep s{[&] {
            try {
              return SweepPlan(std::move(axes));
            } catch (const Error& e) { throw UsageError(e.what()); }
          }(),
          {},
          {},
          {},
          1};
  s.columns = s.plan.columns();
  if (!o.fidelity.empty()) s.fixed.push_back({"simulation.fidelity", o.fidelity});
  if (o.point && (*o.point < 0 || static_cast<std::size_t>(*o.point) >= s.plan.size()))
    throw UsageError(
        fmt::format("--point {}: the sweep has {} (0..{})", *o.point, pointCount(s.plan.size()), s.plan.size() - 1));

  s.jobs = o.jobs > 0 ? static_cast<std::size_t>(o.jobs) : std::max(1u, std::thread::hardware_concurrency());
  if (o.until) s.runArgs.insert(s.runArgs.end(), {"--until", fmt::format("{}", *o.until)});
  if (o.dt) s.runArgs.insert(s.runArgs.end(), {"--dt", fmt::format("{}", *o.dt)});
  // Children share the cores: one thread each when several run at once, unless told.
  if (o.threads)
    s.runArgs.insert(s.runArgs.end(), {"--threads", std::to_string(*o.threads)});
  else if (s.jobs > 1 && !o.point && o.emitArray.empty())
    s.runArgs.insert(s.runArgs.end(), {"--threads", "1"});

  // Each point's scene parses (fields, types, values): a typo fails here, not in run 37.
  const std::string text = readSceneText(o.scene);
  auto check = [&](std::size_t k) {
    std::vector<FieldOverride> all = s.fixed;
    for (const FieldOverride& f : s.plan.overrides(k)) all.push_back(f);
    try {
      parseScene(text, o.scene, all);
    } catch (const Error& e) { throw Error(fmt::format("point {} ({}): {}", k, s.plan.label(k), e.what())); }
  };
  if (o.point)
    check(static_cast<std::size_t>(*o.point));
  else
    for (std::size_t k = 0; k < s.plan.size(); ++k) check(k);
  return s;
}

// The ok rows of an existing sweep.csv (failed and torn rows are dropped: rerun).
struct Table {
  std::vector<std::string> rows;  // CSV lines, as read
  std::set<std::string> done;     // rowKey of each
  bool exists = false;
  bool clean = true;  // false: some line was dropped, the file is rewritten
};

Table readTable(const std::string& path, const Sweep& s) {
  Table t;
  std::error_code ec;
  if (!fs::exists(path, ec)) return t;
  const std::string text = readWholeFile(path);
  const std::vector<std::string> all = lines(text);
  t.exists = true;
  if (all.empty()) return t;
  const std::vector<std::string> header = csvSplit(all.front());
  if (header != s.columns)
    throw Error(fmt::format(
        "{}: its columns ({}) are not this sweep's ({}): use the --set list it was made with, or another --out", path,
        joined(header, ","), joined(s.columns, ",")));
  t.clean = text.back() == '\n';
  const std::size_t statusColumn = s.plan.axes().size();
  for (std::size_t k = 1; k < all.size(); ++k) {
    const std::vector<std::string> cells = csvSplit(all[k]);
    if (cells.size() != s.columns.size() || cells[statusColumn] != "ok" ||
        (k + 1 == all.size() && text.back() != '\n')) {
      t.clean = false;
      continue;
    }
    t.rows.push_back(all[k]);
    t.done.insert(rowKey(cells, statusColumn));
  }
  return t;
}

// /proc/self/cmdline: the command line exactly as given (arguments split at NUL bytes).
std::vector<std::string> commandLine() {
  std::vector<std::string> out;
  const std::string raw = readWholeFile("/proc/self/cmdline");
  std::size_t start = 0;
  for (std::size_t k = 0; k < raw.size(); ++k) {
    if (raw[k] != '\0') continue;
    out.push_back(raw.substr(start, k - start));
    start = k + 1;
  }
  return out;
}

void writeSweepJson(const std::string& out, const std::string& scene, const Sweep& s) {
  const std::string path = out + "/sweep.json";
  std::error_code ec;
  if (fs::exists(path, ec)) return;  // the first run's record
  std::vector<std::string> cmd;
  for (const std::string& a : commandLine()) cmd.push_back(jsonString(a));
  std::string axes;
  for (const SweepAxis& a : s.plan.axes()) {
    std::vector<std::string> values;
    for (const std::string& v : a.values) values.push_back(jsonString(v));
    axes += fmt::format("{}\n  {{\"key\": {}, \"column\": {}, \"values\": [{}]}}", axes.empty() ? "" : ",",
                        jsonString(a.key), jsonString(a.column), joined(values, ", "));
  }
  writeWhole(path, fmt::format("{{\"command\": [{}],\n \"scene\": {},\n \"points\": {},\n \"axes\": [{}]}}\n",
                               joined(cmd, ", "), jsonString(scene), s.plan.size(), axes));
}

// The child's command: `dem run SCENE --out RUN` with the sweep's options and the point's fields.
std::vector<std::string> childArgs(const SweepOptions& o, const Sweep& s, std::size_t index,
                                   const std::string& runDir) {
  std::vector<std::string> args = {"dem", "run", o.scene, "--out", runDir};
  args.insert(args.end(), s.runArgs.begin(), s.runArgs.end());
  for (const FieldOverride& f : s.fixed) args.insert(args.end(), {"--set", overrideText(f)});
  for (const FieldOverride& f : s.plan.overrides(index)) args.insert(args.end(), {"--set", overrideText(f)});
  return args;
}

struct Child {
  std::size_t index = 0;
  std::string runDir;
  double start = 0.0;
};

// Starts one point in a fresh DIR/runs/NNNN (what an earlier try left is removed first, so a
// stale measures.json is never read). Its stdout and stderr go to log.txt after its command.
pid_t launch(const SweepOptions& o, const Sweep& s, std::size_t index, Child& child) {
  child.index = index;
  child.runDir = o.out + "/runs/" + runName(index);
  std::error_code ec;
  fs::remove_all(child.runDir, ec);
  if (!fs::create_directories(child.runDir, ec))
    throw Error(fmt::format("{}: cannot create folder: {}", child.runDir, ec.message()));
  const std::vector<std::string> args = childArgs(o, s, index, child.runDir);
  const std::string log = child.runDir + "/log.txt";
  std::ofstream(log) << joined(args, " ") << "\n";
  const pid_t pid = spawnSelf(args, log, fmt::format("point {}", index));
  child.start = nowSeconds();
  return pid;
}

// A finished point's row: its values, the status, the measures of its measures.json, wall_s.
std::vector<std::string> rowOf(const Sweep& s, const Child& c, int status, double wall, std::string& note) {
  std::vector<std::string> cells = s.plan.values(c.index);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
    cells.emplace_back("ok");
  else if (WIFEXITED(status))
    cells.push_back(fmt::format("failed: exit {}", WEXITSTATUS(status)));
  else
    cells.push_back(fmt::format("failed: signal {}", WIFSIGNALED(status) ? WTERMSIG(status) : 0));
  std::map<std::string, std::string> measures;
  const std::string path = c.runDir + "/measures.json";
  std::error_code ec;
  if (fs::exists(path, ec)) {
    try {
      measures = flatJsonNumbers(readWholeFile(path), path);
    } catch (const Error& e) { note = fmt::format(" (measures left empty: {})", e.what()); }
  }
  for (const char* m : kSweepMeasures) {
    auto it = measures.find(m);
    cells.push_back(it == measures.end() ? std::string() : it->second);
  }
  cells.push_back(fmt::format("{:.3f}", wall));
  return cells;
}

// Waits for `pid` (signals are blocked: nothing interrupts the wait).
int waitFor(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 0;
  return status;
}

void runAll(const SweepOptions& o, const Sweep& s) {
  const std::string csvPath = o.out + "/sweep.csv";
  Table table = readTable(csvPath, s);
  prepareOutputDir(o.out, false);
  writeSweepJson(o.out, o.scene, s);
  // Failed and torn rows go (their points run again); the ok ones stay, in their order.
  if (table.exists && !table.clean) {
    std::string text = csvRow(s.columns) + "\n";
    for (const std::string& r : table.rows) text += r + "\n";
    writeWhole(csvPath, text);
  }
  std::error_code ec;
  const bool needHeader = !table.exists || fs::file_size(csvPath, ec) == 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv(std::fopen(csvPath.c_str(), "a"), &std::fclose);
  if (!csv) throw Error(fmt::format("{}: cannot open for appending: {}", csvPath, std::strerror(errno)));
  if (needHeader) {
    std::fprintf(csv.get(), "%s\n", csvRow(s.columns).c_str());
    std::fflush(csv.get());
  }
  fs::create_directories(o.out + "/runs", ec);

  const std::size_t axes = s.plan.axes().size();
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < s.plan.size(); ++k)
    if (!table.done.count(rowKey(s.plan.values(k), axes))) todo.push_back(k);
  const std::size_t before = s.plan.size() - todo.size();
  std::vector<std::string> shape;
  for (const SweepAxis& a : s.plan.axes()) shape.push_back(fmt::format("{} ({})", a.column, a.values.size()));
  const std::string pace = todo.empty() ? "" : fmt::format(", {} at a time", std::min(s.jobs, todo.size()));
  std::printf("sweep: %s over %s; %zu done before, %zu to run%s\n", pointCount(s.plan.size()).c_str(),
              joined(shape, " x ").c_str(), before, todo.size(), pace.c_str());
  std::fflush(stdout);

  Signals signals;
  std::map<pid_t, Child> running;
  std::size_t next = 0, finished = before, ok = 0, failed = 0;
  bool stop = false;
  std::string firstFailure;
  const double t0 = nowSeconds();
  auto finish = [&](const Child& c, int status) {
    const double wall = nowSeconds() - c.start;
    std::string note;
    const std::vector<std::string> cells = rowOf(s, c, status, wall, note);
    std::fprintf(csv.get(), "%s\n", csvRow(cells).c_str());
    std::fflush(csv.get());
    const std::string& st = cells[axes];
    ++finished;
    if (st == "ok") {
      ++ok;
    } else {
      ++failed;
      if (firstFailure.empty()) firstFailure = c.runDir + "/log.txt";
      note += fmt::format(" (see {}/log.txt)", c.runDir);
    }
    std::printf("[%zu/%zu] %s: %s, %.1f s%s\n", finished, s.plan.size(), s.plan.label(c.index).c_str(), st.c_str(),
                wall, note.c_str());
    std::fflush(stdout);
  };
  try {
    while (true) {
      while (!stop && running.size() < s.jobs && next < todo.size()) {
        Child c;
        const pid_t pid = launch(o, s, todo[next++], c);
        running.emplace(pid, c);
      }
      // Every child that has ended, then a stop, then sleep until the next signal.
      int status = 0;
      for (pid_t pid; !running.empty() && (pid = waitpid(-1, &status, WNOHANG)) > 0;) {
        auto it = running.find(pid);
        if (it == running.end()) continue;
        const Child c = it->second;
        running.erase(it);
        // A child ended by Ctrl-C (the terminal signals the whole group) stops the sweep,
        // killed by it or stopped cleanly (dem run exits 128 + the signal); a child that ran
        // to its end is a finished point even if the stop came meanwhile.
        const bool exitedOk = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (WIFSIGNALED(status) && (WTERMSIG(status) == SIGINT || WTERMSIG(status) == SIGTERM)) stop = true;
        if (WIFEXITED(status) && (WEXITSTATUS(status) == 128 + SIGINT || WEXITSTATUS(status) == 128 + SIGTERM))
          stop = true;
        if (!stop || exitedOk) finish(c, status);
      }
      if (stop || (running.empty() && next == todo.size())) break;
      if (running.size() < s.jobs && next < todo.size()) continue;
      if (signals.wait()) stop = true;
    }
  } catch (...) {
    // A child that could not start, a row that could not be written: no run is left behind.
    for (const auto& [pid, c] : running) kill(pid, SIGTERM);
    for (const auto& [pid, c] : running) waitFor(pid);
    throw;
  }
  if (stop) {
    for (const auto& [pid, c] : running) kill(pid, SIGTERM);
    std::size_t stopped = 0;
    for (const auto& [pid, c] : running) {
      const int status = waitFor(pid);
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
        finish(c, status);
      else
        ++stopped;
    }
    throw Interrupted(
        fmt::format("sweep interrupted: {} of {} finished, {} stopped, {} not started; {} holds the finished "
                    "rows (the same command goes on)",
                    finished, pointCount(s.plan.size()), stopped, todo.size() - next, csvPath));
  }
  std::printf("sweep: %s: %zu ok, %zu failed; %zu run now in %.1f s, %zu done before; wrote %s\n",
              pointCount(s.plan.size()).c_str(), before + ok, failed, ok + failed, nowSeconds() - t0, before,
              csvPath.c_str());
  if (failed)
    throw Error(fmt::format("sweep: {} of {} failed (first: {}); the same command runs them again", failed,
                            pointCount(s.plan.size()), firstFailure));
}

// `--point I`: one point, its row in DIR/rows/I.csv (header and row), as a Slurm task runs it.
void runPoint(const SweepOptions& o, const Sweep& s) {
  const std::size_t index = static_cast<std::size_t>(*o.point);
  const std::string rowPath = fmt::format("{}/rows/{}.csv", o.out, index);
  std::error_code ec;
  if (fs::exists(rowPath, ec)) {
    const std::vector<std::string> l = lines(readWholeFile(rowPath));
    if (l.size() == 2 && csvSplit(l[0]) == s.columns && csvSplit(l[1]).size() == s.columns.size() &&
        csvSplit(l[1])[s.plan.axes().size()] == "ok") {
      std::printf("[point %zu of %zu] %s: already done (%s)\n", index, s.plan.size(), s.plan.label(index).c_str(),
                  rowPath.c_str());
      return;
    }
  }
  prepareOutputDir(o.out, false);
  fs::create_directories(o.out + "/rows", ec);
  Signals signals;
  Child c;
  const pid_t pid = launch(o, s, index, c);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (signals.wait()) {
      kill(pid, SIGTERM);
      waitFor(pid);
      throw Interrupted(fmt::format("sweep point {} interrupted: no row written", index));
    }
  }
  const double wall = nowSeconds() - c.start;
  std::string note;
  const std::vector<std::string> cells = rowOf(s, c, status, wall, note);
  writeWhole(rowPath, csvRow(s.columns) + "\n" + csvRow(cells) + "\n");
  const std::string& st = cells[s.plan.axes().size()];
  std::printf("[point %zu of %zu] %s: %s, %.1f s%s; wrote %s\n", index, s.plan.size(), s.plan.label(index).c_str(),
              st.c_str(), wall, note.c_str(), rowPath.c_str());
  if (st != "ok") throw Error(fmt::format("sweep point {}: {} (see {}/log.txt)", index, st, c.runDir));
}

// A word for a POSIX shell: single-quoted, with each ' written '\''.
std::string shellWord(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// `--emit-array slurm`: DIR/sweep.sbatch (one array task per point) and DIR/manifest.tsv.
void emitSlurm(const SweepOptions& o, const Sweep& s) {
  prepareOutputDir(o.out, false);
  writeSweepJson(o.out, o.scene, s);
  std::string manifest = "index";
  for (const SweepAxis& a : s.plan.axes()) manifest += "\t" + a.column;
  manifest += "\n";
  for (std::size_t k = 0; k < s.plan.size(); ++k)
    manifest += std::to_string(k) + "\t" + joined(s.plan.values(k), "\t") + "\n";
  writeWhole(o.out + "/manifest.tsv", manifest);

  // Absolute paths: the tasks run wherever Slurm starts them.
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  const std::string out = fs::absolute(o.out).lexically_normal().string();
  std::vector<std::string> cmd = {exe, "sweep", fs::absolute(o.scene).lexically_normal().string()};
  for (const std::string& set : o.sets) cmd.insert(cmd.end(), {"--set", set});
  if (o.seeds > 0) cmd.insert(cmd.end(), {"--seeds", std::to_string(o.seeds)});
  if (o.until) cmd.insert(cmd.end(), {"--until", fmt::format("{}", *o.until)});
  if (o.dt) cmd.insert(cmd.end(), {"--dt", fmt::format("{}", *o.dt)});
  if (o.threads) cmd.insert(cmd.end(), {"--threads", std::to_string(*o.threads)});
  if (!o.fidelity.empty()) cmd.insert(cmd.end(), {"--fidelity", o.fidelity});
  cmd.insert(cmd.end(), {"--out", out});
  std::string line;
  for (const std::string& w : cmd) line += shellWord(w) + " ";
  std::string script = fmt::format(
      "#!/bin/bash\n"
      "# dem sweep as a Slurm job array: task I runs point I of manifest.tsv and writes\n"
      "# rows/I.csv. When all are done: {} sweep --collect {}\n"
      "#SBATCH --job-name=dem-sweep\n"
      "#SBATCH --array=0-{}\n"
      "#SBATCH --output={}/slurm-%A_%a.out\n",
      shellWord(exe), shellWord(out), s.plan.size() - 1, out);
  if (o.threads && *o.threads > 0) script += fmt::format("#SBATCH --cpus-per-task={}\n", *o.threads);
  script += "exec " + line + "--point \"$SLURM_ARRAY_TASK_ID\"\n";
  writeWhole(o.out + "/sweep.sbatch", script);
  std::printf(
      "wrote %s/sweep.sbatch (array 0-%zu) and %s/manifest.tsv: sbatch %s/sweep.sbatch, then dem sweep --collect %s\n",
      o.out.c_str(), s.plan.size() - 1, o.out.c_str(), o.out.c_str(), o.out.c_str());
}

// `--collect DIR`: DIR/rows/*.csv, in point order, into DIR/sweep.csv.
void collect(const std::string& dir) {
  const fs::path rowsDir = fs::path(dir) / "rows";
  std::error_code ec;
  if (!fs::is_directory(rowsDir, ec))
    throw Error(
        fmt::format("--collect {}: no folder {} (the array's tasks write their rows there)", dir, rowsDir.string()));
  std::map<std::size_t, std::string> rows;  // point index -> row
  std::vector<std::string> header;
  std::string headerFile;
  for (const fs::directory_entry& e : fs::directory_iterator(rowsDir, ec)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".csv" || stem.empty() || stem.size() > 9 ||
        !std::all_of(stem.begin(), stem.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
      continue;
    const std::vector<std::string> l = lines(readWholeFile(e.path().string()));
    if (l.size() != 2)
      throw Error(
          fmt::format("--collect {}: {} holds {} lines, not a header and a row", dir, e.path().string(), l.size()));
    const std::vector<std::string> h = csvSplit(l[0]);
    if (header.empty())
      header = h, headerFile = e.path().string();
    else if (h != header)
      throw Error(fmt::format("--collect {}: {} has other columns than {} ({} vs {})", dir, e.path().string(),
                              headerFile, joined(h, ","), joined(header, ",")));
    rows[std::stoul(stem)] = l[1];
  }
  if (rows.empty()) throw Error(fmt::format("--collect {}: {} holds no rows (I.csv)", dir, rowsDir.string()));
  const std::string csvPath = dir + "/sweep.csv";
  if (fs::exists(csvPath, ec)) {
    const std::vector<std::string> l = lines(readWholeFile(csvPath));
    if (!l.empty() && csvSplit(l[0]) != header)
      throw Error(fmt::format("--collect {}: {} has other columns ({}) than the rows ({})", dir, csvPath,
                              joined(csvSplit(l[0]), ","), joined(header, ",")));
  }
  const std::size_t status = std::find(header.begin(), header.end(), "status") - header.begin();
  std::string text = csvRow(header) + "\n";
  std::size_t ok = 0;
  for (const auto& [k, r] : rows) {
    text += r + "\n";
    const std::vector<std::string> cells = csvSplit(r);
    if (status < cells.size() && cells[status] == "ok") ++ok;
  }
  writeWhole(csvPath, text);
  // The manifest says how many points there are: name those with no row yet.
  std::string missing;
  std::size_t points = rows.size(), absent = 0;
  if (const std::vector<std::string> manifest = lines(readWholeFile(dir + "/manifest.tsv")); manifest.size() > 1) {
    points = manifest.size() - 1;
    for (std::size_t k = 0; k < points; ++k)
      if (!rows.count(k) && ++absent <= 10) missing += fmt::format("{}{}", absent > 1 ? ", " : "", k);
    if (absent > 10) missing += ", ...";
  }
  const std::string gaps = absent ? fmt::format("; no row yet for {}: {}", pointCount(absent), missing) : "";
  std::printf("collected %zu rows (%zu ok, %zu failed) of %s into %s%s\n", rows.size(), ok, rows.size() - ok,
              pointCount(points).c_str(), csvPath.c_str(), gaps.c_str());
}

void sweep(const SweepOptions& o) {
  if (!o.collect.empty()) {
    if (!o.scene.empty() || !o.sets.empty())
      throw UsageError("--collect DIR takes no SCENE or --set: it gathers DIR/rows/*.csv");
    collect(o.collect);
    return;
  }
  const Sweep s = prepare(o);
  if (!o.emitArray.empty())
    emitSlurm(o, s);
  else if (o.point)
    runPoint(o, s);
  else
    runAll(o, s);
}

}  // namespace

void addSweepCommands(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* c = app.add_subcommand(
      "sweep",
      "Run a scene over the product of field values, each point a `dem run` in DIR/runs/NNNN, one row per point in "
      "DIR/sweep.csv (the fields, status, measures of measures.json, wall_s). Points with an ok row are not run "
      "again.");
  c->add_option("scene", o->scene, "Scene file (TOML)");
  c->add_option(
       "--set", o->sets,
       "KEY=V1,V2,...: sweep a scene field (repeatable; keys as dem run --set; values split at commas outside [] and "
       "quotes, so simulation.gravity=[0,-9.81,0],[0,-5,0] is two)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  c->add_option("--seeds", o->seeds, "Add simulation.seed = 0..N-1 as one more axis (column seed)");
  c->add_option("--jobs", o->jobs, "Points run at once (0: one per core; default 1)");
  c->add_option("--out", o->out, "Sweep folder: runs/, sweep.csv, sweep.json (created when its parent exists)");
  c->add_option("--until", o->until, "End time of every run, s (default: simulation.until)");
  c->add_option("--dt", o->dt, "Time step of every run, s");
  c->add_option("--threads", o->threads, "Threads of each run (default: 1 when --jobs > 1, else the scene's)");
  c->add_option("--fidelity", o->fidelity, "simulation.fidelity of every run (reference, paper, fast, interactive)");
  c->add_option("--emit-array", o->emitArray,
                "slurm: write DIR/sweep.sbatch (a job array, a task per point) and DIR/manifest.tsv; run nothing");
  c->add_option("--point", o->point, "Run only point I (an array task) and write its row to DIR/rows/I.csv");
  c->add_option("--collect", o->collect, "Gather DIR/rows/*.csv into DIR/sweep.csv (after a job array)");
  c->callback([o]() { sweep(*o); });
}

}  // namespace dem::app
