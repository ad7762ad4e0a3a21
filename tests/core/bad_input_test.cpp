// Bad input is refused with the field and value named, exit code 1 (2 for usage), nothing written.
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "support/helpers.hpp"

using dem::test::runDem;

namespace {

std::string writeScene(const std::string& dir, const std::string& name, const std::string& text) {
  std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kGood = R"(
[simulation]
until = 0.001
[[emitter]]
min = [0, 0, 0]
max = [0.05, 0.05, 0.05]
radius = 0.005
)";

// Runs `dem run SCENE --out DIR` and checks the error names `field` and that DIR stays absent.
void refused(const std::string& dir, const std::string& name, const std::string& text, const std::string& field,
             const std::string& extra = "") {
  std::string scene = writeScene(dir, name, text);
  std::string out = dir + "/out_" + name;
  auto r = runDem("run " + scene + " --out " + out + " " + extra);
  INFO(r.output);
  CHECK(r.exitCode == 1);
  CHECK(r.output.find(field) != std::string::npos);
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);  // one line
  CHECK_FALSE(std::filesystem::exists(out));
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  auto k = s.find(from);
  REQUIRE(k != std::string::npos);
  return s.replace(k, from.size(), to);
}

}  // namespace

TEST_CASE("bad input: files", "[input]") {
  std::string dir = dem::test::scratchDir("bad-input-files");
  auto r = runDem("run " + dir + "/no_such.toml --out " + dir + "/o");
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("no_such.toml") != std::string::npos);
  refused(dir, "malformed.toml", "[simulation\nuntil = 1", "malformed");
  refused(dir, "unknown.toml", std::string(kGood) + "[grain]\nstifness = 3\n", "grain.stifness: unknown field");
}

TEST_CASE("bad input: values name their field", "[input]") {
  std::string dir = dem::test::scratchDir("bad-input-values");
  refused(dir, "radius.toml", replaced(kGood, "radius = 0.005", "radius = -0.005"), "emitter[0].radius");
  refused(dir, "density.toml", std::string(kGood) + "[grain]\ndensity = nan\n", "grain.density");
  refused(dir, "kn.toml", std::string(kGood) + "[grain]\nkn = -5.5e5\n", "grain.kn");
  refused(dir, "wallkn.toml", std::string(kGood) + "[walls]\nkn = 0\n", "walls.kn");
  refused(dir, "dtneg.toml", replaced(kGood, "until = 0.001", "until = 0.001\ndt = -1e-6"), "simulation.dt");
  refused(dir, "type.toml", std::string(kGood) + "[[wall]]\ntype = \"sphere\"\n", "wall[0].type");
  // Tags are 16-bit in the state: out of range is refused by field, not wrapped.
  refused(dir, "tag.toml", replaced(kGood, "radius = 0.005", "radius = 0.005\nfirst_tag = 32767\nbatches = 2"), "emitter[0].first_tag");
  refused(dir, "ptag.toml", std::string(kGood) + "[[particle]]\nposition = [0.1, 0.1, 0.1]\nradius = 0.005\ntag = 40000\n",
          "particle[0].tag");
}

TEST_CASE("bad input: a time step at or above the stable limit names both numbers", "[input]") {
  std::string dir = dem::test::scratchDir("bad-input-dt");
  std::string scene = writeScene(dir, "fast.toml", replaced(kGood, "until = 0.001", "until = 0.001\ndt = 1e-4"));
  auto r = runDem("run " + scene + " --out " + dir + "/o");
  INFO(r.output);
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("simulation.dt = 0.0001") != std::string::npos);
  CHECK(r.output.find("stable limit 4.363e-05") != std::string::npos);  // grain pair: 2 sqrt(m/2 / k)
  refused(dir, "cli_dt.toml", kGood, "--dt", "--dt 0");
  refused(dir, "cli_dt2.toml", kGood, "stable limit", "--dt 4.4e-5");
}

TEST_CASE("bad input: output folder and usage", "[input]") {
  std::string dir = dem::test::scratchDir("bad-input-out");
  std::string scene = writeScene(dir, "good.toml", kGood);
  auto r = runDem("run " + scene + " --out " + dir + "/missing/parent/out");
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("--out") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/missing"));
  std::ofstream(dir + "/file") << "x";
  r = runDem("run " + scene + " --out " + dir + "/file");
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("not a folder") != std::string::npos);
  r = runDem("run " + scene + " --no-such-flag");
  CHECK(r.exitCode == 2);
  r = runDem("frobnicate");
  CHECK(r.exitCode == 2);
  // And the good scene runs and writes its outputs.
  r = runDem("run " + scene + " --out " + dir + "/ok");
  INFO(r.output);
  CHECK(r.exitCode == 0);
  CHECK(std::filesystem::exists(dir + "/ok/series.csv"));
  CHECK(std::filesystem::exists(dir + "/ok/checkpoint.bin"));
  CHECK(std::filesystem::exists(dir + "/ok/snapshot_00000.vtp"));
  // Pictures may go into the output folder the run is about to create (trailing slash too).
  r = runDem("run " + scene + " --out " + dir + "/fresh --frames " + dir + "/fresh/frames/ --size 64x48 --every 100");
  INFO(r.output);
  CHECK(r.exitCode == 0);
  CHECK(std::filesystem::is_directory(dir + "/fresh/frames"));
}

TEST_CASE("bad input: picture options are refused before anything is written", "[input]") {
  // With or without a picture output asked for: a bad value names its option, and the run's
  // output folder is not created.
  std::string dir = dem::test::scratchDir("bad-input-pictures");
  const std::pair<const char*, const char*> bad[] = {
      {"--palette nope", "--palette"},
      {"--color nope", "--color"},
      {"--view sideways", "--view"},
      {"--preset warp", "--preset"},
      {"--crf 99", "--crf"},
      {"--fps 0", "--fps"},
      {"--size 101x3", "--size"},
  };
  int k = 0;
  for (const auto& [option, field] : bad) {
    for (bool video : {false, true}) {
      std::string name = "p";
      name += std::to_string(k++);
      name += ".toml";
      std::string extra = option;
      if (video) extra += " --video " + dir + "/v.mp4";
      refused(dir, name, kGood, field, extra);
    }
  }
  refused(dir, "frames.toml", kGood, "--frames", "--frames " + dir + "/missing/frames");
  // Refused only once the output folder exists (the figures folder is a file): the folder the
  // run created is removed again.
  std::ofstream(dir + "/a_file") << "x";
  refused(dir, "figfile.toml", kGood, "--figures", "--figures " + dir + "/a_file");
  refused(dir, "figures.toml", kGood, "--figures", "--figures " + dir + "/missing/figures");
  CHECK_FALSE(std::filesystem::exists(dir + "/v.mp4"));
}

TEST_CASE("dem info --json has the documented keys", "[input]") {
  auto r = runDem("info " + std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer.toml --json");
  INFO(r.output);
  CHECK(r.exitCode == 0);
  for (const char* key : {"\"particles\": 4500", "\"effects\": [", "\"dt\": 5e-06", "\"dt_stable\"", "\"contact_time\""})
    CHECK(r.output.find(key) != std::string::npos);
}
