#pragma once
/// Video (MP4, Matroska or MPEG-TS, to a file or a pipe) streamed frame by frame through
/// libavcodec/libavformat/libswscale.
#include <memory>
#include <string>

#include "render/image.hpp"

namespace dem::render {

/// Encoder settings.
struct VideoOptions {
  int width = 1280;  // px, even
  int height = 720;  // px, even
  int fps = 30;
  int crf = 23;                     // x264 CRF; mpeg4 fallback uses qscale = crf / 4 clamped to 2..31
  std::string preset = "veryfast";  // x264 preset (ultrafast ~7 ms/720p frame, veryfast ~12 ms)
  int streamFd = 1;                 // the descriptor the path "-" writes to (standard output unless moved)
};

/// H.264 (libx264) yuv420p, or MPEG-4 Part 2 when libavcodec lacks libx264 (codecName() says
/// which), in the container the path names (render::videoMuxer: .mp4, .mkv, .ts). A file is
/// written to PATH.part and renamed to PATH by finish(), so a run that dies leaves no truncated
/// file under the final name. The path "-" is a live stream: MPEG-TS to options.streamFd, x264
/// tuned for zero latency (no B-frames or lookahead: each frame leaves as it is drawn), with
/// its parameter sets repeated at every keyframe so a player can join at any of them. Every
/// FFmpeg call is checked; errors are dem::Error with the file name and av_strerror's text.
class VideoWriter {
 public:
  VideoWriter(const std::string& path, const VideoOptions& options);
  ~VideoWriter();  // without finish(): closes and removes the partial file (a stream just stops)
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Converts RGBA to yuv420p and encodes one frame of 1/fps s (size must match the options).
  void addFrame(const Image& image);
  /// Flushes the encoder (null frame), writes the trailer and renames into place (a file).
  void finish();
  /// "libx264" or "mpeg4 (libx264 not available)".
  const std::string& codecName() const;
  /// Frames added so far.
  long frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What a video file holds, decoded end to end (for tests and checks).
struct VideoInfo {
  std::string codec;        // decoder name, e.g. "h264"
  std::string pixelFormat;  // e.g. "yuv420p"
  int width = 0, height = 0;
  long frames = 0;       // frames decoded
  double durationS = 0;  // container duration, s
  double fps = 0;        // average frame rate
  Image firstFrame;      // the first decoded frame as RGBA (colour and orientation checks)
};

/// Opens `path` with libavformat and decodes its first video stream. Throws dem::Error
/// naming the file and av_strerror's text.
VideoInfo probeVideo(const std::string& path);

/// Decodes the best video stream of a file frame by frame, as RGBA (dem compose). Errors are
/// dem::Error naming the file.
class VideoReader {
 public:
  explicit VideoReader(const std::string& path);
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;
  /// The next frame into `rgba` (resized to the frame); false past the last one.
  bool next(Image& rgba);
  int width() const;
  int height() const;
  double fps() const;  ///< average frame rate (0: the container does not say)
  /// The stream's codec, pixel format, size, duration and frame rate (frames: 0, not counted).
  VideoInfo info() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dem::render
