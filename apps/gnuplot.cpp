#include "gnuplot.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>

#include "core/error.hpp"

namespace dem::app {

bool onPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::string dirs(path);
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t colon = dirs.find(':', start);
    // An empty entry is the current folder.
    const std::string dir = colon == start
                                ? std::string(".")
                                : dirs.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    if (access((dir.empty() ? "./" + name : dir + "/" + name).c_str(), X_OK) == 0) return true;
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return false;
}

std::string gnuplotQuoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

ScratchDir::ScratchDir(const std::string& prefix, const std::string& what) : what_(what) {
  std::error_code ec;
  const std::filesystem::path tmp = std::filesystem::temp_directory_path(ec);
  if (ec) throw Error(fmt::format("{}: no temporary folder: {}", what, ec.message()));
  std::string dir = (tmp / (prefix + "-XXXXXX")).string();
  if (!mkdtemp(dir.data()))
    throw Error(fmt::format("{}: cannot make a temporary folder in {}: {}", what, tmp.string(), std::strerror(errno)));
  path_ = dir;
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string ScratchDir::write(const std::string& name, const std::string& text) const {
  const std::string file = path_ + "/" + name;
  std::FILE* f = std::fopen(file.c_str(), "w");
  const bool ok = f && std::fputs(text.c_str(), f) >= 0;
  if (f && std::fclose(f) != 0) throw Error(fmt::format("{}: cannot write the temporary file {}", what_, file));
  if (!ok) throw Error(fmt::format("{}: cannot write the temporary file {}", what_, file));
  return file;
}

void runGnuplot(const std::string& script, const std::string& what) {
  std::string output;
  std::FILE* p = popen(fmt::format("gnuplot {} 2>&1", gnuplotQuoted(script)).c_str(), "r");
  if (!p) throw Error(fmt::format("{}: cannot start gnuplot", what));
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) output += buf;
  if (pclose(p) != 0) {
    std::string line = output.substr(0, output.find_last_not_of(" \n") + 1);
    for (char& c : line)
      if (c == '\n') c = ' ';
    throw Error(fmt::format("{}: gnuplot failed: {}", what, line.empty() ? "no message" : line));
  }
}

}  // namespace dem::app
