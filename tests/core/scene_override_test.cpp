// Scene field overrides (--set KEY=VALUE) and the pieces of a sweep: value lists, the
// product of the axes, CSV cells and the measures.json reader.
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/scenes/sweep.hpp"
#include "core/world.hpp"

namespace {

const char* kScene = R"(name = "two"
[simulation]
until = 0.01
[grain]
friction = 0.1   # a comment the serialised text drops
[[wall]]
name = "left"
type = "plane"
point = [0, 0, 0]
normal = [1, 0, 0]
[[wall]]
name = "right"
type = "plane"
point = [0.1, 0, 0]
normal = [-1, 0, 0]
[[emitter]]
min = [0, 0, 0]
max = [0.05, 0.05, 0.05]
radius = 0.005
[[emitter]]
min = [0, 0.1, 0]
max = [0.05, 0.15, 0.05]
radius = 0.005
)";

std::vector<dem::FieldOverride> overrides(const std::vector<std::string>& sets) {
  std::vector<dem::FieldOverride> out;
  for (const std::string& s : sets) out.push_back(dem::parseFieldOverride(s));
  return out;
}

dem::SceneSpec with(const std::vector<std::string>& sets) { return dem::parseScene(kScene, "s.toml", overrides(sets)); }

// The message of the error `sets` raise ("" when they pass).
std::string refusal(const std::vector<std::string>& sets) {
  try {
    with(sets);
  } catch (const dem::Error& e) { return e.what(); }
  return "";
}

}  // namespace

TEST_CASE("scene overrides (--set) change the parsed scene", "[scene][set]") {
  CHECK(with({"grain.friction=0.3"}).grain.friction == 0.3);
  CHECK(with({"simulation.dimension=2"}).simulation.dimension == dem::Dimension::Two);
  CHECK(with({"simulation.gravity=[0, -5, 0]"}).simulation.gravity.y() == -5.0);
  CHECK(with({"name=other"}).name == "other");
  // A later override of the same field wins.
  CHECK(with({"grain.friction=0.3", "grain.friction=0.2"}).grain.friction == 0.2);
  // A table the scene lacks is created.
  dem::SceneSpec outlet = with({"outlet.y=-0.01"});
  CHECK(outlet.outlet.enabled);
  CHECK(outlet.outlet.y == -0.01);
  // Arrays of tables: every one, one by index, one by name.
  dem::SceneSpec all = with({"emitter.radius=0.004"});
  CHECK(all.emitters.at(0).radius == 0.004);
  CHECK(all.emitters.at(1).radius == 0.004);
  dem::SceneSpec second = with({"emitter.1.radius=0.003"});
  CHECK(second.emitters.at(0).radius == 0.005);
  CHECK(second.emitters.at(1).radius == 0.003);
  dem::SceneSpec right = with({"wall.right.friction=0.4"});
  CHECK(right.walls.at(0).material.friction == 0.0);
  CHECK(right.walls.at(1).material.friction == 0.4);
  // A bare word is a string; a quoted one too.
  CHECK(with({"grain.model=hertz_mindlin", "grain.young_modulus=1e7"}).grain.model == dem::ContactModel::HertzMindlin);
  CHECK(with({"grain.model=\"linear\""}).grain.model == dem::ContactModel::Linear);
  // The spec keeps the overridden text (the checkpoint's), and it parses to the same scene.
  dem::SceneSpec s = with({"grain.friction=0.3"});
  CHECK(dem::parseScene(s.source, "again").grain.friction == 0.3);
  CHECK(s.source.find("a comment") == std::string::npos);
  // No overrides: the text as it was, byte for byte; booleans and strings come out as TOML.
  CHECK(dem::overrideScene(kScene, {}, "s.toml") == kScene);
  const std::string text = dem::overrideScene("[x]\n", overrides({"x.flag=true", "x.word=plain"}), "s.toml");
  CHECK(text.find("flag = true") != std::string::npos);
  CHECK(text.find("word = 'plain'") != std::string::npos);
}

TEST_CASE("the serialised text of every asset scene builds the same world", "[scene][set]") {
  // An override that changes nothing still rewrites the whole text: tables, arrays of tables,
  // floats, strings and presets must all read back the same.
  for (const auto& e : std::filesystem::directory_iterator(std::string(DEM_SOURCE_DIR) + "/assets/scenes")) {
    if (e.path().extension() != ".toml") continue;
    const std::string path = e.path().string(), text = dem::readSceneText(path);
    INFO(path);
    dem::SceneSpec plain = dem::parseScene(text, path);
    dem::SceneSpec rewritten = dem::parseScene(text, path, {{"name", "\"" + plain.name + "\""}});
    CHECK(rewritten.source != text);
    plain.simulation.threads = rewritten.simulation.threads = 1;
    dem::World a(std::move(plain)), b(std::move(rewritten));
    for (int k = 0; k < 20; ++k) {
      a.step();
      b.step();
    }
    CHECK(a.particles().size() == b.particles().size());
    CHECK(a.walls().size() == b.walls().size());
    CHECK(a.timeStep().dt == b.timeStep().dt);
    CHECK(a.stateHash() == b.stateHash());
  }
}

TEST_CASE("scene override refusals name the option, the key, the value and the cause", "[scene][set]") {
  CHECK(refusal({"wall.pipes.gap=0.05"}) ==
        "--set wall.pipes.gap=0.05: no [[wall]] named 'pipes' (walls: left, right)");
  CHECK(refusal({"emitter.3.radius=0.004"}) == "--set emitter.3.radius=0.004: the scene has 2 [[emitter]]");
  CHECK(refusal({"particle.radius=0.004"}) == "--set particle.radius=0.004: the scene has no [[particle]]");
  CHECK(refusal({"emitter.1=0.004"}).find("emitter.1 names a whole [[emitter]]") != std::string::npos);
  CHECK(refusal({"grain.friction.x=1"}) == "--set grain.friction.x=1: grain.friction is a number, not a table");
  CHECK(refusal({"simulation.gravity=[0, -9.81"}).find("--set simulation.gravity=[0, -9.81: not a TOML value") == 0);
  // The parser's own checks, with the override that caused them.
  CHECK(refusal({"grain.frcition=0.3"}) == "s.toml: grain.frcition: unknown field (from --set grain.frcition=0.3)");
  CHECK(refusal({"emitter.radius=-1"}) ==
        "s.toml: emitter[0].radius: must be > 0, got -1 (from --set emitter.radius=-1)");
  CHECK(refusal({"simulation.dimension=4"}) ==
        "s.toml: simulation.dimension: must be 2 or 3, got 4 (from --set simulation.dimension=4)");
  CHECK(refusal({"simulation.rebalance_above=-0.1"}) ==
        "s.toml: simulation.rebalance_above: must be a share >= 0 (0.05: 5 % over the mean), got -0.1 (from --set "
        "simulation.rebalance_above=-0.1)");
  CHECK(with({"simulation.rebalance_above=0.2"}).simulation.rebalanceAbove == 0.2);
  auto bad = [](const std::string& arg) {
    try {
      dem::parseFieldOverride(arg);
    } catch (const dem::Error& e) { return std::string(e.what()); }
    return std::string();
  };
  CHECK(bad("grain.friction") == "--set grain.friction: expected KEY=VALUE");
  CHECK(bad("grain..friction=1").find("--set grain..friction=1: KEY must be dotted names") == 0);
  CHECK(bad("grain.friction=").find("--set grain.friction=: no value") == 0);
}

TEST_CASE("sweep axes: values split at top-level commas, the product in a fixed order", "[scene][sweep]") {
  using V = std::vector<std::string>;
  CHECK(dem::splitTopLevel("[0,-9.81,0],[0,-5,0]") == V{"[0,-9.81,0]", "[0,-5,0]"});
  CHECK(dem::splitTopLevel(" 0.1 , 0.2") == V{"0.1", "0.2"});
  CHECK(dem::splitTopLevel(R"("a,b",'c,d',{x = 1, y = 2})") == V{R"("a,b")", "'c,d'", "{x = 1, y = 2}"});
  auto bad = [](const std::string& arg) {
    try {
      dem::parseSweepAxis(arg);
    } catch (const dem::Error& e) { return std::string(e.what()); }
    return std::string();
  };
  CHECK(bad("grain.friction") == "--set grain.friction: expected KEY=V1,V2,...");
  CHECK(bad("grain.friction=") == "--set grain.friction=: no values after '='");
  CHECK(bad("grain.friction=0.1,,0.2") == "--set grain.friction=0.1,,0.2: value 2 of 3 is empty");
  CHECK(bad("grain.friction=0.1,0.1") == "--set grain.friction=0.1,0.1: the value '0.1' is given twice");

  dem::SweepPlan plan({dem::parseSweepAxis("grain.friction=0.1,0.3"),
                       dem::parseSweepAxis("emitter.radius=0.004,0.005,0.006"), dem::seedAxis(1)});
  REQUIRE(plan.size() == 6);
  CHECK(plan.values(0) == V{"0.1", "0.004", "0"});
  CHECK(plan.values(1) == V{"0.1", "0.005", "0"});
  CHECK(plan.values(3) == V{"0.3", "0.004", "0"});
  CHECK(plan.label(5) == "grain.friction=0.3 emitter.radius=0.006 seed=0");
  CHECK(plan.overrides(5).at(2).key == "simulation.seed");
  CHECK(plan.columns() == V{"grain.friction", "emitter.radius", "seed", "status", "blocked", "flow_rate_grains_per_s",
                            "residence_mean_s", "residence_spread_s", "fifo_index", "lacey_final", "grains_placed",
                            "grains_exited", "wall_s"});
  CHECK_THROWS_WITH(
      dem::SweepPlan({dem::parseSweepAxis("grain.friction=0.1"), dem::parseSweepAxis("grain.friction=0.2")}),
      "--set grain.friction: the field is swept twice");
}

TEST_CASE("sweep tables: CSV cells read back, measures.json keys are read by name", "[scene][sweep]") {
  const std::vector<std::string> cells = {"0.3", "[0,-9.81,0]", "say \"hi\"", "", "failed: exit 1"};
  CHECK(dem::csvRow(cells) == R"(0.3,"[0,-9.81,0]","say ""hi""",,failed: exit 1)");
  CHECK(dem::csvSplit(dem::csvRow(cells)) == cells);
  CHECK(dem::csvSplit("a,b\r") == std::vector<std::string>{"a", "b"});

  auto m = dem::flatJsonNumbers(R"({"grains_placed": 40, "blocked": 0, "fifo_index": null, "name": "x, \"y\"",
    "nested": {"a": [1, {"b": "}"}]}, "lacey_final": 2.5e-1, "ok": true})",
                                "measures.json");
  CHECK(m.at("grains_placed") == "40");
  CHECK(m.at("blocked") == "0");
  CHECK(m.at("fifo_index").empty());
  CHECK(m.at("lacey_final") == "2.5e-1");
  CHECK(m.at("ok") == "1");
  CHECK(m.count("name") == 0);
  CHECK(m.count("nested") == 0);
  CHECK(dem::flatJsonNumbers("{}", "m").empty());
  CHECK_THROWS_WITH(dem::flatJsonNumbers(R"({"a": 1 "b": 2})", "m.json"),
                    Catch::Contains("m.json: not a flat JSON object"));
  CHECK_THROWS_WITH(dem::flatJsonNumbers(R"({"a": x1})", "m.json"), Catch::Contains("expected a number"));
}
