#include "core/scenes/packing.hpp"

#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/scenes/scene_file.hpp"

namespace dem {

std::string packingSceneText(const PackingOptions& o) {
  if (o.particles < 1) throw Error("packing: --n must be >= 1");
  double d = o.diameter, pitch = 1.05 * d;
  bool three = o.dimension == Dimension::Three;
  // Lattice columns per side of the square base; the height fits the rest with room to spare.
  double n = static_cast<double>(o.particles);
  int side = three ? std::max(2, static_cast<int>(std::ceil(std::cbrt(n / 2.0)))) : std::max(2, static_cast<int>(std::ceil(std::sqrt(n / 2.0))));
  double width = side * pitch + 0.02 * d;
  double perLayer = three ? double(side) * side : side;
  int layers = static_cast<int>(std::ceil(n / perLayer));
  double height = (layers + 2) * pitch + d;  // room to spare: per_batch caps the count
  double depth = three ? width : d;
  return fmt::format(R"(# Benchmark packing: {n} grains, paper Table 1 stiffness, friction {mu}.
name = "packing"
[simulation]
dimension = {dim}
dt = {dt}
until = 0.1
[grain]
density = 1000.0
kn = 5.5e5
ks = 5.5e5
restitution = {e}
friction = {mu}
[walls]
kn = 3e6
ks = 3e6
restitution = {e}
friction = {mu}
[[wall]]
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
spacing = 1.05
jitter = 0.02
)",
                     fmt::arg("n", o.particles), fmt::arg("mu", o.friction), fmt::arg("dim", three ? 3 : 2),
                     fmt::arg("dt", o.dt), fmt::arg("e", o.restitution), fmt::arg("w", width), fmt::arg("h", height),
                     fmt::arg("depth", depth), fmt::arg("r", 0.5 * d),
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
)", depth) : std::string()));
}

SceneSpec packingScene(const PackingOptions& o) { return parseScene(packingSceneText(o), "<packing>"); }

}  // namespace dem
