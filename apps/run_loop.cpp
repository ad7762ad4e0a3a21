#include "run_loop.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "commands.hpp"
#include "core/error.hpp"

namespace dem::app {

namespace {
// Lock-free atomic, not a volatile sig_atomic_t: the handler may run on any thread (the frames
// worker's, x264's, llvmpipe's) while the step loop reads the flag on the main thread.
std::atomic<int> stopRequested{0};
static_assert(std::atomic<int>::is_always_lock_free, "the stop flag is set in a signal handler");
void recordStop(int sig) { stopRequested = sig; }
}  // namespace

StopSignals::StopSignals() {
  stopRequested = 0;
  struct sigaction sa {};
  sa.sa_handler = recordStop;
  sigemptyset(&sa.sa_mask);
  // SA_RESTART: a write of the video or a checkpoint is not cut short by the signal.
  sa.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &sa, &oldInt_);
  sigaction(SIGTERM, &sa, &oldTerm_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &oldInt_, nullptr);
  sigaction(SIGTERM, &oldTerm_, nullptr);
}

int stopSignal() { return stopRequested; }

std::string readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool folderWritable(const std::filesystem::path& dir) {
  // A real file, not access(W_OK), which says yes to root whatever the folder's mode bits.
  // "x" (exclusive): a file of the same name already there is never opened, nor removed.
  for (int k = 0; k < 100; ++k) {
    const std::filesystem::path probe = dir / fmt::format(".dem-write-test-{}-{}", getpid(), k);
    std::FILE* f = std::fopen(probe.c_str(), "wx");
    if (!f) {
      if (errno == EEXIST) continue;
      return false;
    }
    std::fclose(f);
    std::error_code ec;
    std::filesystem::remove(probe, ec);
    return true;
  }
  return false;
}

void prepareOutputDir(const std::string& dir, bool createParents, const char* option) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p(dir);
  if (!fs::exists(p, ec)) {
    fs::path parent = p.parent_path();
    if (!createParents && !parent.empty() && !fs::is_directory(parent, ec))
      throw Error(fmt::format("{} {}: parent folder '{}' does not exist", option, dir, parent.string()));
    if (createParents ? !fs::create_directories(p, ec) : !fs::create_directory(p, ec))
      throw Error(fmt::format("{} {}: cannot create folder: {}", option, dir, ec.message()));
  } else if (!fs::is_directory(p, ec)) {
    throw Error(fmt::format("{} {}: exists and is not a folder", option, dir));
  }
  if (!folderWritable(p)) throw Error(fmt::format("{} {}: folder is not writable", option, dir));
}

void checkOutputFile(const std::string& path, const char* option) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) parent = ".";
  if (!fs::is_directory(parent, ec))
    throw Error(fmt::format("{} {}: folder '{}' does not exist", option, path, parent.string()));
  if (fs::is_directory(path, ec)) throw Error(fmt::format("{} {}: is a folder", option, path));
  if (!folderWritable(parent))
    throw Error(fmt::format("{} {}: folder '{}' is not writable", option, path, parent.string()));
  // A file that is there already is replaced later: it must open for writing too. Opened to
  // append and closed at once, it keeps its bytes and its time stamp.
  if (fs::exists(path, ec)) {
    std::FILE* f = std::fopen(path.c_str(), "a");
    if (!f) throw Error(fmt::format("{} {}: exists and is not writable", option, path));
    std::fclose(f);
  }
}

Progress::Progress(double until, ProgressFactor factor)
    : tty_(isatty(STDERR_FILENO) != 0), factor_(factor), until_(until), start_(nowSeconds()) {}

void Progress::update(double time, unsigned long long steps) {
  if (!tty_) return;
  double now = nowSeconds();
  if (startTime_ < 0.0) {
    startTime_ = time;
    startSteps_ = steps;
  }
  if (now - last_ < 0.25) return;
  last_ = now;
  double wall = now - start_;
  double rate = wall > 0.0 ? static_cast<double>(steps - startSteps_) / wall : 0.0;
  double done = (time - startTime_) / std::max(1e-12, until_ - startTime_);
  double eta = done > 0.0 ? wall * (1.0 - done) / done : 0.0;
  if (factor_ == ProgressFactor::Show)
    std::fprintf(stderr, "\r  t = %.4f / %.4f s  %8.0f steps/s  real-time factor %5.2f  ETA %5.0f s   ", time, until_,
                 rate, wall > 0.0 ? (time - startTime_) / wall : 0.0, eta);
  else
    std::fprintf(stderr, "\r  t = %.4f / %.4f s  %8.0f steps/s  ETA %5.0f s   ", time, until_, rate, eta);
  std::fflush(stderr);
}

void Progress::done() {
  if (tty_) std::fprintf(stderr, "\n");
}

int parseAndRun(CLI::App& app, int argc, char** argv, const char* program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return kExitUsage;
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return e.exitCode();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return kExitFailure;
  }
  return 0;
}

}  // namespace dem::app
