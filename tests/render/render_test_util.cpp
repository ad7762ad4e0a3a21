#include "render_test_util.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "render/png_io.hpp"

namespace dem::render::test {

std::string compareWithBaseline(const Image& actual, const std::string& name) {
  const std::string baseline = std::string(DEM_SOURCE_DIR) + "/assets/baselines/" + name + ".png";
  const char* update = std::getenv("DEM_UPDATE_BASELINES");
  if (update && std::string(update) == "1") {
    writePng(baseline, actual, 9);
    return "";
  }
  std::filesystem::create_directories(outputDir());
  const std::string actualPath = outputDir() + "/" + name + ".actual.png";
  if (!std::filesystem::exists(baseline)) {
    writePng(actualPath, actual, 1);
    return "baseline " + baseline + " missing; actual image written to " + actualPath +
           " (DEM_UPDATE_BASELINES=1 creates it)";
  }
  Image expected = readPng(baseline);
  if (expected.width != actual.width || expected.height != actual.height) {
    writePng(actualPath, actual, 1);
    return "size " + std::to_string(actual.width) + "x" + std::to_string(actual.height) + " differs from baseline " +
           std::to_string(expected.width) + "x" + std::to_string(expected.height) + "; actual: " + actualPath;
  }
  double sum = 0;
  std::size_t bad = 0;
  const std::size_t pixels = static_cast<std::size_t>(actual.width) * actual.height;
  for (std::size_t i = 0; i < pixels; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      int d = std::abs(int{actual.rgba[4 * i + c]} - int{expected.rgba[4 * i + c]});
      sum += d;
      worst = std::max(worst, d);
    }
    if (worst > 48) ++bad;
  }
  const double mean = sum / (3.0 * static_cast<double>(pixels));
  const double badShare = static_cast<double>(bad) / static_cast<double>(pixels);
  if (mean <= 1.5 && badShare <= 0.005) return "";
  writePng(actualPath, actual, 1);
  char msg[512];
  std::snprintf(msg, sizeof msg,
                "differs from %s: mean |diff| %.3f (limit 1.5), %.3f %% pixels off by > 48 (limit 0.5 %%); actual: %s",
                baseline.c_str(), mean, 100 * badShare, actualPath.c_str());
  return msg;
}

}  // namespace dem::render::test
