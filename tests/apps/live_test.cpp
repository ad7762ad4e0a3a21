// `dem run`'s live output: the pacer of --realtime (with a fake clock), --video - to a pipe,
// the containers --video picks, --size auto, and SIGINT/SIGTERM ending a run cleanly.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "apps/pacer.hpp"
#include "render/options.hpp"
#include "render/png_io.hpp"
#include "render/video_writer.hpp"
#include "support/helpers.hpp"

using dem::test::runDem;
namespace fs = std::filesystem;

namespace {

// 48 grains dropped into a box 0.06 m wide and 0.05 m tall (bounds: the walls' points and the
// emitter): --size auto gives 720 px of height and 0.06 / 0.05 * 720 = 864 px of width.
const char* kBox = R"(name = "box"
[simulation]
until = 0.02
[grain]
friction = 0.0
[output]
vtk_every = 0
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

std::string writeScene(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs `dem ARGS` with stdout to `stdoutPath` and stderr to `stderrPath`; the exit code.
int runSplit(const std::string& args, const std::string& stdoutPath, const std::string& stderrPath) {
  const std::string cmd = std::string(DEM_EXE) + " " + args + " > '" + stdoutPath + "' 2> '" + stderrPath + "'";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Starts `dem run SCENE ARGS...` as a child with stdout and stderr to `log`.
pid_t startRun(const std::string& log, const std::string& scene, const std::string& out, const std::string& video) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen(log.c_str(), "w", stdout);
    dup2(fileno(stdout), STDERR_FILENO);
    execl(DEM_EXE, "dem", "run", scene.c_str(), "--until", "100", "--out", out.c_str(), "--video", video.c_str(),
          "--size", "64x48", "--frame-interval", "0.001", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Waits up to `seconds` for `pid`; kills it (SIGKILL) past that, so a test never hangs. The
// wait status, or -1 when it had to be killed.
int waitAtMost(pid_t pid, double seconds) {
  int status = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

// Waits up to 30 s for `path` to exist.
bool waitForFile(const std::string& path) {
  for (int k = 0; k < 600; ++k) {
    if (fs::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// "interrupted at t = 0.1234 s": the time, or -1.
double interruptedAt(const std::string& log) {
  const std::string key = "interrupted at t = ";
  const auto at = log.find(key);
  return at == std::string::npos ? -1.0 : std::atof(log.c_str() + at + key.size());
}

}  // namespace

TEST_CASE("the real-time pacer sleeps by how far simulated time is ahead, at its checks only", "[pacer]") {
  // Dyadic times (checks every 1/64 s from 0.5 s), so the marks are exact.
  double now = 100.0;  // s, the fake clock
  dem::app::RealTimePacer pacer(0.5, 0.015625, [&] { return now; });
  // Between checks: 0, whatever the clock says.
  CHECK(pacer.sleepFor(0.5078125) == 0.0);
  // At the first mark (1/64 s simulated) with 5 ms of wall time gone: the 10.625 ms ahead.
  now += 0.005;
  CHECK(pacer.sleepFor(0.515625) == Approx(0.010625).margin(1e-12));
  now += 0.010625;
  CHECK(pacer.sleepFor(0.5234375) == 0.0);  // the next check is at 0.53125 s
  // Behind: 50 ms of wall time for the next 1/64 s: no sleep; the lag says by how much.
  now += 0.05;
  CHECK(pacer.sleepFor(0.53125) == 0.0);
  CHECK(pacer.lag(0.53125) == Approx(0.065625 - 0.03125).margin(1e-12));
  // No simulated time is skipped: a fast stretch later pays the lag back before it sleeps.
  // One step across several marks checks once, and the next mark comes after it.
  now += 0.001;
  CHECK(pacer.sleepFor(0.609375) == Approx(0.109375 - 0.066625).margin(1e-12));
  CHECK(pacer.sleepFor(0.6171875) == 0.0);
  CHECK(pacer.sleepFor(0.625) == Approx(0.125 - 0.066625).margin(1e-12));
  CHECK(pacer.simulated(0.625) == 0.125);
  CHECK(pacer.wall() == Approx(0.066625).margin(1e-12));
  CHECK(pacer.ahead(0.625) == Approx(0.125 - 0.066625).margin(1e-12));
  CHECK(pacer.ahead(0.5) == 0.0);  // behind: nothing to wait for
  // No interval: every call checks.
  double t = 0.0;
  dem::app::RealTimePacer every(2.0, 0.0, [&] { return t; });
  CHECK(every.sleepFor(2.001) == Approx(0.001).margin(1e-12));
  CHECK(every.sleepFor(2.002) == Approx(0.002).margin(1e-12));
}

TEST_CASE("the real-time report says the factor, and by how much a paced run was behind", "[pacer]") {
  using dem::app::Pacing;
  using dem::app::realTimeReport;
  CHECK(realTimeReport(2.0, 2.8, Pacing::RealTime) == "real time: behind by 0.8 s at the end (factor 0.71)");
  CHECK(realTimeReport(5.0, 6.4, Pacing::RealTime) == "real time: behind by 1.4 s at the end (factor 0.78)");
  // Within the tolerance (0.05 s) it kept pace.
  CHECK(realTimeReport(2.0, 2.04, Pacing::RealTime) == "real time: kept pace (factor 0.98)");
  CHECK(realTimeReport(2.0, 2.0, Pacing::RealTime) == "real time: kept pace (factor 1.00)");
  CHECK(realTimeReport(0.5, 0.156, Pacing::Free) ==
        "real time: factor 3.21 (0.5 s simulated in 0.156 s of wall time, pictures and encoding included)");
  CHECK(dem::app::realTimeFactor(1.0, 0.0) == 0.0);
}

TEST_CASE("size auto fills the height of a tall scene and the width of a wide one", "[render][options]") {
  int w = 0, h = 0;
  dem::render::autoFrameSize(0.3, 1.2, w, h);  // 1:4, the dryer's shape
  CHECK((w == 180 && h == 720));
  dem::render::autoFrameSize(0.06, 0.05, w, h);
  CHECK((w == 864 && h == 720));
  dem::render::autoFrameSize(16.0, 9.0, w, h);
  CHECK((w == 1280 && h == 720));
  dem::render::autoFrameSize(4.0, 1.0, w, h);  // wide: the width fills
  CHECK((w == 1280 && h == 320));
  dem::render::autoFrameSize(1.0, 3.0 / 7.0 * 1.0001, w, h);  // an odd pixel count rounds to even
  CHECK((w == 1280 && h % 2 == 0 && h == 548));
  dem::render::autoFrameSize(0.001, 1.0, w, h);  // a thin column keeps kAutoMinSide
  CHECK((w == dem::render::kAutoMinSide && h == 720));
  dem::render::autoFrameSize(0.0, 0.0, w, h);  // no extent: square, as the camera frames it
  CHECK((w == 720 && h == 720));
}

TEST_CASE("the --video path picks the container from the path and refuses other extensions", "[render][options]") {
  using dem::render::videoMuxer;
  CHECK(std::string(videoMuxer("-")) == "mpegts");
  CHECK(std::string(videoMuxer("a/b.mp4")) == "mp4");
  CHECK(std::string(videoMuxer("b.MP4")) == "mp4");
  CHECK(std::string(videoMuxer("b.mkv")) == "matroska");
  CHECK(std::string(videoMuxer("b.ts")) == "mpegts");
  CHECK_THROWS_WITH(videoMuxer("x.avi"), Catch::Contains("--video x.avi") && Catch::Contains("'.avi'"));
  CHECK_THROWS_WITH(videoMuxer("clip"), Catch::Contains("--video clip") && Catch::Contains("no extension"));
  // Through dem run: refused before the run starts, its output folder not made.
  const std::string dir = dem::test::scratchDir("live-bad-video");
  const std::string scene = writeScene(dir, "box.toml", kBox);
  for (const char* bad : {"x.avi", "clip"}) {
    auto r = runDem("run " + scene + " --out " + dir + "/out --video " + dir + "/" + bad);
    INFO(r.output);
    CHECK(r.exitCode == 1);
    CHECK(r.output.find("--video " + dir + "/" + bad + ": ") != std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(dir + "/out"));
  }
  // --size: a bad value is refused naming it; auto is taken.
  auto r = runDem("run " + scene + " --out " + dir + "/out --size big --video " + dir + "/v.mp4");
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("--size: 'big'") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/out"));
}

TEST_CASE("dem run --video - streams MPEG-TS on stdout and nothing else, its lines go to stderr", "[cli][video]") {
  const std::string dir = dem::test::scratchDir("live-stream");
  const std::string scene = writeScene(dir, "box.toml", kBox);
  const std::string ts = dir + "/stream.ts", log = dir + "/stderr.txt";
  // 0.02 s at one frame per 2 ms: 11 frames, at the auto size of the 6 x 5 cm box.
  const int rc = runSplit("run " + scene + " --out " + dir + "/out --video - --frame-interval 0.002", ts, log);
  const std::string err = slurp(log);
  INFO(err);
  REQUIRE(rc == 0);
  CHECK(err.find("scene box: t = 0.0200 s") != std::string::npos);
  CHECK(err.find("real time: factor ") != std::string::npos);
  CHECK(err.find("wrote MPEG-TS to standard output (11 frames") != std::string::npos);
  // Only transport-stream packets: 188 bytes each, each starting with the sync byte 0x47.
  const std::string bytes = slurp(ts);
  REQUIRE(bytes.size() >= 188);
  CHECK(bytes.size() % 188 == 0);
  bool synced = true;
  for (std::size_t k = 0; k < bytes.size(); k += 188) synced = synced && static_cast<unsigned char>(bytes[k]) == 0x47;
  CHECK(synced);
  const dem::render::VideoInfo info = dem::render::probeVideo(ts);
  CHECK(info.frames == 11);
  CHECK(info.width == 864);
  CHECK(info.height == 720);
  CHECK(info.pixelFormat == "yuv420p");
  // A terminal is refused as the target (no test has one; the check is in validateFrameOptions).
}

TEST_CASE("dem run --size auto follows the scene: a tall box gets a frame its height fills", "[cli][render]") {
  const std::string dir = dem::test::scratchDir("live-auto-size");
  // A column 3 cm wide and 12 cm tall: 1:4, so 180 x 720 px.
  std::string tall = kBox;
  tall.replace(tall.find("point = [0.06, 0, 0]"), 20, "point = [0.03, 0, 0]");
  tall.replace(tall.find("max = [0.055, 0.05, 0.04]"), 25, "max = [0.025, 0.12, 0.04]");
  const std::string scene = writeScene(dir, "tall.toml", tall);
  auto r = runDem("run " + scene + " --until 0.001 --out " + dir + "/out --frames " + dir +
                  "/out/frames --frame-interval 1");
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  const dem::render::Image png = dem::render::readPng(dir + "/out/frames/frame_000000.png");
  CHECK(png.width == 180);
  CHECK(png.height == 720);
  // A given size is kept.
  r = runDem("run " + scene + " --until 0.001 --out " + dir + "/fixed --frames " + dir +
             "/fixed/frames --frame-interval 1 --size 64x48");
  REQUIRE(r.exitCode == 0);
  CHECK(dem::render::readPng(dir + "/fixed/frames/frame_000000.png").width == 64);
}

TEST_CASE("dem run --color auto colours a scene measuring mixing by size by size, others by layers", "[cli][render]") {
  const std::string dir = dem::test::scratchDir("live-auto-colour");
  const std::string demo = std::string(DEM_SOURCE_DIR) + "/assets/scenes/demos/segregation.toml";
  auto frame = [&](const std::string& name, const std::string& extra) {
    auto r = runDem("run " + demo + " --until 0.001 --out " + dir + "/" + name + " --frames " + dir + "/" + name +
                    "/frames --frame-interval 1 --size 64x64 " + extra);
    INFO(r.output);
    REQUIRE(r.exitCode == 0);
    return dem::render::readPng(dir + "/" + name + "/frames/frame_000000.png").rgba;
  };
  const auto automatic = frame("auto", "");
  CHECK(automatic == frame("size", "--color size"));
  CHECK(automatic != frame("layers", "--color layers"));
}

TEST_CASE("dem run --realtime paces a 0.2 s run to at least 0.2 s of wall time and reports it", "[cli][pacer]") {
  const std::string dir = dem::test::scratchDir("live-realtime");
  const std::string scene = writeScene(dir, "box.toml", kBox);
  const auto t0 = std::chrono::steady_clock::now();
  auto r = runDem("run " + scene + " --until 0.2 --realtime --out " + dir + "/out");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  // A lower bound only (the loop is paced; start-up comes on top): not a timed test.
  CHECK(wall >= 0.2);
  const bool reported = r.output.find("real time: kept pace (factor ") != std::string::npos ||
                        r.output.find("real time: behind by ") != std::string::npos;
  CHECK(reported);
  CHECK(r.output.find("waiting for the clock") != std::string::npos);
  // Paced from the restart's time: the next 0.1 s takes at least 0.1 s.
  const auto t1 = std::chrono::steady_clock::now();
  r = runDem("run --restart " + dir + "/out/checkpoint.bin --until 0.3 --realtime --out " + dir + "/out");
  INFO(r.output);
  REQUIRE(r.exitCode == 0);
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count() >= 0.1);
}

TEST_CASE("SIGINT ends dem run cleanly: exit 130, a playable MP4, a checkpoint that restarts", "[cli][video]") {
  const std::string dir = dem::test::scratchDir("live-sigint");
  const std::string scene = writeScene(dir, "box.toml", kBox);
  const std::string out = dir + "/out", video = out + "/v.mp4", log = dir + "/log.txt";
  fs::create_directories(out);
  const pid_t pid = startRun(log, scene, out, video);
  REQUIRE(pid > 0);
  // The partial file exists once the encoder is open (the handler is in place before it);
  // a moment more and frames are being written.
  const bool started = waitForFile(video + ".part");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  const int status = waitAtMost(pid, 60.0);
  const std::string output = slurp(log);
  INFO(output);
  REQUIRE(started);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 130);
  const double t = interruptedAt(output);
  CHECK(t > 0.0);
  CHECK(output.find("(SIGINT); continue with dem run --restart " + out + "/checkpoint.bin") != std::string::npos);
  // What a normal end writes: the video finished under its name, the series, the checkpoint.
  CHECK_FALSE(fs::exists(video + ".part"));
  REQUIRE(fs::exists(video));
  const dem::render::VideoInfo info = dem::render::probeVideo(video);
  CHECK(info.frames > 0);
  CHECK(info.width == 64);
  CHECK(fs::file_size(out + "/series.csv") > 0);
  // The checkpoint holds the time it stopped at and continues from it.
  auto r = runDem(fmt::format("run --restart {}/checkpoint.bin --until {:.6f} --out {}", out, t + 0.002, out));
  INFO(r.output);
  CHECK(r.exitCode == 0);
  CHECK(r.output.find(fmt::format("t = {:.4f} s", t + 0.002)) != std::string::npos);
}

TEST_CASE("SIGTERM ends dem run cleanly with exit 143 and a finished .ts", "[cli][video]") {
  const std::string dir = dem::test::scratchDir("live-sigterm");
  const std::string scene = writeScene(dir, "box.toml", kBox);
  const std::string out = dir + "/out", video = out + "/v.ts", log = dir + "/log.txt";
  fs::create_directories(out);
  const pid_t pid = startRun(log, scene, out, video);
  REQUIRE(pid > 0);
  const bool started = waitForFile(video + ".part");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGTERM);
  const int status = waitAtMost(pid, 60.0);
  const std::string output = slurp(log);
  INFO(output);
  REQUIRE(started);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 143);
  CHECK(output.find("(SIGTERM)") != std::string::npos);
  REQUIRE(fs::exists(video));
  CHECK(dem::render::probeVideo(video).frames > 0);
  CHECK(fs::exists(out + "/checkpoint.bin"));
}
