/// `dem`'s side of the render plugin: finds libdem_render.so beside the executable, loads it on
/// first use and checks that it comes from the same build (render_plugin.hpp).
#include <dlfcn.h>

#include <exception>
#include <filesystem>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "core/error.hpp"
#include "process_comm.hpp"
#include "render_plugin.hpp"

namespace dem::app {

namespace {

/// Pictures of a run split over processes: at every frame or figure the schedule makes due,
/// every process gathers its grains to rank 0 (World::gathered: the whole world as one process
/// holds it, in its storage order), and rank 0's sink draws that world, the same pictures as
/// one process's. The others keep the schedule only (it depends on the time alone). The cost is
/// a gather of every grain per picture and one process's world held at rank 0 while it draws.
class GatheringHooks final : public FrameHooks {
 public:
  GatheringHooks(std::unique_ptr<FrameHooks> sink, const FrameOptions& o, const World& w, double until)
      : sink_(std::move(sink)), schedule_(o, w, until) {}

  void frame(const World& w) override {
    const double t = w.time(), half = 0.5 * w.timeStep().dt;
    const bool frame = schedule_.frameDue(t, half), figure = schedule_.figureDue(t, half);
    if (!frame && !figure) return;
    if (frame) schedule_.takeFrame(t, half);
    if (figure) ++schedule_.nextFigure;
    const std::optional<World> whole = w.gathered();
    // A picture that fails on rank 0 (a full disk, a viewer gone) ends the loop on every
    // process at this step: the message goes to all of them, which then write the checkpoint
    // together (cmd_run), instead of the others waiting in the next step's collective.
    std::exception_ptr failed;
    Bytes message;
    if (sink_) {
      try {
        sink_->frame(*whole);
      } catch (const std::exception& e) {
        failed = std::current_exception();
        const std::string what = e.what();
        for (char c : what) message.push_back(static_cast<std::byte>(c));
        if (message.empty()) message.push_back(static_cast<std::byte>('?'));
      }
    }
    processComm()->broadcast(message);
    if (failed) std::rethrow_exception(failed);
    if (!message.empty()) throw Error(std::string(reinterpret_cast<const char*>(message.data()), message.size()));
  }
  void last(const World& w) override {
    const std::optional<World> whole = w.gathered();
    if (sink_) sink_->last(*whole);
  }
  void finish() override {
    if (sink_) sink_->finish();
  }
  double seconds() const override { return sink_ ? sink_->seconds() : 0.0; }
  double drawSeconds() const override { return sink_ ? sink_->drawSeconds() : 0.0; }
  double encodeSeconds() const override { return sink_ ? sink_->encodeSeconds() : 0.0; }
  void printShares(double wall) const override {
    if (sink_) sink_->printShares(wall);
  }
  void printOutputs() const override {
    if (sink_) sink_->printOutputs();
  }

 private:
  std::unique_ptr<FrameHooks> sink_;  // rank 0's
  FrameSchedule schedule_;
};

}  // namespace

const RenderPluginApi& renderPlugin() {
#ifdef DEM_NO_RENDER
  throw Error(
      "this dem was built without the renderer (DEM_BUILD_RENDER=OFF): pictures and video need a build with it");
#endif
  static const RenderPluginApi* api = [] {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    fs::path lib = (ec ? fs::path(".") : exe.parent_path()) / "libdem_render.so";
    void* h = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h)
      throw Error(fmt::format("cannot load the renderer {}: {} (it is built beside dem; rebuild with make)",
                              lib.string(), dlerror()));
    auto entry = reinterpret_cast<RenderPluginEntry>(dlsym(h, kRenderPluginSymbol));
    if (!entry)
      throw Error(fmt::format("{} has no entry point {}: not a dem render plugin", lib.string(), kRenderPluginSymbol));
    const RenderPluginApi* a = entry();
    if (a->version != kRenderPluginVersion)
      throw Error(fmt::format("{} is version {} of the render plugin, this dem needs {}: rebuild with make",
                              lib.string(), a->version, kRenderPluginVersion));
    return a;
  }();
  return *api;
}

std::unique_ptr<FrameHooks> makeFrameHooks(const FrameOptions& o, const World& world, double until) {
  if (!wantsPictures(o)) return nullptr;
  if (!world.distributed()) return std::unique_ptr<FrameHooks>(renderPlugin().makeFrameHooks(o, world, until));
  std::unique_ptr<FrameHooks> sink;
  if (leadProcess()) sink.reset(renderPlugin().makeFrameHooks(o, world, until));
  return std::make_unique<GatheringHooks>(std::move(sink), o, world, until);
}

}  // namespace dem::app
