#pragma once
/// Drawing plots with gnuplot (Debian's gnuplot-nox, pngcairo terminal): a scratch folder for
/// the script and data, quoting for paths, and running it with gnuplot's message on failure.
#include <string>

namespace dem::app {

/// Whether `name` is an executable file in a folder of PATH.
bool onPath(const std::string& name);

/// `s` in gnuplot's single quotes (a quote inside is doubled).
std::string gnuplotQuoted(const std::string& s);

/// A fresh folder in the system's temporary folder (TMPDIR where set), removed with its files
/// when this goes. Errors name `what` (the option or command the plot is for).
class ScratchDir {
 public:
  ScratchDir(const std::string& prefix, const std::string& what);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }
  /// Writes `text` to path()/name and returns that path.
  std::string write(const std::string& name, const std::string& text) const;

 private:
  std::string path_, what_;
};

/// Runs gnuplot on the script file; throws dem::Error "WHAT: gnuplot failed: MESSAGE" with
/// gnuplot's own message on one line.
void runGnuplot(const std::string& script, const std::string& what);

}  // namespace dem::app
