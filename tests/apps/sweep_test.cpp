// `dem run --set`, `dem info --set` and `dem sweep` end to end, on a scene of a few dozen grains.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "support/helpers.hpp"

using dem::test::runDem;
namespace fs = std::filesystem;

namespace {

// 48 grains dropped into a box: a run to 0.05 s takes a fraction of a second.
const char* kBox = R"(name = "box"
[simulation]
until = 0.05
[grain]
friction = 0.0
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[wall]]
name = "left"
type = "plane"
point = [0, 0, 0]
normal = [1, 0, 0]
[[wall]]
name = "right"
type = "plane"
point = [0.06, 0, 0]
normal = [-1, 0, 0]
[[emitter]]
min = [0.005, 0.005, 0]
max = [0.055, 0.05, 0.04]
radius = 0.005
)";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> lines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string writeBox(const std::string& dir, const std::string& text = kBox) {
  const std::string path = dir + "/box.toml";
  std::ofstream(path) << text;
  return path;
}

std::size_t lineCount(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

const char* kGravity = "'simulation.gravity=[0,-9.81,0],[0,-5,0]'";

}  // namespace

TEST_CASE("dem run --set gives the run of the edited file, the checkpoint keeps the override", "[cli][set]") {
  const std::string dir = dem::test::scratchDir("set-run");
  const std::string scene = writeBox(dir);
  std::string edited = kBox;
  edited.replace(edited.find("friction = 0.0"), 14, "friction = 0.3");
  std::ofstream(dir + "/edited.toml") << edited;
  auto a = runDem("run " + scene + " --set grain.friction=0.3 --out " + dir + "/set");
  INFO(a.output);
  REQUIRE(a.exitCode == 0);
  auto b = runDem("run " + dir + "/edited.toml --out " + dir + "/edited");
  REQUIRE(b.exitCode == 0);
  const std::string series = slurp(dir + "/set/series.csv");
  CHECK(lineCount(series) > 3);
  CHECK(series == slurp(dir + "/edited/series.csv"));
  CHECK(slurp(dir + "/set/checkpoint.bin").find("friction = 0.3") != std::string::npos);
  // A restart continues the overridden scene; fields cannot change on a restart.
  auto c = runDem("run --restart " + dir + "/set/checkpoint.bin --until 0.06 --out " + dir + "/set");
  INFO(c.output);
  CHECK(c.exitCode == 0);
  auto d = runDem("run --restart " + dir + "/set/checkpoint.bin --set grain.friction=0.1 --out " + dir + "/set");
  CHECK(d.exitCode == 1);
  CHECK(d.output.find("--set grain.friction=0.1: fields cannot change on --restart") != std::string::npos);

  auto info = runDem("info " + scene + " --set simulation.dimension=2 --json");
  INFO(info.output);
  REQUIRE(info.exitCode == 0);
  CHECK(info.output.find("\"dimension\": 2") != std::string::npos);
}

TEST_CASE("dem run --set refusals: one line, nothing written", "[cli][set][input]") {
  const std::string dir = dem::test::scratchDir("set-bad");
  const std::string scene = writeBox(dir);
  struct Case {
    std::string set;
    std::string message;
    int code;
  };
  for (const Case& c :
       {Case{"wall.pipes.gap=0.05", "--set wall.pipes.gap=0.05: no [[wall]] named 'pipes' (walls: floor, left, right)",
             1},
        Case{"emitter.3.radius=0.004", "--set emitter.3.radius=0.004: the scene has 1 [[emitter]]", 1},
        Case{"grain.friction", "--set grain.friction: expected KEY=VALUE", 2},
        Case{"grain.friction=-1", "grain.friction: must be >= 0, got -1 (from --set grain.friction=-1)", 1}}) {
    auto r = runDem("run " + scene + " --set " + c.set + " --out " + dir + "/out");
    INFO(r.output);
    CHECK(r.exitCode == c.code);
    CHECK(r.output.find(c.message) != std::string::npos);
    CHECK(lineCount(r.output) == 1);
    CHECK_FALSE(fs::exists(dir + "/out"));
  }
}

TEST_CASE("dem sweep: 2 x 2 points on 2 jobs, resumed without rerunning finished points", "[cli][sweep]") {
  const std::string dir = dem::test::scratchDir("sweep-grid");
  const std::string scene = writeBox(dir);
  const std::string out = dir + "/sweep";
  const std::string cmd =
      "sweep " + scene + " --set grain.friction=0.1,0.3 --set " + kGravity + " --jobs 2 --out " + out;
  auto r = runDem(cmd);
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  CHECK(r.output.find(
            "4 points over grain.friction (2) x simulation.gravity (2); 0 done before, 4 to run, 2 at a time") !=
        std::string::npos);
  CHECK(r.output.find("] grain.friction=0.3 simulation.gravity=[0,-5,0]: ok, ") != std::string::npos);
  std::vector<std::string> rows = lines(out + "/sweep.csv");
  REQUIRE(rows.size() == 5);
  CHECK(rows[0] ==
        "grain.friction,simulation.gravity,status,blocked,flow_rate_grains_per_s,residence_mean_s,residence_spread_s,"
        "fifo_index,"
        "lacey_final,grains_placed,grains_exited,wall_s");
  std::vector<std::string> points(rows.begin() + 1, rows.end());
  std::sort(points.begin(), points.end());
  const std::vector<std::string> expected = {"0.1,\"[0,-5,0]\",ok", "0.1,\"[0,-9.81,0]\",ok", "0.3,\"[0,-5,0]\",ok",
                                             "0.3,\"[0,-9.81,0]\",ok"};
  for (std::size_t k = 0; k < 4; ++k) CHECK(points[k].rfind(expected[k], 0) == 0);
  // Point 3 is the last values of both axes; its run folder has the child's log and outputs.
  CHECK(slurp(out + "/runs/0003/log.txt").find("--set grain.friction=0.3 --set simulation.gravity=[0,-5,0]") !=
        std::string::npos);
  CHECK(fs::exists(out + "/runs/0003/checkpoint.bin"));
  CHECK(slurp(out + "/runs/0003/log.txt").find("--threads 1") != std::string::npos);
  CHECK(slurp(out + "/sweep.json").find("\"values\": [\"[0,-9.81,0]\", \"[0,-5,0]\"]") != std::string::npos);

  // The same command again: nothing to run, the table untouched.
  const std::string table = slurp(out + "/sweep.csv");
  auto again = runDem(cmd);
  INFO(again.output);
  CHECK(again.exitCode == 0);
  CHECK(again.output.find("4 done before, 0 to run") != std::string::npos);
  CHECK(slurp(out + "/sweep.csv") == table);

  // Without one row, only that point runs.
  std::string kept;
  for (const std::string& row : rows)
    if (row.rfind("0.1,\"[0,-5,0]\"", 0) != 0) kept += row + "\n";
  std::ofstream(out + "/sweep.csv", std::ios::trunc) << kept;
  auto one = runDem(cmd);
  INFO(one.output);
  CHECK(one.exitCode == 0);
  CHECK(one.output.find("3 done before, 1 to run") != std::string::npos);
  CHECK(one.output.find("[4/4] grain.friction=0.1 simulation.gravity=[0,-5,0]: ok") != std::string::npos);
  CHECK(lines(out + "/sweep.csv").size() == 5);

  // Another --set list is refused: the table's columns are another sweep's.
  auto other = runDem("sweep " + scene + " --set grain.friction=0.1,0.3 --out " + out);
  INFO(other.output);
  CHECK(other.exitCode == 1);
  CHECK(other.output.find("sweep.csv: its columns (grain.friction,simulation.gravity,status,") != std::string::npos);
  CHECK(lineCount(other.output) == 1);
}

TEST_CASE("dem sweep: a failed point gets its row and runs again next time", "[cli][sweep]") {
  const std::string dir = dem::test::scratchDir("sweep-failed");
  const std::string scene = writeBox(dir);
  const std::string out = dir + "/sweep";
  // dt = 0.01 s is above the stable limit: that run is refused when its world is built.
  const std::string cmd = "sweep " + scene + " --set simulation.dt=1e-5,0.01 --until 0.01 --out " + out;
  auto r = runDem(cmd);
  INFO(r.output);
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("simulation.dt=0.01: failed: exit 1") != std::string::npos);
  CHECK(r.output.find("1 of 2 points failed (first: " + out + "/runs/0001/log.txt)") != std::string::npos);
  CHECK(slurp(out + "/runs/0001/log.txt").find("stable limit") != std::string::npos);
  std::vector<std::string> rows = lines(out + "/sweep.csv");
  REQUIRE(rows.size() == 3);
  CHECK(rows[2].rfind("0.01,failed: exit 1,", 0) == 0);
  auto again = runDem(cmd);
  INFO(again.output);
  CHECK(again.output.find("1 done before, 1 to run") != std::string::npos);
  CHECK(lines(out + "/sweep.csv").size() == 3);  // the failed row replaced, not added to
}

TEST_CASE("dem sweep: bad input is refused in one line before anything is written", "[cli][sweep][input]") {
  const std::string dir = dem::test::scratchDir("sweep-bad");
  const std::string scene = writeBox(dir);
  const std::string out = dir + "/sweep";
  struct Case {
    std::string args;
    std::string message;
  };
  for (const Case& c :
       {Case{"--out " + out, "at least one --set KEY=V1,V2,... is required"},
        Case{"--set grain.friction= --out " + out, "--set grain.friction=: no values after '='"},
        Case{"--set grain.friction=0.1,,0.3 --out " + out, "value 2 of 3 is empty"},
        Case{"--set grain.friction=0.1 --jobs -1 --out " + out, "--jobs must be >= 0 (0: one per core), got -1"},
        Case{"--set grain.friction=0.1", "--out DIR is required"},
        Case{"--set grain.friction=0.1,-1 --out " + out,
             "point 1 (grain.friction=-1): " + scene +
                 ": grain.friction: must be >= 0, got -1 (from --set grain.friction=-1)"},
        Case{"--set wall.pipes.gap=0.1 --out " + out, "no [[wall]] named 'pipes'"},
        Case{"--set grain.friction=0.1 --emit-array pbs --out " + out, "--emit-array must be slurm, got 'pbs'"},
        Case{"--set grain.friction=0.1 --fidelity best --out " + out, "--fidelity must be"},
        Case{"--set grain.friction=0.1 --point 1 --out " + out, "--point 1: the sweep has 1 point (0..0)"}}) {
    auto r = runDem("sweep " + scene + " " + c.args);
    INFO(c.args);
    INFO(r.output);
    CHECK(r.exitCode != 0);
    CHECK(r.output.find(c.message) != std::string::npos);
    CHECK(lineCount(r.output) == 1);
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("dem sweep --seeds adds a seed axis (refused by name while scenes have no seed)", "[cli][sweep]") {
  const std::string dir = dem::test::scratchDir("sweep-seeds");
  const std::string scene = writeBox(dir);
  const std::string out = dir + "/sweep";
  const bool seeded = runDem("info " + scene + " --set simulation.seed=1").exitCode == 0;
  auto r = runDem("sweep " + scene + " --set grain.friction=0.1 --seeds 2 --out " + out);
  INFO(r.output);
  if (!seeded) {
    CHECK(r.exitCode == 1);
    CHECK(r.output.find("simulation.seed: unknown field (from --set simulation.seed=0)") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
    return;
  }
  REQUIRE(r.exitCode == 0);
  std::vector<std::string> rows = lines(out + "/sweep.csv");
  REQUIRE(rows.size() == 3);
  CHECK(rows[0].rfind("grain.friction,seed,status,", 0) == 0);
  CHECK(r.output.find("grain.friction=0.1 seed=1: ok") != std::string::npos);
}

TEST_CASE("dem sweep: SIGINT stops the children and keeps only finished rows", "[cli][sweep]") {
  const std::string dir = dem::test::scratchDir("sweep-sigint");
  const std::string scene = writeBox(dir);
  const std::string out = dir + "/sweep";
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // A run of 100 s simulated: still running when the signal comes.
    const std::string log = dir + "/sweep.log";
    std::freopen(log.c_str(), "w", stdout);
    dup2(fileno(stdout), STDERR_FILENO);
    execl(DEM_EXE, "dem", "sweep", scene.c_str(), "--set", "grain.friction=0.1,0.3", "--until", "100", "--out",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for the first child's log, then a moment for it to be stepping.
  for (int k = 0; k < 200 && !fs::exists(out + "/runs/0000/log.txt"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string output = slurp(dir + "/sweep.log");
  INFO(output);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 130);
  CHECK(output.find("sweep interrupted: 0 of 2 points finished, 1 stopped, 1 not started") != std::string::npos);
  CHECK(lines(out + "/sweep.csv").size() == 1);  // the header only
  CHECK_FALSE(fs::exists(out + "/runs/0001"));
  // No child is left: no process names the sweep's run folder.
  bool left = false;
  for (const fs::directory_entry& e : fs::directory_iterator("/proc")) {
    const std::string cmdline = slurp(e.path().string() + "/cmdline");
    if (cmdline.find(out + "/runs/") != std::string::npos) left = true;
  }
  CHECK_FALSE(left);
}

TEST_CASE("dem sweep --emit-array slurm: manifest and script, --point runs one, --collect gathers", "[cli][sweep]") {
  const std::string dir = dem::test::scratchDir("sweep-slurm");
  const std::string scene = writeBox(dir);
  const std::string out = dir + "/sweep";
  const std::string axes =
      " --set grain.friction=0.1,0.3 --set " + std::string(kGravity) + " --until 0.02 --out " + out;
  auto e = runDem("sweep " + scene + axes + " --emit-array slurm");
  INFO(e.output);
  REQUIRE(e.exitCode == 0);
  CHECK(lines(out + "/manifest.tsv") == std::vector<std::string>{"index\tgrain.friction\tsimulation.gravity",
                                                                 "0\t0.1\t[0,-9.81,0]", "1\t0.1\t[0,-5,0]",
                                                                 "2\t0.3\t[0,-9.81,0]", "3\t0.3\t[0,-5,0]"});
  const std::string script = slurp(out + "/sweep.sbatch");
  CHECK(script.find("#SBATCH --array=0-3\n") != std::string::npos);
  CHECK(script.find(" '--set' 'simulation.gravity=[0,-9.81,0],[0,-5,0]' ") != std::string::npos);
  CHECK(script.find("--point \"$SLURM_ARRAY_TASK_ID\"\n") != std::string::npos);
  CHECK_FALSE(fs::exists(out + "/sweep.csv"));

  auto p = runDem("sweep " + scene + axes + " --point 1");
  INFO(p.output);
  REQUIRE(p.exitCode == 0);
  const std::vector<std::string> row = lines(out + "/rows/1.csv");
  REQUIRE(row.size() == 2);
  CHECK(row[1].rfind("0.1,\"[0,-5,0]\",ok,", 0) == 0);
  CHECK(runDem("sweep " + scene + axes + " --point 1").output.find("already done") != std::string::npos);
  // The script itself, as Slurm would start task 3.
  auto task = dem::test::runProgram("SLURM_ARRAY_TASK_ID=3 bash", out + "/sweep.sbatch");
  INFO(task.output);
  REQUIRE(task.exitCode == 0);
  CHECK(fs::exists(out + "/rows/3.csv"));

  auto c = runDem("sweep --collect " + out);
  INFO(c.output);
  REQUIRE(c.exitCode == 0);
  CHECK(c.output.find("collected 2 rows (2 ok, 0 failed) of 4 points") != std::string::npos);
  CHECK(c.output.find("no row yet for 2 points: 0, 2") != std::string::npos);
  const std::vector<std::string> table = lines(out + "/sweep.csv");
  REQUIRE(table.size() == 3);
  CHECK(table[0].rfind("grain.friction,simulation.gravity,status,", 0) == 0);
  CHECK(table[1].rfind("0.1,\"[0,-5,0]\",ok,", 0) == 0);
  CHECK(table[2].rfind("0.3,\"[0,-5,0]\",ok,", 0) == 0);
}
