#include "render/video_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include "core/error.hpp"
#include "render/options.hpp"

namespace dem::render {

namespace {

std::string avError(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

// FFmpeg logs to stderr by default; the library never prints, so the last error line is kept
// and appended to the next exception instead.
thread_local char lastLogLine[256] = {};
void recordLog(void* avcl, int level, const char* fmt, va_list args) {
  if (level > AV_LOG_ERROR) return;
  char line[256];
  int prefix = 1;
  av_log_format_line(avcl, level, fmt, args, line, sizeof line, &prefix);
  std::size_t n = std::strlen(line);
  while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r')) line[--n] = '\0';
  if (n > 0) std::snprintf(lastLogLine, sizeof lastLogLine, "%s", line);
}

struct CodecContextDeleter {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameDeleter {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketDeleter {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwsDeleter {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
// Closes the file if it was opened and frees the muxer.
struct FormatContextDeleter {
  void operator()(AVFormatContext* f) const {
    if (f->pb) avio_closep(&f->pb);
    avformat_free_context(f);
  }
};

}  // namespace

struct VideoWriter::Impl {
  std::string path, partPath;  // partPath empty for a stream ("-")
  VideoOptions options;
  std::string codecName;
  std::unique_ptr<AVFormatContext, FormatContextDeleter> format;
  std::unique_ptr<AVCodecContext, CodecContextDeleter> codec;
  std::unique_ptr<AVFrame, FrameDeleter> frame;
  std::unique_ptr<AVPacket, PacketDeleter> packet;
  std::unique_ptr<SwsContext, SwsDeleter> sws;
  AVStream* stream = nullptr;
  long frames = 0;
  bool headerWritten = false;
  bool finished = false;

  void check(int ret, const char* call) const {
    if (ret >= 0) return;
    std::string detail = lastLogLine[0] ? std::string(" (") + lastLogLine + ")" : "";
    lastLogLine[0] = '\0';
    throw Error("video " + path + ": " + call + ": " + avError(ret) + detail);
  }

  // Sends one frame (or nullptr to flush) and writes every packet that comes out.
  void encode(AVFrame* f) {
    check(avcodec_send_frame(codec.get(), f), "avcodec_send_frame");
    for (;;) {
      int ret = avcodec_receive_packet(codec.get(), packet.get());
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      check(ret, "avcodec_receive_packet");
      // Without a duration the MP4 ends one frame short (9.967 s for 10 s at 30 fps).
      packet->duration = 1;
      av_packet_rescale_ts(packet.get(), codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      check(av_interleaved_write_frame(format.get(), packet.get()), "av_interleaved_write_frame");
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, const VideoOptions& options) : impl_(std::make_unique<Impl>()) {
  av_log_set_callback(recordLog);
  lastLogLine[0] = '\0';
  Impl& m = *impl_;
  m.path = path;
  const bool stream = path == "-";
  m.partPath = stream ? std::string() : path + ".part";
  const std::string url = stream ? "pipe:" + std::to_string(options.streamFd) : m.partPath;
  m.options = options;
  if (options.width <= 0 || options.height <= 0 || options.width % 2 || options.height % 2)
    throw Error("video " + path + ": size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                " must be positive and even (yuv420p)");
  if (options.fps <= 0 || options.fps > 1000)
    throw Error("video " + path + ": fps " + std::to_string(options.fps) + " not in 1..1000");

  // Muxer named explicitly from the final path, since a file is written under PATH.part.
  const std::string muxer = videoMuxer(path);
  AVFormatContext* fmt = nullptr;
  m.check(avformat_alloc_output_context2(&fmt, nullptr, muxer.c_str(), url.c_str()), "avformat_alloc_output_context2");
  m.format.reset(fmt);

  // Encoder: libx264, else the built-in MPEG-4 Part 2 encoder.
  const AVCodec* encoder = avcodec_find_encoder_by_name("libx264");
  m.codecName = "libx264";
  if (!encoder) {
    encoder = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
    m.codecName = "mpeg4 (libx264 not available)";
  }
  if (!encoder) throw Error("video " + path + ": neither libx264 nor mpeg4 encoder in libavcodec");
  m.codec.reset(avcodec_alloc_context3(encoder));
  if (!m.codec) throw Error("video " + path + ": avcodec_alloc_context3: out of memory");
  AVCodecContext* c = m.codec.get();
  c->width = options.width;
  c->height = options.height;
  c->pix_fmt = AV_PIX_FMT_YUV420P;
  c->time_base = AVRational{1, options.fps};
  c->framerate = AVRational{options.fps, 1};
  c->gop_size = 2 * options.fps;
  if (m.format->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* opts = nullptr;
  if (m.codecName == "libx264") {
    av_dict_set(&opts, "preset", options.preset.c_str(), 0);
    av_dict_set(&opts, "crf", std::to_string(options.crf).c_str(), 0);
    if (stream) av_dict_set(&opts, "tune", "zerolatency", 0);
  } else {
    c->flags |= AV_CODEC_FLAG_QSCALE;
    c->global_quality = FF_QP2LAMBDA * std::clamp(options.crf / 4, 2, 31);
  }
  int ret = avcodec_open2(c, encoder, &opts);
  av_dict_free(&opts);
  m.check(ret, "avcodec_open2");

  m.stream = avformat_new_stream(m.format.get(), nullptr);
  if (!m.stream) throw Error("video " + path + ": avformat_new_stream: out of memory");
  m.stream->time_base = c->time_base;
  m.stream->avg_frame_rate = c->framerate;
  m.check(avcodec_parameters_from_context(m.stream->codecpar, c), "avcodec_parameters_from_context");

  m.frame.reset(av_frame_alloc());
  m.packet.reset(av_packet_alloc());
  if (!m.frame || !m.packet) throw Error("video " + path + ": av_frame_alloc: out of memory");
  m.frame->format = c->pix_fmt;
  m.frame->width = c->width;
  m.frame->height = c->height;
  m.check(av_frame_get_buffer(m.frame.get(), 0), "av_frame_get_buffer");

  m.sws.reset(sws_getContext(c->width, c->height, AV_PIX_FMT_RGBA, c->width, c->height, AV_PIX_FMT_YUV420P,
                             SWS_BILINEAR, nullptr, nullptr, nullptr));
  if (!m.sws) throw Error("video " + path + ": sws_getContext: RGBA to yuv420p not supported");

  m.check(avio_open(&m.format->pb, url.c_str(), AVIO_FLAG_WRITE), ("avio_open " + url).c_str());
  // MP4: faststart moves the index to the front at finish (one copy of the file) so players
  // and browsers can start before the whole file has arrived. Not fragmented: a run stopped by
  // SIGINT or SIGTERM finishes the file (apps/cmd_run.cpp); .ts survives even a SIGKILL.
  // MPEG-TS (a stream or a .ts file) is flushed after every packet: a player sees each frame
  // when it is encoded, and a killed run's PATH.ts.part holds every frame encoded so far.
  AVDictionary* muxOpts = nullptr;
  if (muxer == "mp4") av_dict_set(&muxOpts, "movflags", "+faststart", 0);
  if (muxer == "mpegts") m.format->flush_packets = 1;
  ret = avformat_write_header(m.format.get(), &muxOpts);
  av_dict_free(&muxOpts);
  m.check(ret, "avformat_write_header");
  m.headerWritten = true;
}

VideoWriter::~VideoWriter() {
  if (impl_ && !impl_->finished) {
    impl_->format.reset();  // closes the file
    if (!impl_->partPath.empty()) std::remove(impl_->partPath.c_str());
  }
}

void VideoWriter::addFrame(const Image& image) {
  Impl& m = *impl_;
  if (m.finished) throw Error("video " + m.path + ": addFrame after finish");
  if (image.width != m.options.width || image.height != m.options.height)
    throw Error("video " + m.path + ": frame " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                " does not match the video size " + std::to_string(m.options.width) + "x" +
                std::to_string(m.options.height));
  m.check(av_frame_make_writable(m.frame.get()), "av_frame_make_writable");
  const std::uint8_t* src[1] = {image.rgba.data()};
  const int srcStride[1] = {image.width * 4};
  m.check(sws_scale(m.sws.get(), src, srcStride, 0, image.height, m.frame->data, m.frame->linesize), "sws_scale");
  m.frame->pts = m.frames++;
  m.encode(m.frame.get());
}

void VideoWriter::finish() {
  Impl& m = *impl_;
  if (m.finished) return;
  m.encode(nullptr);
  m.check(av_write_trailer(m.format.get()), "av_write_trailer");
  m.check(avio_closep(&m.format->pb), "avio_closep");
  m.finished = true;
  if (m.partPath.empty()) return;
  if (std::rename(m.partPath.c_str(), m.path.c_str()) != 0)
    throw Error("video " + m.path + ": cannot rename " + m.partPath + ": " + std::strerror(errno));
}

struct VideoReader::Impl {
  std::string path;
  std::unique_ptr<AVFormatContext, void (*)(AVFormatContext*)> format{nullptr, [](AVFormatContext* f) {
                                                                        if (f) avformat_close_input(&f);
                                                                      }};
  std::unique_ptr<AVCodecContext, CodecContextDeleter> codec;
  std::unique_ptr<AVPacket, PacketDeleter> packet;
  std::unique_ptr<AVFrame, FrameDeleter> frame;
  std::unique_ptr<SwsContext, SwsDeleter> toRgb;
  const AVCodec* decoder = nullptr;
  AVStream* stream = nullptr;
  int index = -1;
  bool flushed = false, ended = false;
  std::vector<std::uint8_t> scratch;  // sws_scale's padded RGBA rows
  void check(int ret, const char* call) const {
    if (ret < 0) throw Error("video " + path + ": " + call + ": " + avError(ret));
  }
};

VideoReader::VideoReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  av_log_set_callback(recordLog);
  lastLogLine[0] = '\0';
  AVFormatContext* raw = nullptr;
  m.check(avformat_open_input(&raw, path.c_str(), nullptr, nullptr), "avformat_open_input");
  m.format.reset(raw);
  m.check(avformat_find_stream_info(m.format.get(), nullptr), "avformat_find_stream_info");
  m.index = av_find_best_stream(m.format.get(), AVMEDIA_TYPE_VIDEO, -1, -1, &m.decoder, 0);
  m.check(m.index, "av_find_best_stream");
  m.stream = m.format->streams[m.index];
  m.codec.reset(avcodec_alloc_context3(m.decoder));
  if (!m.codec) throw Error("video " + path + ": avcodec_alloc_context3: out of memory");
  m.check(avcodec_parameters_to_context(m.codec.get(), m.stream->codecpar), "avcodec_parameters_to_context");
  m.check(avcodec_open2(m.codec.get(), m.decoder, nullptr), "avcodec_open2");
  m.packet.reset(av_packet_alloc());
  m.frame.reset(av_frame_alloc());
  if (!m.packet || !m.frame) throw Error("video " + path + ": av_packet_alloc: out of memory");
}

VideoReader::~VideoReader() = default;

int VideoReader::width() const { return impl_->stream->codecpar->width; }
int VideoReader::height() const { return impl_->stream->codecpar->height; }
double VideoReader::fps() const {
  const AVRational r = impl_->stream->avg_frame_rate;
  return r.den != 0 ? av_q2d(r) : 0.0;
}

bool VideoReader::next(Image& rgba) {
  Impl& m = *impl_;
  while (!m.ended) {
    const int ret = avcodec_receive_frame(m.codec.get(), m.frame.get());
    if (ret == 0) {
      AVFrame* f = m.frame.get();
      m.toRgb.reset(sws_getCachedContext(m.toRgb.release(), f->width, f->height, static_cast<AVPixelFormat>(f->format),
                                         f->width, f->height, AV_PIX_FMT_RGBA, SWS_BILINEAR, nullptr, nullptr,
                                         nullptr));
      if (!m.toRgb) throw Error("video " + m.path + ": sws_getContext: cannot convert the decoded frame to RGBA");
      // Into rows of a 64-byte multiple with a spare row: swscale's vector code writes past a
      // row's end at widths that are not a multiple of its lanes (a 302 px frame corrupted the
      // heap written straight into the image), then row by row into the image.
      const int stride = (f->width * 4 + 63) / 64 * 64;
      m.scratch.resize(static_cast<std::size_t>(stride) * static_cast<std::size_t>(f->height + 1) + 64);
      std::uint8_t* dst[1] = {m.scratch.data()};
      const int dstStride[1] = {stride};
      m.check(sws_scale(m.toRgb.get(), f->data, f->linesize, 0, f->height, dst, dstStride), "sws_scale");
      rgba.resize(f->width, f->height);
      for (int y = 0; y < f->height; ++y)
        std::memcpy(rgba.at(0, y), m.scratch.data() + static_cast<std::size_t>(y) * stride,
                    static_cast<std::size_t>(f->width) * 4);
      return true;
    }
    if (ret == AVERROR_EOF) {
      m.ended = true;
      break;
    }
    if (ret != AVERROR(EAGAIN)) m.check(ret, "avcodec_receive_frame");
    // The decoder wants input: the next packet of the stream, or the flush at the file's end.
    if (m.flushed) {
      m.ended = true;
      break;
    }
    for (;;) {
      const int got = av_read_frame(m.format.get(), m.packet.get());
      if (got == AVERROR_EOF) {
        m.check(avcodec_send_packet(m.codec.get(), nullptr), "avcodec_send_packet (flush)");
        m.flushed = true;
        break;
      }
      m.check(got, "av_read_frame");
      const bool ours = m.packet->stream_index == m.index;
      if (ours) m.check(avcodec_send_packet(m.codec.get(), m.packet.get()), "avcodec_send_packet");
      av_packet_unref(m.packet.get());
      if (ours) break;
    }
  }
  return false;
}

VideoInfo VideoReader::info() const {
  const Impl& m = *impl_;
  VideoInfo info;
  info.codec = m.decoder->name;
  const char* pf = av_get_pix_fmt_name(static_cast<AVPixelFormat>(m.stream->codecpar->format));
  info.pixelFormat = pf ? pf : "?";
  info.width = width();
  info.height = height();
  if (m.format->duration != AV_NOPTS_VALUE) info.durationS = static_cast<double>(m.format->duration) / AV_TIME_BASE;
  info.fps = fps();
  return info;
}

VideoInfo probeVideo(const std::string& path) {
  VideoReader reader(path);
  VideoInfo info = reader.info();
  Image frame;
  while (reader.next(frame)) {
    if (info.frames == 0) info.firstFrame = frame;
    ++info.frames;
  }
  return info;
}

const std::string& VideoWriter::codecName() const { return impl_->codecName; }
long VideoWriter::frames() const { return impl_->frames; }

}  // namespace dem::render
