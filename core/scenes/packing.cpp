#include "core/scenes/packing.hpp"

#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/scenes/scene_file.hpp"

namespace dem {

std::string packingSceneText(const PackingOptions& o) {
  if (o.particles < 1) throw Error("packing: --n must be >= 1");
  double d = o.diameter;
  bool three = o.dimension == Dimension::Three;
  // A wide, shallow fcc bed with its 12 neighbours touching: gravity only compresses it
  // elastically, so it is settled after ~0.01 s (kinetic energy 5e-11 J for 2000 grains) with
  // ~4.7 contacts per grain, walls included. Loose lattices were tried first: a tall cubic column
  // (2 % gaps) was still falling after 0.1 s (0.03 contacts per grain), and gapped bcc or fcc
  // beds rearranged for > 0.1 s (frictionless grains wedge their layers apart). (A tall loose cubic column took > 0.1 s
  // and the benchmark then timed grains in free fall: 0.03 contacts per grain at 50k, measured.)
  double n = static_cast<double>(o.particles);
  constexpr double kLayers = 16.0;
  double near = d;
  double pitch = near;
  double rise = three ? near / std::sqrt(2.0) : near * std::sqrt(3.0) / 2.0;
  int side = three ? std::max(2, static_cast<int>(std::ceil(std::sqrt(n / kLayers))))
                   : std::max(2, static_cast<int>(std::ceil(n / kLayers)));
  double width = (side + 0.5) * pitch + d * (1.0 + 1e-6);  // the outer sites touch the walls
  double perLayer = three ? double(side) * side : side;
  int layers = static_cast<int>(std::ceil(n / perLayer));
  double height = (layers + 2) * rise + d;  // room to spare: per_batch caps the count
  double depth = three ? width : d;
  return fmt::format(
      R"(# Benchmark packing: {n} grains, paper Table 1 stiffness, friction {mu}.
name = "packing"
[simulation]
dimension = {dim}
dt = {dt}
until = 0.1
{history}[grain]
density = 1000.0
kn = 5.5e5
ks = 5.5e5
restitution = {e}
friction = {mu}
{rolling}[walls]
kn = 3e6
ks = 3e6
restitution = {e}
friction = {mu}
{rolling}[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[wall]]
name = "left"
type = "plane"
point = [0, 0, 0]
normal = [1, 0, 0]
[[wall]]
name = "right"
type = "plane"
point = [{w}, 0, 0]
normal = [-1, 0, 0]
{zwalls}
[[emitter]]
min = [0, 0, 0]
max = [{w}, {h}, {depth}]
radius = {r}
per_batch = {n}
lattice = "fcc"
spacing = 1.0
jitter = 0.0
)",
      fmt::arg("n", o.particles), fmt::arg("mu", o.friction), fmt::arg("dim", three ? 3 : 2),
      // Written only when set: the text of the packings without it stays as it was.
      fmt::arg("rolling",
               o.rollingFriction > 0.0 ? fmt::format("rolling_friction = {}\n", o.rollingFriction) : std::string()),
      fmt::arg("history", o.frictionHistory ? std::string() : "friction_history = \"none\"\n"), fmt::arg("dt", o.dt),
      fmt::arg("e", o.restitution), fmt::arg("w", width), fmt::arg("h", height), fmt::arg("depth", depth),
      fmt::arg("r", 0.5 * d),
      fmt::arg("zwalls", three ? fmt::format(R"([[wall]]
name = "front"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
[[wall]]
name = "back"
type = "plane"
point = [0, 0, {}]
normal = [0, 0, -1]
)",
                                             depth)
                               : std::string()));
}

SceneSpec packingScene(const PackingOptions& o) { return parseScene(packingSceneText(o), "<packing>"); }

}  // namespace dem
