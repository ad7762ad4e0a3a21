#include "render/png_io.hpp"

#include <cerrno>
#include <csetjmp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cstring>
#include <memory>
#include <string>

#include <unistd.h>
#include <png.h>

#include "core/error.hpp"

namespace dem::render {

namespace {

// libpng reports through callbacks; they only record the message and jump back.
struct PngErrorState {
  std::jmp_buf jump;
  char message[256] = "unknown libpng error";
};

void onPngError(png_structp png, png_const_charp msg) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", msg ? msg : "?");
  std::longjmp(state->jump, 1);
}
void onPngWarning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// Everything libpng touches after setjmp lives here, so nothing with a destructor is skipped
// by the longjmp.
struct PngWriteJob {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngWriteJob() { png_destroy_write_struct(&png, info ? &info : nullptr); }
};

// Returns false and leaves state.message set on failure.
bool writeRows(PngWriteJob& job, PngErrorState& state, std::FILE* file, const Image& image, int level) {
  if (setjmp(state.jump)) return false;
  png_init_io(job.png, file);
  png_set_IHDR(job.png, job.info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(job.png, level);
  png_set_filter(job.png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(job.png, job.info);
  png_set_filler(job.png, 0, PNG_FILLER_AFTER);  // rows are RGBA; alpha is dropped
  for (int y = 0; y < image.height; ++y) png_write_row(job.png, const_cast<png_bytep>(image.at(0, y)));
  png_write_end(job.png, nullptr);
  return true;
}

}  // namespace

void writePng(const std::string& path, const Image& image, int level) {
  if (level < 0 || level > 9)
    throw Error("PNG " + path + ": compression level " + std::to_string(level) + " not in 0..9");
  if (image.width <= 0 || image.height <= 0)
    throw Error("PNG " + path + ": empty image " + std::to_string(image.width) + "x" + std::to_string(image.height));
  const std::string temp = path + ".tmp" + std::to_string(::getpid());
  PngErrorState state;
  {
    std::unique_ptr<std::FILE, FileCloser> file(std::fopen(temp.c_str(), "wb"));
    if (!file) throw Error("PNG " + temp + ": cannot open for writing: " + std::strerror(errno));
    PngWriteJob job;
    job.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, onPngError, onPngWarning);
    if (job.png) job.info = png_create_info_struct(job.png);
    bool ok = job.png && job.info && writeRows(job, state, file.get(), image, level);
    if (ok && std::fflush(file.get()) != 0) {
      std::snprintf(state.message, sizeof state.message, "%s", std::strerror(errno));
      ok = false;
    }
    if (!ok) {
      file.reset();
      std::remove(temp.c_str());
      throw Error("PNG " + path + ": libpng: " + state.message);
    }
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    std::string why = std::strerror(errno);
    std::remove(temp.c_str());
    throw Error("PNG " + path + ": cannot rename " + temp + ": " + why);
  }
}

Image readPng(const std::string& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) throw Error("PNG " + path + ": libpng: " + png.message);
  png.format = PNG_FORMAT_RGBA;
  Image image;
  image.resize(static_cast<int>(png.width), static_cast<int>(png.height));
  if (!png_image_finish_read(&png, nullptr, image.rgba.data(), 0, nullptr)) {
    std::string why = png.message;
    png_image_free(&png);
    throw Error("PNG " + path + ": libpng: " + why);
  }
  return image;
}

}  // namespace dem::render
