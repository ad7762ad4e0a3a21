#pragma once
/// Subcommands of the `dem` program; each file registers its own on the CLI11 app.
#include <CLI/CLI.hpp>

#include "core/error.hpp"

namespace dem::app {

/// Usage errors (bad flags) exit 2; every other failure exits 1 with one line on stderr.
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
/// A command stopped by SIGINT (128 + SIGINT, as a shell reports Ctrl-C); `dem run` stopped by
/// SIGTERM exits 128 + SIGTERM = 143.
inline constexpr int kExitInterrupted = 130;

/// A usage error found after parsing (a value CLI11 cannot check): parseAndRun prints
/// "PROGRAM: error: MESSAGE" on one line and exits kExitUsage, as for a bad flag.
class UsageError : public Error {
 public:
  using Error::Error;
};

/// A command stopped by a signal after cleaning up: parseAndRun prints its one line and exits
/// with `exitCode` (kExitInterrupted unless given: 128 + the signal).
class Interrupted : public Error {
 public:
  explicit Interrupted(const std::string& message, int exitCode = kExitInterrupted)
      : Error(message), exitCode_(exitCode) {}
  int exitCode() const { return exitCode_; }

 private:
  int exitCode_;
};

/// Parses and runs the chosen subcommand: usage errors (CLI11's and UsageError) exit
/// kExitUsage (0 for --help), Interrupted exits its exitCode(), any other failure prints "PROGRAM: error: ..." on one line and exits kExitFailure (run_loop.cpp).
int parseAndRun(CLI::App& app, int argc, char** argv, const char* program);

/// `dem bench demos`: every teaching demo with video, its real-time factor (cmd_bench_demos.cpp).
void addBenchDemosCommand(CLI::App& bench);
/// `dem run`, `dem info`: scenes (cmd_run.cpp).
void addRunCommands(CLI::App& app);
/// The repeatable `--set KEY=VALUE` of `dem run` and `dem info` (cmd_run.cpp).
void addSetOption(CLI::App& cmd, std::vector<std::string>& sets);
/// `dem sweep SCENE --set KEY=V1,V2,...`: runs the product of the values (cmd_sweep.cpp).
void addSweepCommands(CLI::App& app);
/// `dem bench pack` (cmd_bench.cpp).
void addBenchCommands(CLI::App& bench);
/// `dem render CHECKPOINT` (cmd_render.cpp).
void addRenderCommands(CLI::App& app);
/// `dem bench render` (cmd_render.cpp).
void addBenchRenderCommands(CLI::App& bench);
/// `dem accuracy SCENE`: speed and error of knob settings against a reference (cmd_accuracy.cpp).
void addAccuracyCommands(CLI::App& app);
/// `dem report DIR`: HTML and Markdown report of a run or sweep folder (cmd_report.cpp).
void addReportCommands(CLI::App& app);

}  // namespace dem::app
