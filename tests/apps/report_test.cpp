// `dem run` with [output] measures = true and `dem report` on its folder, end to end.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <algorithm>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "support/helpers.hpp"

using dem::test::runDem;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// dryer_small.toml with the measures on and mixing sampled every 0.02 s, to 0.3 s.
std::string measuredScene(const std::string& dir) {
  std::string text = slurp(std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_small.toml");
  const std::string at = "[output]\n";
  text.replace(text.find(at), at.size(), at + "measures = true\nmixing_every = 0.02\n");
  const std::string path = dir + "/measured.toml";
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST_CASE("dem run writes the measure files, and dem report makes a page with the plots embedded", "[measures][cli]") {
  const std::string dir = dem::test::scratchDir("cli-report");
  auto r = runDem("run " + measuredScene(dir) + " --until 0.3 --out " + dir + "/run");
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  CHECK(r.output.find("measures: ") != std::string::npos);
  for (const char* f : {"exits.csv", "residence.csv", "mixing.csv", "mixing_rows.csv", "measures.json"})
    CHECK(std::filesystem::exists(dir + "/run/" + f));
  // One exits.csv row per discharged grain, the header first.
  const std::string exits = slurp(dir + "/run/exits.csv");
  CHECK(exits.rfind("id,tag,fill_time_s,exit_time_s,exit_x_m\n", 0) == 0);
  const std::string json = slurp(dir + "/run/measures.json");
  const auto rows = static_cast<std::size_t>(std::count(exits.begin(), exits.end(), '\n')) - 1;
  CHECK(rows > 10);
  CHECK(json.find(fmt::format("\"grains_exited\": {},", rows)) != std::string::npos);
  for (const char* key :
       {"\"blocked\": 0", "\"flow_rate_grains_per_s\"", "\"residence_mean_s\"", "\"fifo_index\"", "\"lacey_final\""})
    CHECK(json.find(key) != std::string::npos);

  auto rep = runDem("report " + dir + "/run");
  INFO(rep.output);
  REQUIRE(rep.exitCode == 0);
  const std::string html = slurp(dir + "/run/report.html");
  CHECK(html.find("data:image/png;base64,iVBOR") != std::string::npos);  // a PNG embedded
  CHECK(html.find("Lacey") != std::string::npos);
  const std::string md = slurp(dir + "/run/report.md");
  for (const char* png : {"report/discharge.png", "report/residence.png", "report/mixing.png"}) {
    CHECK(md.find(png) != std::string::npos);
    CHECK(std::filesystem::file_size(dir + "/run/" + png) > 1000);
  }
}

TEST_CASE("dem report refuses a folder that holds no run or sweep", "[measures][cli][input]") {
  const std::string dir = dem::test::scratchDir("cli-report-empty");
  auto r = runDem("report " + dir);
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("neither series.csv") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/report.html"));
  auto missing = runDem("report " + dir + "/nope");
  CHECK(missing.exitCode == 1);
  CHECK(missing.output.find("not a folder") != std::string::npos);
}

TEST_CASE("dem report draws a sweep's maps, with a field of words as well as of numbers", "[measures][cli]") {
  // A sweep.csv as dem sweep writes it (no runs needed: the report reads the table only).
  const std::string dir = dem::test::scratchDir("cli-report-sweep");
  std::ofstream(dir + "/sweep.csv") << "release.action,grain.friction,seed,status,blocked,flow_rate_grains_per_s,"
                                       "residence_mean_s,residence_spread_s,fifo_index,"
                                       "lacey_final,grains_placed,grains_exited,wall_s\n"
                                       "remove,0,0,ok,0,1700,1.0,0.1,0.97,,1200,1200,0.5\n"
                                       "remove,0,1,ok,1,1600,1.0,0.1,0.97,,1200,600,0.5\n"
                                       "move,0,0,ok,0,1400,1.2,0.1,0.96,,1200,1200,0.6\n"
                                       "remove,0.3,0,ok,1,1300,1.1,0.1,0.95,,1200,400,0.5\n"
                                       "move,0.3,0,failed: exit 1,,,,,,,,,0.1\n";
  auto r = runDem("report " + dir);
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  const std::string md = slurp(dir + "/report.md");
  // The per-setting table: blocked fraction over the seeds that ran (remove at friction 0: 1 of 2).
  CHECK(md.find("| remove | 0 | 2 | 2 | 0.50 |") != std::string::npos);
  CHECK(md.find("| move | 0.3 | 1 | 0 | - |") != std::string::npos);
  CHECK(std::filesystem::file_size(dir + "/report/blockage_0.png") > 1000);
  CHECK(std::filesystem::file_size(dir + "/report/flow_0.png") > 1000);
}
