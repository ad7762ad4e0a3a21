// The dem program end to end: run, restart, info, bench.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <catch2/catch.hpp>

#include "support/helpers.hpp"

using dem::test::runDem;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST_CASE("dem run --restart continues bit for bit: the final checkpoints are byte-identical", "[checkpoint][cli]") {
  std::string dir = dem::test::scratchDir("cli-restart");
  std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_small.toml";
  auto a = runDem("run " + scene + " --until 0.22 --out " + dir + "/straight");
  REQUIRE(a.exitCode == 0);
  auto b = runDem("run " + scene + " --until 0.12 --out " + dir + "/first");
  REQUIRE(b.exitCode == 0);
  auto c = runDem("run --restart " + dir + "/first/checkpoint.bin --until 0.22 --out " + dir + "/first");
  INFO(c.output);
  REQUIRE(c.exitCode == 0);
  std::string x = slurp(dir + "/straight/checkpoint.bin"), y = slurp(dir + "/first/checkpoint.bin");
  REQUIRE(x.size() > 1000);
  CHECK(x == y);
  // The restarted run appended to the series: same rows as the straight run.
  CHECK(slurp(dir + "/straight/series.csv") == slurp(dir + "/first/series.csv"));
}

TEST_CASE("dem run --restart continues the sampled measures: mixing.csv and surface.csv as the straight run's",
          "[checkpoint][cli]") {
  // dryer_small releases at 0.2 s, where the halves are fixed; the checkpoint at 0.27 s is past it.
  std::string dir = dem::test::scratchDir("cli-restart-mixing");
  std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_small.toml";
  const std::string measures =
      " --set output.measures=true --set output.mixing_every=0.02 --set output.surface_every=0.02 --set "
      "output.surface_from=0.1";
  REQUIRE(runDem("run " + scene + measures + " --until 0.34 --out " + dir + "/straight").exitCode == 0);
  REQUIRE(runDem("run " + scene + measures + " --until 0.27 --out " + dir + "/first").exitCode == 0);
  auto c = runDem("run --restart " + dir + "/first/checkpoint.bin --until 0.34 --out " + dir + "/first");
  INFO(c.output);
  REQUIRE(c.exitCode == 0);
  CHECK(c.output.find("not continued") == std::string::npos);
  const std::string straight = slurp(dir + "/straight/mixing.csv");
  // Rows from 0.2 s every 0.02 s, then the end: the halves were labelled and mixed some.
  CHECK(std::count(straight.begin(), straight.end(), '\n') >= 8);
  CHECK(straight == slurp(dir + "/first/mixing.csv"));
  CHECK(slurp(dir + "/straight/mixing_rows.csv") == slurp(dir + "/first/mixing_rows.csv"));
  const std::string surface = slurp(dir + "/straight/surface.csv");
  CHECK(std::count(surface.begin(), surface.end(), '\n') == 14);  // the header and 13 samples, 0.1 to 0.34 s
  CHECK(surface == slurp(dir + "/first/surface.csv"));
  CHECK(slurp(dir + "/straight/checkpoint.bin") == slurp(dir + "/first/checkpoint.bin"));
}

TEST_CASE("dem bench pack --json prints the documented keys", "[cli][bench]") {
  auto r = runDem("bench pack --n 500 --steps 50 --repeat 1 --settle 0.001 --json");
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  for (const char* key :
       {"\"particle_steps_per_s\"", "\"particles\": 500", "\"steps\": 50", "\"contacts_per_particle\"",
        "\"bytes_per_particle\"", "\"bytes_by_part\"", "\"neighbor_list\"", "\"peak_rss_per_particle\"",
        "\"startup_rss_mb\"", "\"state_hash\"", "\"arch\"", "\"threads\"", "\"threads_used\""})
    CHECK(r.output.find(key) != std::string::npos);
  auto wrong = runDem("bench pack --n 500 --steps 50 --repeat 1 --settle 0.001 --expect-hash 0123");
  CHECK(wrong.exitCode == 1);
  CHECK(wrong.output.find("--expect-hash") != std::string::npos);
}

TEST_CASE("dem info --json escapes the scene name: a quote in it still gives valid JSON", "[cli]") {
  std::string dir = dem::test::scratchDir("cli-info-json");
  std::string scene = dir + "/quote.toml";
  std::ofstream(scene) << R"(name = "a\"b"
[simulation]
until = 0.001
[[particle]]
position = [0, 0, 0]
radius = 0.005
)";
  auto r = runDem("info " + scene + " --json");
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  // The name is a"b: written "a\"b" (escaped), never "a"b" (which ends the string early).
  CHECK(r.output.find(R"({"scene": "a\"b", "particles": 1,)") == 0);
  CHECK(r.output.find(R"("a"b")") == std::string::npos);
  // One object on one line, and no bare NaN or infinity (JSON has neither).
  CHECK(r.output.back() == '\n');
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  CHECK(r.output.find(": inf") == std::string::npos);
  CHECK(r.output.find(": nan") == std::string::npos);
}

TEST_CASE("dem --help and subcommand help exit 0", "[cli]") {
  auto r = runDem("--help");
  CHECK(r.exitCode == 0);
  CHECK(r.output.find("run") != std::string::npos);
  CHECK(runDem("run --help").exitCode == 0);
  CHECK(runDem("bench pack --help").exitCode == 0);
}

TEST_CASE("dem loads the renderer only to draw: without the plugin, runs and benchmarks work", "[cli]") {
  // A copy of dem with no libdem_render.so beside it.
  std::string dir = dem::test::scratchDir("cli-no-plugin");
  std::filesystem::copy_file(DEM_EXE, dir + "/dem");
  std::filesystem::permissions(dir + "/dem", std::filesystem::perms::owner_exec, std::filesystem::perm_options::add);
  auto run = [&](const std::string& args) { return dem::test::runProgram(dir + "/dem", args); };
  std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_small.toml";
  auto bench = run("bench pack --n 500 --steps 20 --repeat 1 --settle 0.001 --json");
  INFO(bench.output);
  CHECK(bench.exitCode == 0);
  auto plain = run("run " + scene + " --until 0.01 --out " + dir + "/plain");
  INFO(plain.output);
  CHECK(plain.exitCode == 0);
  CHECK(std::filesystem::exists(dir + "/plain/checkpoint.bin"));
  // Drawing needs the plugin: a clear error naming it, and no half-made output folder.
  auto video = run("run " + scene + " --until 0.01 --out " + dir + "/video --video " + dir + "/video/v.mp4");
  INFO(video.output);
  CHECK(video.exitCode == 1);
  CHECK(video.output.find("cannot load the renderer") != std::string::npos);
  CHECK(video.output.find("libdem_render.so") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/video"));
}

TEST_CASE("dem compose refuses one video, a missing one and a bad --crf by name", "[cli][video]") {
  std::string dir = dem::test::scratchDir("cli-compose");
  auto one = runDem("compose " + dir + "/a.mp4 --out " + dir + "/ab.mp4");
  CHECK(one.exitCode == 1);
  CHECK(one.output.find("two videos or more") != std::string::npos);
  auto missing = runDem("compose " + dir + "/a.mp4 " + dir + "/b.mp4 --out " + dir + "/ab.mp4");
  CHECK(missing.exitCode == 1);
  CHECK(missing.output.find(dir + "/a.mp4") != std::string::npos);
  auto crf = runDem("compose " + dir + "/a.mp4 " + dir + "/b.mp4 --crf 99 --out " + dir + "/ab.mp4");
  CHECK(crf.exitCode == 1);
  CHECK(crf.output.find("--crf: 99") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/ab.mp4"));
}
