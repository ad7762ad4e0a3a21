// Domain decomposition under mpirun: the same state hash on 1, 2 and 3 processes (slabs that
// follow the bed, grains that migrate with their friction history, contacts across the
// slab boundaries), the same files (VTK as one piece per process), restarts on another process
// count, the bench cache on any process count, and the refusals of what a split world does not
// do yet. Skipped, with a message, where the build has no MPI.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "support/helpers.hpp"

using namespace dem::test;

namespace {

#ifdef DEM_MPIEXEC
/// `mpirun -np R dem ARGS`, as root too (CI runs as root), more processes than cores allowed.
/// The sanitizer build's leak check is off in these processes: OpenMPI keeps its runtime's
/// state to the end in components it loads and unloads itself, which LeakSanitizer reports
/// as leaks of unknown modules that no suppression can name (the one-process cases keep it).
RunResult mpiDem(int ranks, const std::string& args) {
  const char* asan = std::getenv("ASAN_OPTIONS");
  return runProgram(
      std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 "
                  "ASAN_OPTIONS='") +
          (asan ? std::string(asan) + ":" : std::string()) + "detect_leaks=0' " + DEM_MPIEXEC + " -np " +
          std::to_string(ranks) + " " + DEM_EXE,
      args);
}
#endif

std::string readWholeFileForTest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Checks that every file of `files` in folder a is non-empty and has the bytes of b's.
void sameFiles(const std::string& a, const std::string& b, std::initializer_list<const char*> files) {
  for (const char* file : files) {
    INFO(file);
    const std::string bytes = readWholeFileForTest(a + file);
    CHECK(!bytes.empty());
    CHECK(bytes == readWholeFileForTest(b + file));
  }
}

/// Process r's piece of the second snapshot (built up: GCC 12's -Wrestrict misfires on a
/// literal + std::string chain here).
std::string pieceName(int r) {
  std::string name = "snapshot_00001_";
  name += std::to_string(r);
  name += ".vtp";
  return name;
}

/// The text of each <DataArray Name="..."> of a .vtp file, by name, in file order.
std::vector<std::pair<std::string, std::string>> vtpArrays(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> arrays;
  const std::regex open("<DataArray[^>]*Name=\"([^\"]*)\"[^>]*>\n");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), open); it != std::sregex_iterator(); ++it) {
    const std::size_t from = static_cast<std::size_t>(it->position() + it->length());
    const std::size_t to = text.find("        </DataArray>", from);
    arrays.emplace_back((*it)[1], text.substr(from, to == std::string::npos ? std::string::npos : to - from));
  }
  return arrays;
}

std::string field(const std::string& json, const std::string& key) {
  std::smatch m;
  if (std::regex_search(json, m, std::regex("\"" + key + "\": *\"?([^,\"}]*)"))) return m[1];
  return "";
}

}  // namespace

TEST_CASE("mpi: the bench pack gives one process's state hash on 2 and 3 processes", "[mpi]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI (install libopenmpi-dev and openmpi-bin, configure with DEM_MPI=auto or on)");
#else
  for (const char* mu : {"0", "0.5"}) {
    // Settling from the loose lattice: grains fall, spread and spin across the slab bounds.
    const std::string args =
        std::string("bench pack --n 3000 --settle 0.02 --steps 40 --repeat 1 --json --friction ") + mu;
    RunResult one = runDem(args);
    REQUIRE(one.exitCode == 0);
    const std::string hash = field(one.output, "state_hash");
    REQUIRE(hash.size() == 16);
    for (int ranks : {2, 3}) {
      RunResult split = mpiDem(ranks, args);
      INFO(split.output);
      REQUIRE(split.exitCode == 0);
      CHECK(field(split.output, "ranks") == std::to_string(ranks));
      CHECK(field(split.output, "particles") == field(one.output, "particles"));
      CHECK(field(split.output, "state_hash") == hash);
      // A process keeps its share of the particle columns, not every grain it placed at the
      // start: per own grain, one process's bytes plus its ghosts (195 on rank 0 here, 13-20 %
      // of its grains), not R times them.
      const auto columnBytes = [](const std::string& json) {
        return std::stod(field(json.substr(json.find("\"bytes_by_part\"")), "particles"));
      };
      CHECK(columnBytes(split.output) < 1.4 * columnBytes(one.output));
    }
  }
#endif
}

TEST_CASE("mpi: the bench pack's cache serves any process count with the hash of a fresh settle", "[mpi]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  const std::string cache = scratchDir("mpi_cache");
  const std::string args = "bench pack --n 2000 --settle 0.005 --steps 10 --repeat 1 --json --friction 0.5";
  RunResult fresh = runDem(args);
  REQUIRE(fresh.exitCode == 0);
  const std::string hash = field(fresh.output, "state_hash");
  REQUIRE(hash.size() == 16);
  // Settled on 2 processes and written as one process's checkpoint; then read on 1 and on 3.
  RunResult settled = mpiDem(2, args + " --cache " + cache);
  INFO(settled.output);
  REQUIRE(settled.exitCode == 0);
  CHECK(std::filesystem::exists(cache + "/pack_n2000_mu0.5_t0.005.ckpt"));
  CHECK(field(settled.output, "state_hash") == hash);
  for (int ranks : {1, 3}) {
    RunResult cached = ranks == 1 ? runDem(args + " --cache " + cache) : mpiDem(ranks, args + " --cache " + cache);
    INFO(cached.output);
    REQUIRE(cached.exitCode == 0);
    CHECK(std::stod(field(cached.output, "settle_wall_s")) == 0.0);  // read, not settled
    CHECK(field(cached.output, "ranks") == std::to_string(ranks));
    CHECK(field(cached.output, "state_hash") == hash);
  }
#endif
}

TEST_CASE("mpi: slabs kept while balanced and chosen at every build give the same state", "[mpi]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  // The small dryer filling, releasing and discharging: the bed moves down past the slab bounds.
  const std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_small.toml";
  const std::string dir = scratchDir("mpi_rebalance");
  const std::string args = " --set output.measures=false --set output.vtk_every=0 --until 0.8 --out ";
  RunResult one = runDem("run " + scene + args + dir + "/one");
  REQUIRE(one.exitCode == 0);
  const std::string hash = field(readWholeFileForTest(dir + "/one/run.json"), "state_hash");
  REQUIRE(hash.size() == 16);
  // Chosen at every build, past 5 % over the mean (the default), and never again after the first.
  std::vector<std::pair<unsigned long, unsigned long>> chosen;  // (builds chosen, builds)
  for (const char* above : {"0", "0.05", "1e9"}) {
    INFO(above);
    const std::string out = dir + "/above" + above;
    RunResult split = mpiDem(2, "run " + scene + args + out + " --set simulation.rebalance_above=" + above);
    INFO(split.output);
    REQUIRE(split.exitCode == 0);
    CHECK(field(readWholeFileForTest(out + "/run.json"), "state_hash") == hash);
    std::smatch m;
    REQUIRE(std::regex_search(split.output, m,
                              std::regex("largest share ([0-9.]+) of the mean; slabs chosen at "
                                         "([0-9]+) of ([0-9]+) builds")));
    chosen.emplace_back(std::stoul(m[2]), std::stoul(m[3]));
    if (std::string(above) == "0.05") CHECK(std::stod(m[1]) <= 1.05 + 1e-9);
  }
  CHECK(chosen[0].first == chosen[0].second);  // 0: every build
  CHECK(chosen[1].first < chosen[1].second);   // some builds kept the bounds
  CHECK(chosen[1].first > 1);                  // and the discharge made it choose again
  CHECK(chosen[2].first == 1);                 // only the first split build
  CHECK(chosen[0].second == chosen[2].second);
#endif
}

TEST_CASE("mpi: a process that cannot write its VTK piece stops every process, and no part stays", "[mpi]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  // Rank 1's piece of the first snapshot cannot be put in place (a folder holds its name).
  const std::string out = scratchDir("mpi_vtk_fail");
  std::filesystem::create_directories(out + "/snapshot_00000_1.vtp/held");
  const std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_small.toml";
  RunResult r = mpiDem(2, "run " + scene + " --set output.measures=false --until 0.02 --out " + out);
  INFO(r.output);
  CHECK(r.exitCode != 0);
  CHECK(r.output.find("snapshot_00000_1.vtp: cannot rename into place") != std::string::npos);
  CHECK(r.output.find("snapshot_00000.pvtp: another process could not write its part") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out + "/snapshot_00000.pvtp"));
  CHECK_FALSE(std::filesystem::exists(out + "/snapshot_00000_0.vtp"));
  CHECK_FALSE(std::filesystem::exists(out + "/snapshot_00000_1.vtp.tmp"));
#endif
}

TEST_CASE("mpi: dem run on 2 and 3 processes writes one process's files, byte for byte", "[mpi]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  // The small dryer to 0.8 s: emitter batches placed while the grains are split, the release,
  // the outlet's exits, friction on the pipes and walls, rebuilds that move the slabs.
  const std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_small.toml";
  const std::string dir = scratchDir("mpi_run");
  const std::string args = " --set output.measures=false --set output.vtk_every=0.4 --until 0.8 --out ";
  RunResult one = runDem("run " + scene + args + dir + "/one");
  REQUIRE(one.exitCode == 0);
  for (int ranks : {2, 3}) {
    const std::string out = dir + "/split" + std::to_string(ranks);
    RunResult split = mpiDem(ranks, "run " + scene + args + out);
    INFO(split.output);
    REQUIRE(split.exitCode == 0);
    sameFiles(dir + "/one", out, {"/series.csv", "/checkpoint.bin"});
    // VTK: a parallel file naming one piece per process, whose arrays in rank order are one
    // process's snapshot (each process writes its own grains: no gather).
    CHECK_FALSE(std::filesystem::exists(out + "/snapshot_00001.vtp"));
    const std::string manifest = readWholeFileForTest(out + "/snapshot_00001.pvtp");
    CHECK(manifest.find("<PPolyData") != std::string::npos);
    std::vector<std::pair<std::string, std::string>> joined;
    for (int r = 0; r < ranks; ++r) {
      const std::string piece = pieceName(r);
      INFO(piece);
      CHECK(manifest.find("<Piece Source=\"" + piece + "\"/>") != std::string::npos);
      const auto arrays = vtpArrays(readWholeFileForTest(out + "/" + piece));
      REQUIRE(arrays.size() == 5);
      if (joined.empty()) joined.resize(arrays.size());
      for (std::size_t k = 0; k < arrays.size(); ++k) {
        joined[k].first = arrays[k].first;
        joined[k].second += arrays[k].second;
      }
    }
    CHECK(manifest.find(pieceName(ranks)) == std::string::npos);
    const auto whole = vtpArrays(readWholeFileForTest(dir + "/one/snapshot_00001.vtp"));
    REQUIRE(whole.size() == 5);
    CHECK(whole == joined);
    CHECK(field(readWholeFileForTest(out + "/run.json"), "ranks") == std::to_string(ranks));
  }
  // The 2-process checkpoint continues on one process as the uninterrupted run does.
  RunResult longer = runDem(
      "run " + scene + " --set output.measures=false --set output.vtk_every=0.4 --until 1.0 --out " + dir + "/long");
  RunResult resumed = runDem("run --restart " + dir + "/split2/checkpoint.bin --until 1.0 --out " + dir + "/resumed");
  REQUIRE(longer.exitCode == 0);
  REQUIRE(resumed.exitCode == 0);
  CHECK(field(readWholeFileForTest(dir + "/long/run.json"), "state_hash") ==
        field(readWholeFileForTest(dir + "/resumed/run.json"), "state_hash"));
  // And on 3 processes from the 2-process checkpoint, on 2 from one process's: the same end,
  // checkpoint and all.
  for (const auto& [ranks, from] : {std::pair{3, "split2"}, std::pair{2, "one"}}) {
    const std::string out = dir + "/resumed" + std::to_string(ranks);
    RunResult r = mpiDem(ranks, "run --restart " + dir + "/" + from + "/checkpoint.bin --until 1.0 --out " + out);
    INFO(r.output);
    REQUIRE(r.exitCode == 0);
    CHECK(readWholeFileForTest(out + "/checkpoint.bin") == readWholeFileForTest(dir + "/long/checkpoint.bin"));
  }
#endif
}

TEST_CASE("mpi: the energy account of a turning drum is one process's", "[mpi][energy]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  // series.csv byte for byte: the drum's shell work (an exact sum per process) and the springs
  // across the slab boundaries (half of a pair on each side) while batches arrive. (The
  // hopper's outlet removing grains is in the measures' case below.)
  const std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/demos/drum.toml";
  const std::string dir = scratchDir("mpi_energy");
  RunResult one = runDem("run " + scene + " --until 0.3 --out " + dir + "/one");
  REQUIRE(one.exitCode == 0);
  REQUIRE(readWholeFileForTest(dir + "/one/series.csv").find("wall_work_J") != std::string::npos);
  for (int ranks : {2, 3}) {
    const std::string out = dir + "/split" + std::to_string(ranks);
    RunResult split = mpiDem(ranks, "run " + scene + " --until 0.3 --out " + out);
    INFO("drum on " << ranks << " processes: " << split.output);
    REQUIRE(split.exitCode == 0);
    sameFiles(dir + "/one", out, {"/series.csv"});
  }
#endif
}

TEST_CASE("mpi: --realtime paces a split run to the clock with one process's results", "[mpi][pacer]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  // Newton's cradle (10 grains) runs several times faster than real time: paced, 0.3 s of it
  // takes at least 0.3 s; rank 0 keeps the clock, the other waits for its messages.
  const std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/demos/cradle.toml";
  const std::string dir = scratchDir("mpi_realtime");
  RunResult one = runDem("run " + scene + " --until 0.3 --out " + dir + "/one");
  REQUIRE(one.exitCode == 0);
  const auto t0 = std::chrono::steady_clock::now();
  RunResult paced = mpiDem(2, "run " + scene + " --until 0.3 --realtime --out " + dir + "/two");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(paced.output);
  REQUIRE(paced.exitCode == 0);
  CHECK(wall >= 0.3);  // a lower bound only: not a timed test
  CHECK(paced.output.find("waiting for the clock") != std::string::npos);
  sameFiles(dir + "/one", dir + "/two", {"/series.csv"});
#endif
}

TEST_CASE("mpi: a periodic slice split over processes writes one process's files", "[mpi][periodic]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  // The dryer's periodic slice (z wrapped over 4 diameters) with friction: the slabs cut the
  // height, so a seam's partners are own grains or ghosts, and their history crosses both.
  const std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_periodic.toml";
  const std::string dir = scratchDir("mpi_periodic");
  const std::string args =
      " --set output.measures=false --set grain.friction=0.3 --set walls.friction=0.3 "
      "--until 0.3 --out ";
  RunResult one = runDem("run " + scene + args + dir + "/one");
  REQUIRE(one.exitCode == 0);
  RunResult split = mpiDem(2, "run " + scene + args + dir + "/two");
  INFO(split.output);
  REQUIRE(split.exitCode == 0);
  sameFiles(dir + "/one", dir + "/two", {"/series.csv", "/checkpoint.bin"});
  CHECK(field(readWholeFileForTest(dir + "/two/run.json"), "ranks") == "2");
#endif
}

TEST_CASE("mpi: dem run refuses by name a periodic axis it would have to cut", "[mpi][periodic]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  const std::string dir = scratchDir("mpi_refuse");
  // Periodic along every axis: no free axis to cut, refused before the run starts.
  const std::string gas = std::string(DEM_SOURCE_DIR) + "/assets/scenes/demos/gas.toml";
  RunResult wrapped = mpiDem(2, "run " + gas + " --until 0.01 --out " + dir + "/gas");
  CHECK(wrapped.exitCode != 0);
  CHECK(wrapped.output.find("simulation.periodic_z: every axis is periodic (x, y, z)") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/gas"));
  // Free along z but widest along the periodic x and y: the axis with the most cells is cut,
  // and a periodic one is refused at the build.
  std::string text = readWholeFileForTest(gas);
  const std::size_t at = text.find("periodic_z");
  REQUIRE(at != std::string::npos);
  text.erase(at, text.find('\n', at) - at);
  const std::string slab = dir + "/gas_xy.toml";
  {
    std::ofstream f(slab);
    f << text;
  }
  RunResult cut = mpiDem(2, "run " + slab + " --until 0.01 --out " + dir + "/xy");
  CHECK(cut.exitCode != 0);
  CHECK(cut.output.find("simulation.periodic_y: the grains span the most cells along y, the axis a split run cuts") !=
        std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/xy"));
  // On one process the same scene runs.
  CHECK(runDem("run " + slab + " --until 0.01 --out " + dir + "/xy1").exitCode == 0);
#endif
}

TEST_CASE("mpi: the measures of a split run are one process's, byte for byte", "[mpi]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  // The hopper to 2 s: half its grains out through the orifice (the outlet removes them from
  // the processes that held them), the mixing probe sampling the world gathered to rank 0,
  // the discharge measures from the gathered exits and end state.
  const std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/demos/hopper.toml";
  const std::string dir = scratchDir("mpi_measures");
  const std::string args = " --until 2 --set output.vtk_every=1 --set output.surface_every=0.25 --out ";
  RunResult one = runDem("run " + scene + args + dir + "/one");
  REQUIRE(one.exitCode == 0);
  REQUIRE(one.output.find("measures: ") != std::string::npos);
  const std::string exits = readWholeFileForTest(dir + "/one/exits.csv");
  CHECK(std::count(exits.begin(), exits.end(), '\n') > 100);  // grains left (1050 of 2100 when written)
  RunResult split = mpiDem(2, "run " + scene + args + dir + "/two");
  INFO(split.output);
  REQUIRE(split.exitCode == 0);
  sameFiles(dir + "/one", dir + "/two",
            {"/series.csv", "/measures.json", "/exits.csv", "/residence.csv", "/mixing.csv", "/mixing_rows.csv",
             "/surface.csv"});
#endif
}

TEST_CASE("mpi: pictures of a split run are one process's, byte for byte", "[mpi][render]") {
#ifndef DEM_MPIEXEC
  WARN("skipped: this build has no MPI");
#else
  // Every frame and figure gathers the grains to rank 0, which draws the world one process
  // would hold: the PNG frames and the Fig. 3/4 figures are the same files. (The MP4's bytes
  // are not compared: x264 writes its thread count, which follows the cores a process has.)
  const std::string scene = std::string(DEM_SOURCE_DIR) + "/assets/scenes/dryer_small.toml";
  const std::string dir = scratchDir("mpi_pictures");
  const std::string args = " --set output.measures=false --until 0.5 --frame-interval 0.1 --size 320x240";
  auto pictures = [&](const std::string& name) {
    return " --frames " + dir + "/" + name + "/frames --figures " + dir + "/" + name + "/figures --video " + dir + "/" +
           name + "/run.mp4 --out " + dir + "/" + name;
  };
  RunResult one = runDem("run " + scene + args + pictures("one"));
  REQUIRE(one.exitCode == 0);
  RunResult split = mpiDem(2, "run " + scene + args + pictures("two"));
  INFO(split.output);
  REQUIRE(split.exitCode == 0);
  int files = 0;
  for (const char* sub : {"/frames/", "/figures/"})
    for (const auto& e : std::filesystem::directory_iterator(dir + "/one" + sub)) {
      const std::string name = e.path().filename().string();
      INFO(sub << name);
      CHECK(readWholeFileForTest(e.path().string()) == readWholeFileForTest(dir + "/two" + sub + name));
      ++files;
    }
  CHECK(files == 12);  // 6 frames (0 to 0.5 s), Fig. 3 and Fig. 4 at 0.2, 0.35 and 0.5 s
  CHECK(std::filesystem::file_size(dir + "/two/run.mp4") > 0);
#endif
}
