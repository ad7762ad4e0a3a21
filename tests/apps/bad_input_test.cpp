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
  refused(dir, "tag.toml", replaced(kGood, "radius = 0.005", "radius = 0.005\nfirst_tag = 32767\nbatches = 2"),
          "emitter[0].first_tag");
  refused(dir, "ptag.toml",
          std::string(kGood) + "[[particle]]\nposition = [0.1, 0.1, 0.1]\nradius = 0.005\ntag = 40000\n",
          "particle[0].tag");
  refused(dir, "fractions.toml", replaced(kGood, "radius = 0.005", "radii = [0.004, 0.005]\nfractions = [0.5, 0.6]"),
          "emitter[0].fractions: sum to 1.1, not 1");
  refused(dir, "sizes.toml", replaced(kGood, "radius = 0.005", "radius_min = 0.005\nradius_max = 0.004"),
          "emitter[0].radius_max: must be >= radius_min = 0.005, got 0.004");
  refused(dir, "seed.toml", replaced(kGood, "until = 0.001", "until = 0.001\nseed = -3"),
          "simulation.seed: must be >= 0, got -3");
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
      {"--palette nope", "--palette"}, {"--color nope", "--color"}, {"--view sideways", "--view"},
      {"--preset warp", "--preset"},   {"--crf 99", "--crf"},       {"--fps 0", "--fps"},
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
  for (const char* key : {"\"particles\": 4500", "\"effects\": [", "\"dt\": 5e-06", "\"dt_stable\"", "\"contact_time\"",
                          "\"grain_body\": \"sphere\"", "\"thickness\": null", "\"grain_mass_min\": 0.000523599"})
    CHECK(r.output.find(key) != std::string::npos);
  // 2D: disks 1 m thick, rho pi r^2 t = 0.0785 kg.
  r = runDem("info " + std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_2d.toml --json");
  INFO(r.output);
  for (const char* key : {"\"grain_body\": \"disk\"", "\"thickness\": 1,", "\"grain_mass_min\": 0.0785398"})
    CHECK(r.output.find(key) != std::string::npos);
  CHECK(r.output.find("\"periodic\": {}") != std::string::npos);
  // The periodic slice names its axis and interval, in both forms.
  r = runDem("info " + std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_periodic.toml --json");
  INFO(r.output);
  CHECK(r.output.find("\"periodic\": {\"z\": [0, 0.04]}") != std::string::npos);
  r = runDem("info " + std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_periodic.toml");
  CHECK(r.output.find("periodic     z over [0, 0.04] m") != std::string::npos);
}

TEST_CASE("bad input: --dt and --until take positive numbers only, -1 included", "[input][stability]") {
  // -1 was the options' internal "not given" value, so `--dt -1` ran at the scene's own dt.
  std::string dir = dem::test::scratchDir("bad-input-sentinels");
  refused(dir, "dtm1.toml", kGood, "--dt must be a positive number", "--dt -1");
  refused(dir, "untilm1.toml", kGood, "--until must be a positive number", "--until -1");
  refused(dir, "until0.toml", kGood, "--until must be a positive number", "--until 0");
  refused(dir, "dtnan.toml", kGood, "--dt must be a positive number", "--dt nan");
}

TEST_CASE("bad input: values that overflow or overdamp are refused by field with the number", "[input][stability]") {
  std::string dir = dem::test::scratchDir("bad-input-overflow");
  // Density 1e300: 1/m underflows fp32 and the kinetic energy was written as NaN with exit 0.
  refused(dir, "dens.toml", std::string(kGood) + "[grain]\ndensity = 1e300\n", "grain.density = 1e+300");
  refused(dir, "dens_lo.toml", std::string(kGood) + "[grain]\ndensity = 1e-300\n", "fp32 range");
  // Overdamped dashpots: zeta = mu_n / 2 sqrt(m_eff / k) = 109 here; dem info printed "contact time -nan".
  const std::string damped = std::string(kGood) + "[grain]\ndamping = 1e7\n";
  refused(dir, "damp.toml", damped, "grain.damping = 10000000 1/s overdamps the normal contact");
  refused(dir, "tdamp.toml", std::string(kGood) + "[grain]\nfriction = 0.5\ntangential_damping = 1e6\n",
          "grain.tangential_damping = 1000000 1/s overdamps the tangential contact");
  refused(dir, "wdamp.toml",
          std::string(kGood) +
              "[[wall]]\ntype = \"plane\"\nname = \"floor\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\ndamping = 1e7\n",
          "wall 'floor' damping");
  auto info = runDem("info " + writeScene(dir, "damp_info.toml", damped));
  INFO(info.output);
  CHECK(info.exitCode == 1);
  CHECK(info.output.find("nan") == std::string::npos);
  // Just below the bound (zeta = 0.98) runs.
  auto r = runDem("run " + writeScene(dir, "damp_ok.toml", std::string(kGood) + "[grain]\ndamping = 9e4\n") +
                  " --out " + dir + "/ok");
  INFO(r.output);
  CHECK(r.exitCode == 0);
}

TEST_CASE("bad input: scenes that would hang are refused up front with the count or the bound", "[input][stability]") {
  std::string dir = dem::test::scratchDir("bad-input-hangs");
  const std::string farAway = "[simulation]\nuntil = 0.001\n[[particle]]\nposition = [1e300, 0, 0]\nradius = 0.005\n";
  refused(dir, "far.toml", farAway, "particle[0].position = (1e+300, 0, 0) m is beyond 1e+06 m");
  auto info = runDem("info " + writeScene(dir, "far_info.toml", farAway));
  CHECK(info.exitCode == 1);
  CHECK(info.output.find("particle[0].position") != std::string::npos);
  refused(dir, "region.toml", replaced(kGood, "max = [0.05, 0.05, 0.05]", "max = [2e6, 0.05, 0.05]"),
          "emitter[0].region");
  // 100 m cube of 1 mm grains: 8.6e14 sites.
  refused(dir, "sites.toml",
          replaced(replaced(kGood, "max = [0.05, 0.05, 0.05]", "max = [100, 100, 100]"), "radius = 0.005",
                   "radius = 0.0005"),
          "8.64e+14 grains in all");
  refused(dir, "until.toml", replaced(kGood, "until = 0.001", "until = 1e300"), "simulation.until = 1e+300 s");
  // kn = 1e30 N/m: the derived dt is 2e-18 s, 5e14 steps for a millisecond.
  refused(dir, "kn.toml", std::string(kGood) + "[grain]\nkn = 1e30\n", "steps, more than 1e+12");
  refused(dir, "cli_until.toml", kGood, "simulation.until = 1e+300 s", "--until 1e300");
}

TEST_CASE("bad input: a grain placed inside a wall is named, not blamed on dt", "[input][stability]") {
  std::string dir = dem::test::scratchDir("bad-input-inside");
  const std::string box =
      "[simulation]\nuntil = 0.001\n[[wall]]\ntype = \"box\"\nname = \"block\"\nmin = [-0.1, -0.1, -0.1]\nmax = [0.1, "
      "0, 0.1]\n";
  refused(dir, "box.toml",
          box +
              "[[particle]]\nposition = [0.05, 0.005, 0]\nradius = 0.005\n[[particle]]\nposition = [0, -0.02, "
              "0]\nradius = 0.005\n",
          "particle[1] at (0, -0.02, 0) m has its centre inside wall 'block'");
  refused(dir, "plane.toml",
          "[[wall]]\ntype = \"plane\"\nname = \"floor\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n[[particle]]\nposition "
          "= [0, -3, 0]\nradius = 0.005\n",
          "inside wall 'floor'");
  refused(dir, "pipe.toml",
          "[[wall]]\ntype = \"cylinder\"\nname = \"pipe\"\na = [0, 0, -1]\nb = [0, 0, 1]\nradius = "
          "0.02\n[[particle]]\nposition = [0, 0, 0]\nradius = 0.005\n",
          "inside wall 'pipe'");
  // A deep overlap with the centre outside is an insertion the contact resolves: it runs.
  auto r =
      runDem("run " + writeScene(dir, "deep.toml", box + "[[particle]]\nposition = [0, 0.002, 0]\nradius = 0.005\n") +
             " --out " + dir + "/deep");
  INFO(r.output);
  CHECK(r.exitCode == 0);
}

TEST_CASE("bad input: a state that goes non-finite stops the run naming the grain", "[input][stability]") {
  // 1e30 m/s jumps over two skins in the first step: exit 1, the grain's id, position and
  // velocity, and the step; never a series with NaN and exit 0.
  std::string dir = dem::test::scratchDir("bad-input-nonfinite");
  std::string scene = writeScene(
      dir, "fast.toml",
      std::string(kGood) + "[[particle]]\nposition = [0.2, 0.2, 0.2]\nvelocity = [1e30, 0, 0]\nradius = 0.005\n");
  auto r = runDem("run " + scene + " --out " + dir + "/o");
  INFO(r.output);
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("non-finite") != std::string::npos);
  CHECK(r.output.find("grain id 0 ") != std::string::npos);  // [[particle]] grains come first
  CHECK(r.output.find("velocity (1e+30, ") != std::string::npos);
  CHECK(r.output.find("its step of 6.85e+24 m is more than twice the skin") != std::string::npos);
  CHECK(r.output.find("(step 1)") != std::string::npos);
}

TEST_CASE("time-step limits: only families that can occur, and warnings past the damped limit and the guideline",
          "[input][stability]") {
  std::string dir = dem::test::scratchDir("bad-input-limits");
  // A lone grain and no walls: no contact can occur, so dt = 1e-4 s (above the grain pair's
  // 4.4e-5 s) runs, and falls as it should: v = g t.
  auto lone =
      runDem("run " +
             writeScene(dir, "lone.toml",
                        "[simulation]\nuntil = 0.01\ndt = 1e-4\n[[particle]]\nposition = [0, 0, 0]\nradius = 0.005\n") +
             " --out " + dir + "/lone");
  INFO(lone.output);
  CHECK(lone.exitCode == 0);
  // With a floor the wall family limits it (2 sqrt(m / 3e6) = 2.64e-5 s).
  refused(dir, "lone_floor.toml",
          "[simulation]\nuntil = 0.01\ndt = 1e-4\n[[wall]]\ntype = \"plane\"\nname = \"floor\"\npoint = [0, -1, "
          "0]\nnormal = [0, 1, 0]\n"
          "[[particle]]\nposition = [0, 0, 0]\nradius = 0.005\n",
          "stable limit 2.642e-05 s of wall 'floor'");
  // A bed in a box at 6e-6 s: under the limit, over the packed-bed guideline 0.17 sqrt(m/k) =
  // 5.2e-6 s (grain pairs), and with restitution 0.1 (zeta 0.59) over the damped limit too
  // (the grain pair's 4.36e-5 s * (sqrt(1 + zeta^2) - zeta) = 2.5e-5 s) at dt = 3e-5 s.
  const std::string bed =
      "[simulation]\nuntil = 0.0005\ndt = 6e-6\n[walls]\nkn = 5.5e5\n[grain]\nrestitution = 0.1\n"
      "[[wall]]\ntype = \"plane\"\nname = \"floor\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n"
      "[[emitter]]\nmin = [0, 0, 0]\nmax = [0.05, 0.05, 0.05]\nradius = 0.005\nlattice = \"fcc\"\nspacing = 1.0\n";
  auto r = runDem("run " + writeScene(dir, "bed.toml", bed) + " --out " + dir + "/bed");
  INFO(r.output);
  CHECK(r.exitCode == 0);
  CHECK(r.output.find("warning: simulation.dt = 6e-06 s exceeds the packed-bed guideline 5.245e-06 s of grain pairs") !=
        std::string::npos);
  CHECK(r.output.find("damping") == std::string::npos);
  auto info = runDem("info " + writeScene(dir, "bed_damped.toml", replaced(bed, "dt = 6e-6", "dt = 3e-5")));
  INFO(info.output);
  CHECK(info.exitCode == 0);
  CHECK(info.output.find("packed-bed guideline 5.245e-06 s") != std::string::npos);
  CHECK(info.output.find("exceeds the limit 2.489e-05 s that damping (ratio 0.591)") != std::string::npos);
  // At the guideline nothing is said.
  auto calm = runDem("run " + writeScene(dir, "calm.toml", replaced(bed, "dt = 6e-6", "dt = 5e-6")) + " --out " + dir +
                     "/calm");
  CHECK(calm.exitCode == 0);
  CHECK(calm.output.find("warning") == std::string::npos);
}

TEST_CASE("a grain far from the rest is warned about with the position quantum", "[input][stability]") {
  std::string dir = dem::test::scratchDir("bad-input-far-grain");
  auto r = runDem(
      "run " +
      writeScene(dir, "far.toml", std::string(kGood) + "[[particle]]\nposition = [1000, 0, 0]\nradius = 0.005\n") +
      " --out " + dir + "/o");
  INFO(r.output);
  CHECK(r.exitCode == 0);
  CHECK(r.output.find("warning: the grains span 1e+03 m: the position quantum 9.54e-07 m") != std::string::npos);
}
