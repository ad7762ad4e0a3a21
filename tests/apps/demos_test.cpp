// The teaching demos and their benchmark through the dem program: every demo scene loads with no
// warning, a run writes run.json with its real-time figures, and dem bench demos runs the chosen
// demos, prints one JSON object with the documented keys and refuses bad names by option.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include <catch2/catch.hpp>

#include "core/scenes/scene_file.hpp"
#include "core/scenes/sweep.hpp"
#include "core/world.hpp"
#include "support/helpers.hpp"

using dem::test::runDem;
namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST_CASE("demos: every demo scene loads, places grains and warns of nothing", "[demos][scene]") {
  int scenes = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(std::string(DEM_SOURCE_DIR) + "/assets/scenes/demos")) {
    if (e.path().extension() != ".toml") continue;
    ++scenes;
    INFO(e.path().string());
    const dem::SceneSpec s = dem::loadScene(e.path().string());
    dem::World w(s);
    CHECK(w.plannedParticles() > 0);
    // A teaching demo must not open with a warning (a dt past the packed-bed guideline, ...).
    for (const std::string& warning : w.warnings()) FAIL_CHECK(warning);
  }
  CHECK(scenes >= 6);
}

TEST_CASE("demos: dem run writes run.json with its time, steps and real-time factor", "[demos][cli]") {
  const std::string dir = dem::test::scratchDir("demos-run-json");
  auto r = runDem("run " + std::string(DEM_SOURCE_DIR) + "/assets/scenes/demos/cradle.toml --until 0.05 --out " + dir);
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  const std::string path = dir + "/run.json";
  const auto j = dem::flatJsonNumbers(slurp(path), path);
  CHECK(std::stod(j.at("simulated_s")) == Approx(0.05).margin(1e-4));
  CHECK(std::stod(j.at("grains")) == 10);
  const double steps = std::stod(j.at("steps")), dt = std::stod(j.at("dt_s"));
  CHECK(steps * dt == Approx(0.05).epsilon(0.01));
  CHECK(std::stod(j.at("realtime_factor")) > 0.0);
  CHECK(std::stod(j.at("wall_s")) >= std::stod(j.at("sim_s")));
  CHECK(std::stod(j.at("draw_s")) == 0.0);  // no pictures asked for
}

TEST_CASE("demos: dem bench demos runs the chosen demos with video and prints their figures", "[demos][cli][bench]") {
  const std::string dir = dem::test::scratchDir("demos-bench");
  const std::string scenes = std::string(DEM_SOURCE_DIR) + "/assets/scenes/demos";
  auto r = runDem("bench demos --scenes " + scenes +
                  " --only cradle,galton --until 0.1 --size 160x120 --fps 20 --json --out " + dir);
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  for (const char* key :
       {"\"size\": \"160x120\"", "\"fps\": 20", "\"name\": \"cradle\"", "\"name\": \"galton\"", "\"grains\": 10",
        "\"realtime_factor\": ", "\"sim_share\": ", "\"draw_share\": ", "\"encode_share\": "})
    CHECK(r.output.find(key) != std::string::npos);
  // Each ran to --until and wrote its video: a frame every 1/fps of simulated time, 2 + 1.
  for (const char* name : {"cradle", "galton"}) {
    const std::string path = dir + "/" + name + "/run.json";
    const auto j = dem::flatJsonNumbers(slurp(path), path);
    CHECK(std::stod(j.at("simulated_s")) == Approx(0.1).margin(1e-3));
    CHECK(std::stod(j.at("draw_s")) > 0.0);
    CHECK(fs::file_size(dir + "/" + name + ".mp4") > 0);
  }
}

TEST_CASE("demos: dem bench demos refuses an unknown demo and a missing folder, by option", "[demos][cli][bench]") {
  const std::string dir = dem::test::scratchDir("demos-bench-bad");
  auto a = runDem("bench demos --scenes " + std::string(DEM_SOURCE_DIR) +
                  "/assets/scenes/demos --only nosuch --no-video --out " + dir);
  CHECK(a.exitCode == 1);
  CHECK(a.output.find("--only nosuch: no such demo (demos: ") != std::string::npos);
  CHECK(a.output.find("galton") != std::string::npos);
  auto b = runDem("bench demos --scenes " + dir + "/none --no-video --out " + dir);
  CHECK(b.exitCode == 1);
  CHECK(b.output.find("--scenes") != std::string::npos);
}
