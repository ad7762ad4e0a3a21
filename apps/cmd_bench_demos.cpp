// dem bench demos: every teaching demo run as a teacher would show it (video at 1280x720 and
// 30 fps by default), one `dem run` child each, and what it reached: the real-time factor and
// where the wall time went (simulation, drawing, encoding), from each run's run.json.
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "child_process.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "core/io/json.hpp"
#include "core/scenes/sweep.hpp"
#include "run_loop.hpp"

namespace dem::app {

namespace fs = std::filesystem;

namespace {

struct DemosOptions {
  std::string scenes = "assets/scenes/demos";
  std::string out = "out/bench_demos";
  std::optional<double> until;
  std::string size = "1280x720";
  int fps = 30;
  int threads = -1;
  bool noVideo = false;
  bool json = false;
  std::vector<std::string> only;
};

/// One demo: a scene file and the fields it runs with.
struct Demo {
  std::string name;
  std::string scene;
  std::vector<std::string> sets;
};

// The scenes of the demos folder in name order, and the dryer beside it in the interactive
// preset (the dryer's own file stays the paper's scene).
std::vector<Demo> findDemos(const DemosOptions& o) {
  std::error_code ec;
  if (!fs::is_directory(o.scenes, ec)) throw Error(fmt::format("--scenes {}: not a folder of demo scenes", o.scenes));
  std::vector<Demo> demos;
  for (const fs::directory_entry& e : fs::directory_iterator(o.scenes, ec))
    if (e.path().extension() == ".toml") demos.push_back({e.path().stem().string(), e.path().string(), {}});
  std::sort(demos.begin(), demos.end(), [](const Demo& a, const Demo& b) { return a.name < b.name; });
  const fs::path dryer = fs::path(o.scenes).parent_path() / "dryer.toml";
  if (fs::exists(dryer, ec))
    demos.push_back({"dryer_interactive", dryer.string(), {"simulation.fidelity=interactive"}});
  if (!o.only.empty()) {
    std::vector<Demo> chosen;
    for (const std::string& n : o.only) {
      auto it = std::find_if(demos.begin(), demos.end(), [&](const Demo& d) { return d.name == n; });
      if (it == demos.end()) {
        std::string known;
        for (const Demo& d : demos) known += (known.empty() ? "" : ", ") + d.name;
        throw Error(fmt::format("--only {}: no such demo (demos: {})", n, known));
      }
      chosen.push_back(*it);
    }
    demos = chosen;
  }
  if (demos.empty()) throw Error(fmt::format("--scenes {}: no .toml scenes there", o.scenes));
  return demos;
}

// The last non-empty line of a log: what a failed child said.
std::string lastLine(const std::string& path) {
  const std::string text = readWholeFile(path);
  std::size_t end = text.find_last_not_of("\n");
  if (end == std::string::npos) return "(no output)";
  std::size_t start = text.rfind('\n', end);
  return text.substr(start == std::string::npos ? 0 : start + 1,
                     end - (start == std::string::npos ? 0 : start + 1) + 1);
}

double number(const std::map<std::string, std::string>& m, const char* key) {
  auto it = m.find(key);
  return it == m.end() ? std::numeric_limits<double>::quiet_NaN() : std::stod(it->second);
}

void benchDemos(const DemosOptions& o) {
  const std::vector<Demo> demos = findDemos(o);
  prepareOutputDir(o.out, true);
  std::vector<std::map<std::string, std::string>> results;
  for (const Demo& d : demos) {
    const std::string runDir = o.out + "/" + d.name, log = o.out + "/" + d.name + ".log";
    std::error_code ec;
    // An earlier bench's run (it holds a run.json) is replaced; any other folder of that name
    // under --out is the user's and is left alone.
    if (fs::exists(runDir, ec) && !fs::is_empty(runDir, ec) && !fs::exists(runDir + "/run.json", ec))
      throw Error(fmt::format("--out {}: {} exists and is not a demo's run (no run.json); choose another --out", o.out,
                              runDir));
    fs::remove_all(runDir, ec);
    fs::remove(log, ec);
    std::vector<std::string> args = {"dem", "run", d.scene, "--out", runDir};
    // Frames 1/fps of simulated time apart: the video plays in real time, as a live view shows it.
    if (!o.noVideo)
      args.insert(args.end(), {"--video", o.out + "/" + d.name + ".mp4", "--size", o.size, "--fps",
                               std::to_string(o.fps), "--frame-interval", fmt::format("{:.17g}", 1.0 / o.fps)});
    if (o.until) args.insert(args.end(), {"--until", fmt::format("{}", *o.until)});
    if (o.threads >= 0) args.insert(args.end(), {"--threads", std::to_string(o.threads)});
    for (const std::string& s : d.sets) args.insert(args.end(), {"--set", s});
    if (!o.json) {
      std::printf("%s ...\n", d.name.c_str());
      std::fflush(stdout);
    }
    const int status = waitChild(spawnSelf(args, log, d.name), d.name);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw Error(fmt::format("demo {} ({}) failed: {} (log: {})", d.name, d.scene, lastLine(log), log));
    const std::string path = runDir + "/run.json";
    std::map<std::string, std::string> r = flatJsonNumbers(readWholeFile(path), path);
    r["name"] = d.name;
    results.push_back(r);
  }

  if (o.json) {
    std::string rows;
    for (const auto& r : results) {
      const double wall = number(r, "wall_s");
      auto share = [&](const char* k) { return jsonNumber(number(r, k) / wall, 4); };
      rows += fmt::format(
          "{}\n  {{\"name\": {}, \"grains\": {}, \"dimension\": {}, \"simulated_s\": {}, \"wall_s\": {}, "
          "\"steps_per_s\": {}, \"particle_steps_per_s\": {}, \"realtime_factor\": {}, \"sim_share\": {}, "
          "\"draw_share\": {}, \"encode_share\": {}, \"threads\": {}}}",
          rows.empty() ? "" : ",", jsonString(r.at("name")), r.at("grains"), r.at("dimension"), r.at("simulated_s"),
          r.at("wall_s"), r.at("steps_per_s"), r.at("particle_steps_per_s"), r.at("realtime_factor"), share("sim_s"),
          share("draw_s"), share("encode_s"), r.at("threads"));
    }
    std::printf("{\"size\": %s, \"fps\": %d, \"video\": %s, \"demos\": [%s]}\n",
                jsonString(o.noVideo ? std::string() : o.size).c_str(), o.fps, o.noVideo ? "false" : "true",
                rows.c_str());
    return;
  }
  std::printf("\n%-20s %3s %7s %7s %7s %9s %10s %6s %6s %7s\n", "demo", "dim", "grains", "sim s", "wall s", "steps/s",
              "real time", "sim %", "draw %", "encode %");
  for (const auto& r : results) {
    const double wall = number(r, "wall_s");
    std::printf("%-20s %3s %7s %7.2f %7.2f %9.0f %9.2fx %6.0f %6.0f %7.0f\n", r.at("name").c_str(),
                r.at("dimension").c_str(), r.at("grains").c_str(), number(r, "simulated_s"), wall,
                number(r, "steps_per_s"), number(r, "realtime_factor"), 100.0 * number(r, "sim_s") / wall,
                100.0 * number(r, "draw_s") / wall, 100.0 * number(r, "encode_s") / wall);
  }
  std::printf("real time: simulated seconds per wall second, pictures and encoding included%s; outputs in %s\n",
              o.noVideo ? " (no video)" : fmt::format(" ({} at {} fps)", o.size, o.fps).c_str(), o.out.c_str());
}

}  // namespace

void addBenchDemosCommand(CLI::App& bench) {
  auto o = std::make_shared<DemosOptions>();
  CLI::App* d =
      bench.add_subcommand("demos", "Each teaching demo with video: grains, steps/s, real-time factor, shares");
  d->add_option("--scenes", o->scenes,
                "Folder of demo scenes (default assets/scenes/demos; the dryer beside it runs too)");
  d->add_option("--out", o->out, "Output folder for the runs and videos (default out/bench_demos)");
  d->add_option("--until", o->until, "End time of every demo, s (default: each scene's own)")
      ->check(CLI::PositiveNumber);
  d->add_option("--size", o->size, "Video frame size WxH (default 1280x720)");
  d->add_option("--fps", o->fps, "Video frames per second (default 30)")->check(CLI::PositiveNumber);
  d->add_option("--threads", o->threads, "Threads of each run (default: the scene's)")->check(CLI::NonNegativeNumber);
  d->add_option("--only", o->only, "Comma-separated demo names (default all)")->delimiter(',');
  d->add_flag("--no-video", o->noVideo, "Simulation only: no pictures");
  d->add_flag("--json", o->json, "Print one JSON object");
  d->callback([o]() { benchDemos(*o); });
}

}  // namespace dem::app
