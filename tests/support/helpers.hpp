#pragma once
// Shared test helpers: scene text builders and running the dem program.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

namespace dem::test {

/// Reads a file under the source tree (assets/...).
inline std::string sourceFile(const std::string& rel) {
  std::ifstream in(std::string(DEM_SOURCE_DIR) + "/" + rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A folder under the build tree for one test's files (emptied first).
inline std::string scratchDir(const std::string& name) {
  std::string dir = std::string(DEM_BINARY_DIR) + "/test-scratch/" + name;
  std::string cmd = "rm -rf '" + dir + "' && mkdir -p '" + dir + "'";
  if (std::system(cmd.c_str()) != 0) return dir;
  return dir;
}

/// Result of running the dem program.
struct RunResult {
  int exitCode;
  std::string output;  // stdout and stderr together
};

/// Runs `EXE ARGS` and captures its output and exit code.
inline RunResult runProgram(const std::string& exe, const std::string& args) {
  std::string cmd = exe + " " + args + " 2>&1";
  RunResult r{-1, {}};
  std::FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  int status = pclose(p);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// Runs `dem ARGS` (the build's dem) and captures its output and exit code.
inline RunResult runDem(const std::string& args) { return runProgram(DEM_EXE, args); }

/// Two-body / few-body scenes: no gravity, no walls unless given, explicit particles.
inline std::string fewBodyScene(const std::string& grain, const std::string& body, const std::string& sim = "") {
  return "[simulation]\n" + sim + "\n[grain]\n" + grain + "\n" + body;
}

}  // namespace dem::test
