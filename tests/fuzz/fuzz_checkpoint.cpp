/// libFuzzer target: bytes as a checkpoint file. World::readCheckpoint must either restore a
/// world or throw dem::Error, and the world must then step (tests/fuzz/step_briefly.hpp); a
/// crash, a sanitizer report or a hang is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "core/world.hpp"
#include "step_briefly.hpp"

namespace {
/// readCheckpoint takes a path: one file per process in the temporary folder, rewritten for
/// each input and removed when the fuzzer exits.
struct InputFile {
  std::string path =
      (std::filesystem::temp_directory_path() / ("dem_fuzz_checkpoint_" + std::to_string(getpid()) + ".bin")).string();
  ~InputFile() { std::remove(path.c_str()); }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const InputFile file;
  const std::string& path = file.path;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    dem::World world = dem::World::readCheckpoint(path);
    dem::fuzz::stepBriefly(world);
  } catch (const dem::Error&) {
    // A refusal by name is the expected outcome for most inputs.
  }
  return 0;
}
