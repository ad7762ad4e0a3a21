#pragma once
/// Output-folder checks, the progress line and the timed step loop shared by the commands.
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <utility>

#include "core/io/json.hpp"
#include "core/world.hpp"

namespace dem::app {

/// Makes sure `dir` exists (creating it, and its parents only when `createParents`) and is
/// writable; throws dem::Error naming `option` and the folder otherwise. Nothing else is written.
void prepareOutputDir(const std::string& dir, bool createParents, const char* option = "--out");

/// The bytes of the file at `path`, empty when it cannot be read.
std::string readWholeFile(const std::string& path);

/// Whether a file can be made in the folder `dir`: a probe file is created there and removed.
bool folderWritable(const std::filesystem::path& dir);

/// Checks, before anything runs, that `path` can be written as a file: its folder exists and
/// is writable (a real probe), `path` is not a folder, and a file already there opens for
/// writing. Throws dem::Error naming `option`, the path and the folder; nothing is left behind.
void checkOutputFile(const std::string& path, const char* option);

/// Whether the progress line shows the real-time factor (dem run --realtime).
enum class ProgressFactor { Hide, Show };

/// Progress on stderr (sim time, steps/s, ETA; the real-time factor on request), only when
/// stderr is a terminal.
class Progress {
 public:
  explicit Progress(double until, ProgressFactor factor = ProgressFactor::Hide);
  void update(double time, unsigned long long steps);
  void done();

 private:
  bool tty_;
  ProgressFactor factor_;
  double until_, start_, last_ = -1.0, startTime_ = -1.0;
  unsigned long long startSteps_ = 0;
};

/// Seconds since an arbitrary epoch (steady clock). Inline: the render plugin uses it too.
inline double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// While it lives, SIGINT and SIGTERM ask a run to stop instead of killing it: the handler
/// only records the signal (a sig_atomic_t), stepTimed stops before its next step and the
/// command ends as a normal end does (outputs finished, checkpoint written). The handler is
/// one-shot (SA_RESETHAND): a second signal kills the process at once. The destructor puts
/// the previous handlers back.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction oldInt_ {
  }, oldTerm_{};
};

/// The signal (SIGINT or SIGTERM) that asked the run to stop since StopSignals was made; 0: none.
int stopSignal();

/// What a timed stretch of steps cost, and why it stopped early (empty: it reached `until`).
struct TimedSteps {
  double wall = 0.0;           // s, inside World::step() only
  double particleSteps = 0.0;  // grains summed over the steps
  std::string failure;         // World::nonFiniteReport() where a step returned NonFinite
  int stopSignal = 0;          // SIGINT or SIGTERM that stopped the loop early (StopSignals); 0: none
};

/// Steps w until time() + dt / 2 >= until, timing only World::step(). A NonFinite step ends
/// the loop with `failure` set (after(status) is not called for it); a stop signal ends it
/// before the next step with `stopSignal` set; after every good step, after(status) runs
/// (untimed: outputs, checks, pacing; it may throw) and then the progress line.
template <class After>
TimedSteps stepTimed(World& w, double until, Progress& progress, After&& after) {
  TimedSteps t;
  while (w.time() + 0.5 * w.timeStep().dt < until) {
    if ((t.stopSignal = stopSignal()) != 0) break;
    const double s0 = nowSeconds();
    const StepStatus status = w.step();
    t.wall += nowSeconds() - s0;
    t.particleSteps += static_cast<double>(w.grainCount());
    if (any(status, StepStatus::NonFinite)) {
      t.failure = w.nonFiniteReport();
      break;
    }
    std::forward<After>(after)(status);
    progress.update(w.time(), w.steps());
  }
  progress.done();
  return t;
}

}  // namespace dem::app
