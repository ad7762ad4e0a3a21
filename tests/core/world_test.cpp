// Effect sets, checkpoints, thread independence and the dryer scene.
#include <fstream>
#include <iterator>
#include <regex>
#include <set>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/scenes/packing.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"
#include "support/helpers.hpp"

using namespace dem;
using dem::test::sourceFile;

namespace {

// The dryer scene with one field of [grain] replaced.
std::string withGrainFriction(std::string text, double mu) {
  return std::regex_replace(text, std::regex(R"(\[grain\]([^\[]*?)friction = 0\.0)"),
                            fmt::format("[grain]$1friction = {}", mu));
}

// A scene text with friction_history = "none" in its [simulation] table.
std::string historyFree(const std::string& text) {
  return std::regex_replace(text, std::regex(R"(\[simulation\])"), "[simulation]\nfriction_history = \"none\"");
}

bool hasEffect(const World& w, Effect e) { return w.effects().has(e); }

}  // namespace

TEST_CASE("the frictionless dryer allocates no rotation or history columns, the frictional one does", "[effects]") {
  std::string text = sourceFile("assets/scenes/dryer_small.toml");
  World plain(parseScene(text, "dryer_small"));
  CHECK_FALSE(hasEffect(plain, Effect::Friction));
  CHECK(hasEffect(plain, Effect::Gravity));
  CHECK(hasEffect(plain, Effect::MovingWalls));
  CHECK_FALSE(plain.particles().hasRotation());
  CHECK(plain.particles().spin.empty());
  CHECK(plain.particles().tx.empty());
  CHECK(plain.historyBytes() == 0);

  std::string frictional = withGrainFriction(text, 0.4);
  REQUIRE(frictional != text);
  World rough(parseScene(frictional, "dryer_small+friction"));
  CHECK(hasEffect(rough, Effect::Friction));
  CHECK(rough.particles().hasRotation());
  CHECK(rough.particles().spin.size() == rough.particles().paddedSize());
  CHECK(rough.historyBytes() > 0);
  CHECK(rough.stateBytes() > plain.stateBytes());
  // The parts add up to the total; friction adds history and the spin and torque columns, the
  // list and the wall tables are the same size for the same grains.
  StateBytes a = plain.stateParts(), b = rough.stateParts();
  CHECK(a.particles + a.records == plain.particles().bytes());
  CHECK(a.history == 0);
  CHECK(b.history > 0);
  CHECK(b.particles > a.particles);
  CHECK(b.records == a.records);
  CHECK(a.list == b.list);
  CHECK(a.walls == b.walls);

  // History-free friction: the spins and torques stay, the slip columns go.
  World free(parseScene(historyFree(frictional), "dryer_small+friction, no history"));
  CHECK(hasEffect(free, Effect::Friction));
  CHECK(hasEffect(free, Effect::HistoryFree));
  CHECK(free.particles().hasRotation());
  CHECK(free.historyBytes() == 0);
  CHECK(free.stateParts().particles == b.particles);
}

TEST_CASE("effect names list what will run", "[effects]") {
  EffectSet e = EffectSet{}.with(Effect::Gravity).with(Effect::Planar2D);
  CHECK(effectNames(e) == std::vector<std::string>{"gravity", "planar_2d"});
}

TEST_CASE("checkpoint then restart equals an uninterrupted run bit for bit", "[checkpoint]") {
  std::string dir = dem::test::scratchDir("checkpoint");
  for (int variant = 0; variant < 3; ++variant) {
    // Frictionless; friction 0.4 with history; friction 0.4 without.
    const double mu = variant == 0 ? 0.0 : 0.4;
    std::string text = withGrainFriction(sourceFile("assets/scenes/dryer_small.toml"), mu);
    if (variant == 2) text = historyFree(text);
    // Straight through 0.28 s: two batches, the release at 0.2 s and exits from 0.25 s on.
    World straight(parseScene(text, "dryer_small"));
    straight.advanceTo(0.28);
    REQUIRE(straight.exits().size() > 10);
    // Before the release, and during the discharge (the exits watched at every step: the
    // watch list is rebuilt on restore).
    for (double at : {0.13, 0.265}) {
      World first(parseScene(text, "dryer_small"));
      first.advanceTo(at);
      std::string path = dir + fmt::format("/ckpt_{}.bin", variant);
      first.writeCheckpoint(path);
      World resumed = World::readCheckpoint(path);
      CHECK(resumed.stateHash() == first.stateHash());
      resumed.advanceTo(0.28);
      INFO("friction " << mu << (variant == 2 ? " without history" : "") << ", checkpoint at " << at << " s");
      CHECK(resumed.steps() == straight.steps());
      CHECK(resumed.time() == straight.time());
      CHECK(resumed.particles().size() == straight.particles().size());
      CHECK(resumed.stateHash() == straight.stateHash());
      CHECK(resumed.layoutSound());
      REQUIRE(resumed.exits().size() == straight.exits().size());
      for (std::size_t k = 0; k < straight.exits().size(); ++k) {
        CHECK(resumed.exits()[k].id == straight.exits()[k].id);
        CHECK(resumed.exits()[k].time == straight.exits()[k].time);
      }
    }
  }
}

TEST_CASE("2D checkpoint: restarts bit for bit, and only onto disks of the masses it holds", "[checkpoint][disks]") {
  std::string dir = dem::test::scratchDir("checkpoint-2d");
  const std::string text = R"(
[simulation]
dimension = 2
thickness = 1.0
[grain]
restitution = 0.5
friction = 0.3
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[emitter]]
min = [0, 0.01, 0]
max = [0.1, 0.05, 0]
radius = 0.004
batches = 2
interval = 0.02
)";
  World straight(parseScene(text, "disks"));
  straight.advanceTo(0.04);
  World first(parseScene(text, "disks"));
  first.advanceTo(0.01);
  const std::string good = dir + "/good.bin", other = dir + "/other.bin";
  first.writeCheckpoint(good);
  World resumed = World::readCheckpoint(good);
  resumed.advanceTo(0.04);
  CHECK(resumed.particles().size() == straight.particles().size());
  CHECK(resumed.stateHash() == straight.stateHash());
  // The same state under a scene whose disks are twice as thick (twice the mass): the grains'
  // 1/m are not that body's, which is what a checkpoint of disks with a sphere's mass looks like.
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const auto at = bytes.find("thickness = 1.0");
  REQUIRE(at != std::string::npos);
  bytes.replace(at, 15, "thickness = 2.0");
  { std::ofstream(other, std::ios::binary) << bytes; }
  CHECK_THROWS_WITH(World::readCheckpoint(other),
                    Catch::Contains(other) && Catch::Contains("sphere's mass") && Catch::Contains("disk 2 m thick"));
}

TEST_CASE("checkpoint reader refuses files that are not checkpoints", "[checkpoint]") {
  std::string dir = dem::test::scratchDir("checkpoint-bad");
  std::string path = dir + "/not.bin";
  { std::ofstream(path) << "hello, this is not a dem checkpoint"; }
  CHECK_THROWS_WITH(World::readCheckpoint(path), Catch::Contains(path) && Catch::Contains("magic"));
  CHECK_THROWS_WITH(World::readCheckpoint(dir + "/missing.bin"), Catch::Contains("missing.bin"));
  // A checkpoint of another format version (here: the last magic byte changed) is refused by
  // name, not read as garbage.
  World w(parseScene(sourceFile("assets/scenes/dryer_small.toml"), "dryer_small"));
  std::string good = dir + "/good.bin", old = dir + "/old.bin";
  w.writeCheckpoint(good);
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  REQUIRE(bytes.size() > 8);
  bytes[7] = static_cast<char>(bytes[7] - 1);
  { std::ofstream(old, std::ios::binary) << bytes; }
  CHECK_THROWS_WITH(World::readCheckpoint(old), Catch::Contains(old) && Catch::Contains("another version"));
  CHECK_NOTHROW(World::readCheckpoint(good));
}

TEST_CASE("small scenes use fewer threads: one per three chunks of 1024 grains", "[threads]") {
  CHECK(threadsFor(0, 4) == 1);
  CHECK(threadsFor(4500, 2) == 1);  // the dryer: a second thread cost more than it gained
  CHECK(threadsFor(6144, 2) == 2);
  CHECK(threadsFor(10000, 16) == 3);
  CHECK(threadsFor(50000, 16) == 16);
  CHECK(threadsFor(200000, 1) == 1);
  CHECK(threadsFor(200000, 0) == 1);  // never below one
}

TEST_CASE("golden state hash: 1 and 2 threads give the same state", "[threads]") {
  for (double mu : {0.0, 0.5}) {
    PackingOptions po;
    po.particles = 6000;  // 6 chunks: two threads used (threadsFor; REQUIRE below)
    po.friction = mu;
    std::uint64_t hash[2];
    for (int t = 1; t <= 2; ++t) {
      World w(packingScene(po));
      w.setThreads(t);
      REQUIRE(w.threadsUsed() == t);
      for (int k = 0; k < 600; ++k) w.step();
      hash[t - 1] = w.stateHash();
    }
    INFO("friction " << mu);
    CHECK(hash[0] == hash[1]);
  }
}

TEST_CASE("2D disks stay in the plane", "[effects]") {
  World w(parseScene(R"(
[simulation]
dimension = 2
[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[wall]]
name = "pipe"
type = "prism"
vertices = [[0.05, 0.03], [0.07, 0.05], [0.05, 0.07], [0.03, 0.05]]
[[emitter]]
min = [0, 0.1, -1]
max = [0.1, 0.2, 1]
radius = 0.005
)",
                     "disks"));
  CHECK(w.effects().has(Effect::Planar2D));
  w.advanceTo(0.1);
  const Particles& p = w.particles();
  REQUIRE(p.size() > 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    CHECK(p.pz(i) == 0.0);
    CHECK(p.vz[i] == 0.0);
  }
}

TEST_CASE("dryer: fills in coloured batches, releases, and grains leave through the outlet", "[scene]") {
  World w(parseScene(sourceFile("assets/scenes/dryer_small.toml"), "dryer_small"));
  CHECK(w.batchCount() == 2);
  w.advanceTo(0.3);
  const Particles& p = w.particles();
  std::set<int> tags(p.tag.begin(), p.tag.begin() + static_cast<std::ptrdiff_t>(p.size()));
  CHECK(tags == std::set<int>{0, 1});
  CHECK(p.size() == 300);  // the metering bottom carries them: none is deleted
  REQUIRE_FALSE(w.exits().empty());
  for (const ExitRecord& e : w.exits()) CHECK(e.time > 0.2);  // only after the release
  // The bottom moved down at 0.1 m/s from t = 0.2 s.
  const Wall* bottom = nullptr;
  for (const Wall& wall : w.walls())
    if (wall.name == "bottom") bottom = &wall;
  REQUIRE(bottom);
  CHECK(bottom->displacement.y() == Approx(-0.1 * 0.1).margin(1e-5));
  // Nothing escaped sideways or through a pipe: every grain is inside the chamber.
  for (std::size_t i = 0; i < p.size(); ++i) {
    CHECK(p.px(i) > 0.0);
    CHECK(p.px(i) < 0.3198);
    CHECK(p.pz(i) > 0.0);
    CHECK(p.pz(i) < 0.04);
  }
}

TEST_CASE("a grain jumping past two skins in one step stops the run: it could leave the position frame",
          "[physics][input]") {
  // Skin 0.2 d = 2 mm; 1000 m/s moves 5 mm in a 5e-6 s step. The fixed-point frame has room for
  // two skins past the build's positions, so the step is refused as non-finite, not wrapped.
  const std::string scene = R"(
[simulation]
gravity = [0, 0, 0]
dt = 5e-6
[[particle]]
position = [0, 0, 0]
velocity = [1000, 0, 0]
radius = 0.005
[[particle]]
position = [0.5, 0, 0]
radius = 0.005
)";
  World w(parseScene(scene, "jump"));
  CHECK(any(w.step(), StepStatus::NonFinite));
  CHECK_THROWS_WITH(World(parseScene(scene, "jump")).advanceTo(1e-4), Catch::Contains("two skins"));
  // 100 m/s (0.5 mm a step) is a fast grain, not an explosion: it runs, rebuilding as it goes.
  World slow(parseScene(std::regex_replace(scene, std::regex("1000, 0, 0"), "100, 0, 0"), "fast"));
  CHECK_NOTHROW(slow.advanceTo(2e-4));
  CHECK(slow.rebuilds() > 3);
  const Particles& p = slow.particles();
  const std::size_t fast = p.id[0] == 0 ? 0 : 1;  // the storage order is the sort's
  CHECK(std::abs(p.px(fast) - 0.02) < 1e-9);      // 100 m/s for 2e-4 s
}
