#pragma once
/// Output-folder checks and the progress line shared by the run and bench commands.
#include <chrono>
#include <string>

namespace dem::app {

/// Makes sure `dir` exists (creating it, and its parents only when `createParents`) and is
/// writable; throws dem::Error naming `option` and the folder otherwise. Nothing else is written.
void prepareOutputDir(const std::string& dir, bool createParents, const char* option = "--out");

/// Progress on stderr (sim time, steps/s, ETA), only when stderr is a terminal.
class Progress {
 public:
  explicit Progress(double until);
  void update(double time, unsigned long long steps);
  void done();

 private:
  bool tty_;
  double until_, start_, last_ = -1.0, startTime_ = -1.0;
  unsigned long long startSteps_ = 0;
};

/// Seconds since an arbitrary epoch (steady clock). Inline: the render plugin uses it too.
inline double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace dem::app
