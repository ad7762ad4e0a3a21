#include "core/scenes/scene_file.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <span>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/error.hpp"
#include "core/geometry/triangle_mesh.hpp"
#include "core/io/files.hpp"
#include "core/scenes/fidelity.hpp"

namespace dem {

namespace {

// A view of one TOML table that remembers its dotted path for messages.
class Fields {
 public:
  Fields(const toml::table& t, std::string path, const std::string& origin)
      : t_(t), path_(std::move(path)), origin_(origin) {}

  std::string name(std::string_view key) const {
    return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
  }
  [[noreturn]] void fail(std::string_view key, const std::string& what) const {
    throw Error(fmt::format("{}: {}: {}", origin_, name(key), what));
  }
  bool has(std::string_view key) const { return t_.contains(key); }

  // Refuses keys that are not in `allowed` (typos must not pass silently).
  void only(std::initializer_list<std::string_view> allowed) const {
    for (auto&& [k, v] : t_) {
      bool ok = false;
      for (std::string_view a : allowed) ok = ok || k.str() == a;
      if (!ok) fail(k.str(), "unknown field");
    }
  }

  double number(std::string_view key, double fallback) const {
    const toml::node* n = t_.get(key);
    if (!n) return fallback;
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
      if (!std::isfinite(*v)) fail(key, fmt::format("must be finite, got {}", *v));
      return *v;
    }
    fail(key, "must be a number");
  }
  double positive(std::string_view key, double fallback) const {
    double v = number(key, fallback);
    if (!(v > 0.0)) fail(key, fmt::format("must be > 0, got {}", v));
    return v;
  }
  double nonNegative(std::string_view key, double fallback) const {
    double v = number(key, fallback);
    if (!(v >= 0.0)) fail(key, fmt::format("must be >= 0, got {}", v));
    return v;
  }
  int integer(std::string_view key, int fallback) const {
    const toml::node* n = t_.get(key);
    if (!n) return fallback;
    if (!n->is_integer()) fail(key, "must be an integer");
    const std::int64_t v = *n->value<std::int64_t>();
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      fail(key, fmt::format("{} is out of range", v));
    return static_cast<int>(v);
  }
  bool boolean(std::string_view key, bool fallback) const {
    const toml::node* n = t_.get(key);
    if (!n) return fallback;
    if (!n->is_boolean()) fail(key, "must be true or false");
    return *n->value<bool>();
  }
  // A non-negative integer of up to 63 bits (TOML's integers are signed 64-bit).
  std::uint64_t natural(std::string_view key, std::uint64_t fallback) const {
    const toml::node* n = t_.get(key);
    if (!n) return fallback;
    if (!n->is_integer()) fail(key, "must be a non-negative integer");
    const std::int64_t v = *n->value<std::int64_t>();
    if (v < 0) fail(key, fmt::format("must be >= 0, got {}", v));
    return static_cast<std::uint64_t>(v);
  }
  std::string string(std::string_view key, const std::string& fallback) const {
    const toml::node* n = t_.get(key);
    if (!n) return fallback;
    if (!n->is_string()) fail(key, "must be a string");
    return *n->value<std::string>();
  }
  std::vector<double> numbers(std::string_view key, std::size_t count) const {
    const toml::node* n = t_.get(key);
    if (!n) fail(key, "is required");
    const toml::array* a = n->as_array();
    if (!a || a->size() != count) fail(key, fmt::format("must be an array of {} numbers", count));
    std::vector<double> out;
    for (const toml::node& e : *a) {
      auto v = e.value<double>();
      if (!v || !std::isfinite(*v)) fail(key, fmt::format("must be an array of {} finite numbers", count));
      out.push_back(*v);
    }
    return out;
  }
  // A non-empty array of finite numbers of any length.
  std::vector<double> list(std::string_view key) const {
    const toml::node* n = t_.get(key);
    if (!n) fail(key, "is required");
    const toml::array* a = n->as_array();
    if (!a || a->empty()) fail(key, "must be a non-empty array of numbers");
    std::vector<double> out;
    for (const toml::node& e : *a) {
      auto v = e.value<double>();
      if (!v || !std::isfinite(*v)) fail(key, "must be an array of finite numbers");
      out.push_back(*v);
    }
    return out;
  }
  Eigen::Vector3d vec3(std::string_view key, const Eigen::Vector3d& fallback) const {
    if (!has(key)) return fallback;
    auto v = numbers(key, 3);
    return {v[0], v[1], v[2]};
  }
  Eigen::Vector3d vec3(std::string_view key) const {
    auto v = numbers(key, 3);
    return {v[0], v[1], v[2]};
  }
  Fields sub(std::string_view key) const {
    const toml::node* n = t_.get(key);
    static const toml::table kEmpty;
    if (!n) return {kEmpty, name(key), origin_};
    if (!n->is_table()) fail(key, "must be a table");
    return {*n->as_table(), name(key), origin_};
  }
  const toml::table& table() const { return t_; }
  const std::string& origin() const { return origin_; }

 private:
  const toml::table& t_;
  std::string path_;
  const std::string& origin_;
};

// Tables of an array of tables ([[wall]], [[emitter]]).
std::vector<Fields> tablesOf(const Fields& root, std::string_view key) {
  std::vector<Fields> out;
  const toml::node* n = root.table().get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) root.fail(key, "must be an array of tables ([[" + std::string(key) + "]])");
  for (std::size_t k = 0; k < a->size(); ++k) {
    const toml::table* t = (*a)[k].as_table();
    if (!t) root.fail(key, "must be an array of tables");
    out.emplace_back(*t, fmt::format("{}[{}]", key, k), root.origin());
  }
  return out;
}

WallMaterial wallMaterial(const Fields& f, const WallDefaults& d) {
  WallMaterial m;
  m.hertzMindlin = (f.has("model") ? parseContactModel(f.string("model", ""), f.name("model")) : d.model) ==
                   ContactModel::HertzMindlin;
  m.youngModulus = f.nonNegative("young_modulus", d.youngModulus);
  m.poissonRatio = f.number("poisson_ratio", d.poissonRatio);
  m.kn = f.positive("kn", d.kn);
  m.ks = f.nonNegative("ks", d.ks);
  m.damping = f.nonNegative("damping", d.muN);
  m.restitution = f.has("restitution") ? f.number("restitution", 1.0) : d.restitution;
  if (f.has("restitution") && !(m.restitution > 0.0 && m.restitution <= 1.0))
    f.fail("restitution", fmt::format("must be in (0, 1], got {}", m.restitution));
  m.friction = f.nonNegative("friction", d.friction);
  m.rollingFriction = f.nonNegative("rolling_friction", d.rollingFriction);
  return m;
}

std::pair<double, double> zRange(const Fields& f) {
  if (!f.has("z")) return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  auto z = f.numbers("z", 2);
  if (!(z[1] > z[0])) f.fail("z", fmt::format("must be [z0, z1] with z1 > z0, got [{}, {}]", z[0], z[1]));
  return {z[0], z[1]};
}

// A lozenge (square turned 45 degrees) of half-diagonal a centred at (cx, cy), counter-clockwise.
std::vector<Eigen::Vector2d> lozenge(double cx, double cy, double a) {
  return {{cx, cy - a}, {cx + a, cy}, {cx, cy + a}, {cx - a, cy}};
}

// Clips a convex polygon to x0 <= x <= x1 (Sutherland-Hodgman against two lines; stays convex).
std::vector<Eigen::Vector2d> clipX(const std::vector<Eigen::Vector2d>& poly, double x0, double x1) {
  auto clip = [](const std::vector<Eigen::Vector2d>& in, double bound, double side) {
    std::vector<Eigen::Vector2d> out;
    for (std::size_t k = 0; k < in.size(); ++k) {
      const Eigen::Vector2d& a = in[k];
      const Eigen::Vector2d& b = in[(k + 1) % in.size()];
      bool ina = side * (a.x() - bound) >= 0.0, inb = side * (b.x() - bound) >= 0.0;
      if (ina) out.push_back(a);
      if (ina != inb) {
        double t = (bound - a.x()) / (b.x() - a.x());
        out.emplace_back(bound, a.y() + t * (b.y() - a.y()));
      }
    }
    // Drop repeated vertices (a vertex lying on the bound).
    std::vector<Eigen::Vector2d> unique;
    for (const Eigen::Vector2d& v : out)
      if (unique.empty() || (v - unique.back()).norm() > 1e-12) unique.push_back(v);
    if (unique.size() > 1 && (unique.front() - unique.back()).norm() <= 1e-12) unique.pop_back();
    return unique;
  };
  return clip(clip(poly, x0, 1.0), x1, -1.0);
}

// Walls a scene may hold. A step tests each grain against the walls near it, and the arrays'
// rows x columns from a slip of the keyboard (10^5 x 10^5) would build for hours before the run
// began; the shipped scenes hold at most a few dozen.
constexpr double kMaxWalls = 10000;

// Refuses an array that would take the scene past kMaxWalls, naming `key` and the count.
void checkWallCount(const Fields& f, std::string_view key, double adding, std::size_t have, const char* what) {
  if (!(static_cast<double>(have) + adding <= kMaxWalls))
    f.fail(key, fmt::format("makes {:.0f} {}{}, and a scene holds at most {:.0f} walls", adding, what,
                            have > 0 ? fmt::format(" after {} walls", have) : std::string(), kMaxWalls));
}

void parseWall(const Fields& f, const WallDefaults& defaults, std::vector<Wall>& walls) {
  std::string type = f.string("type", "");
  Wall w;
  w.name = f.string("name", fmt::format("wall{}", walls.size()));
  w.material = wallMaterial(f, defaults);
  w.velocity = f.vec3("velocity", Eigen::Vector3d::Zero());
  // A turn about the pivot (the pivot moves with the wall); its default depends on the shape
  // (wallPivot), resolved where the wall is built.
  w.angularVelocity = f.vec3("angular_velocity", Eigen::Vector3d::Zero());
  if (f.has("pivot")) w.pivot = f.vec3("pivot");
  if (f.has("inside") && type != "cylinder" && type != "mesh")
    f.fail("inside", fmt::format("applies to cylinders and meshes only (grains inside the shape), not to a {}",
                                 type.empty() ? "wall without type" : type));
  const std::initializer_list<std::string_view> kCommon = {"type",
                                                           "name",
                                                           "kn",
                                                           "ks",
                                                           "damping",
                                                           "restitution",
                                                           "friction",
                                                           "velocity",
                                                           "angular_velocity",
                                                           "pivot",
                                                           "model",
                                                           "young_modulus",
                                                           "poisson_ratio",
                                                           "rolling_friction"};
  auto allow = [&](std::initializer_list<std::string_view> extra) {
    std::vector<std::string_view> all(kCommon);
    all.insert(all.end(), extra.begin(), extra.end());
    for (auto&& [k, v] : f.table())
      if (std::find(all.begin(), all.end(), k.str()) == all.end())
        f.fail(k.str(), fmt::format("unknown field for a {}", type));
  };
  if (type == "plane") {
    allow({"point", "normal", "u", "half_size"});
    Plane p;
    p.point = f.vec3("point");
    p.normal = f.vec3("normal");
    if (p.normal.norm() <= 0.0) f.fail("normal", "must be non-zero");
    p.normal.normalize();
    p.u = f.vec3("u", p.normal.unitOrthogonal());
    if (f.has("half_size")) {
      auto h = f.numbers("half_size", 2);
      if (!(h[0] > 0.0 && h[1] > 0.0)) f.fail("half_size", fmt::format("must be > 0, got [{}, {}]", h[0], h[1]));
      p.halfU = h[0];
      p.halfV = h[1];
    }
    w.shape = p;
    walls.push_back(w);
  } else if (type == "box") {
    allow({"min", "max"});
    Eigen::Vector3d lo = f.vec3("min"), hi = f.vec3("max");
    for (int a = 0; a < 3; ++a)
      if (!(hi[a] > lo[a])) f.fail("max", fmt::format("max[{}] = {} must exceed min[{}] = {}", a, hi[a], a, lo[a]));
    w.shape = Prism{{{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}}, lo.z(), hi.z()};
    walls.push_back(w);
  } else if (type == "prism") {
    allow({"vertices", "z"});
    const toml::node* n = f.table().get("vertices");
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || a->size() < 3) f.fail("vertices", "must be an array of >= 3 [x, y] pairs");
    Prism pr;
    for (const toml::node& v : *a) {
      const toml::array* xy = v.as_array();
      if (!xy || xy->size() != 2 || !(*xy)[0].value<double>() || !(*xy)[1].value<double>())
        f.fail("vertices", "each vertex must be [x, y]");
      pr.polygon.emplace_back(*(*xy)[0].value<double>(), *(*xy)[1].value<double>());
    }
    std::tie(pr.z0, pr.z1) = zRange(f);
    w.shape = pr;
    walls.push_back(w);
  } else if (type == "cylinder") {
    allow({"a", "b", "radius", "inside"});
    Cylinder c;
    c.a = f.vec3("a");
    c.b = f.vec3("b");
    c.radius = f.positive("radius", 0.0);
    c.inside = f.boolean("inside", false);
    w.shape = c;
    walls.push_back(w);
  } else if (type == "mesh") {
    // An STL surface (parseScene made `file` absolute), split at its sharp concave creases into
    // parts that share the wall's name and fields (docs/MODEL.md, "Mesh walls").
    allow({"file", "scale", "offset", "inside", "crease_angle"});
    const std::string file = f.string("file", "");
    if (file.empty()) f.fail("file", "is required (an ASCII or binary STL file)");
    const double scale = f.positive("scale", 1.0);
    const Eigen::Vector3d offset = f.vec3("offset", Eigen::Vector3d::Zero());
    const double crease = f.number("crease_angle", 30.0);
    if (!(crease >= 0.0 && crease <= 180.0))
      f.fail("crease_angle", fmt::format("must be in [0, 180] degrees, got {}", crease));
    std::shared_ptr<const TriangleMesh> mesh;
    try {
      mesh = std::make_shared<const TriangleMesh>(readStl(file, scale, offset, f.boolean("inside", false)));
    } catch (const Error& e) { f.fail("file", e.what()); }
    for (std::vector<std::uint32_t>& part : meshParts(*mesh, crease * std::numbers::pi / 180.0)) {
      w.shape = Mesh{mesh, std::move(part)};
      walls.push_back(w);
    }
  } else if (type == "lozenge_array") {
    // Staggered rows of lozenge pipes. Diagonal neighbours face each other across the gap L:
    // horizontal pitch p = 2a + sqrt(2) L, row spacing p / 2, odd rows shifted by p / 2.
    allow({"origin", "half_diagonal", "gap", "rows", "columns", "z", "clip_x"});
    auto o = f.numbers("origin", 2);
    double a = f.positive("half_diagonal", 0.0);
    double gap = f.positive("gap", 0.0);
    int rows = f.integer("rows", 1), cols = f.integer("columns", 1);
    if (rows < 1) f.fail("rows", fmt::format("must be >= 1, got {}", rows));
    if (cols < 1) f.fail("columns", fmt::format("must be >= 1, got {}", cols));
    // Even rows hold `columns` pipes, odd ones columns + 1 (a few may be clipped away below).
    // In doubles: rows + 1 overflows an int at its largest.
    const double evenRows = std::ceil(rows / 2.0), oddRows = std::floor(rows / 2.0);
    checkWallCount(f, "rows", evenRows * cols + oddRows * (cols + 1.0), walls.size(), "pipes");
    auto [z0, z1] = zRange(f);
    double pitch = 2.0 * a + std::numbers::sqrt2 * gap;
    // Pipes cut by the side walls become half lozenges (triangles), as in the paper's dryer.
    double cx0 = -std::numeric_limits<double>::infinity(), cx1 = std::numeric_limits<double>::infinity();
    if (f.has("clip_x")) {
      auto c = f.numbers("clip_x", 2);
      if (!(c[1] > c[0])) f.fail("clip_x", fmt::format("must be [x0, x1] with x1 > x0, got [{}, {}]", c[0], c[1]));
      cx0 = c[0];
      cx1 = c[1];
    }
    for (int r = 0; r < rows; ++r) {
      int n = r % 2 == 0 ? cols : cols + 1;
      double shift = r % 2 == 0 ? 0.5 * pitch : 0.0;
      for (int c = 0; c < n; ++c) {
        Wall pipe = w;
        pipe.name = fmt::format("{}[{},{}]", w.name, r, c);
        auto poly = clipX(lozenge(o[0] + shift + c * pitch, o[1] + r * 0.5 * pitch, a), cx0, cx1);
        if (poly.size() < 3) continue;  // entirely outside the chamber
        pipe.shape = Prism{poly, z0, z1};
        walls.push_back(pipe);
      }
    }
  } else if (type == "peg_array") {
    // A Galton board's pegs: cylinders along z in rows `row_spacing` apart (default pitch *
    // sqrt(3) / 2: every peg equidistant from the two below it), each row centred on top's x,
    // its pegs `pitch` apart and shifted half a pitch from the row above. Without `columns` a
    // triangle: row r (0 at the top) holds r + 1 pegs. With it a board of full rows: `columns`
    // pegs in even rows, columns + 1 in odd ones, whose outer pegs half sink into side walls at
    // top.x +- columns * pitch / 2, so that no path runs down beside the pegs.
    allow({"top", "pitch", "row_spacing", "rows", "columns", "radius", "z"});
    auto top = f.numbers("top", 2);
    const double pitch = f.positive("pitch", 0.0), radius = f.positive("radius", 0.0);
    const double spacing = f.has("row_spacing") ? f.positive("row_spacing", 0.0) : pitch * std::numbers::sqrt3 / 2.0;
    const int rows = f.integer("rows", 1);
    if (rows < 1 || rows > 1000) f.fail("rows", fmt::format("must be 1 .. 1000, got {}", rows));
    const int columns = f.has("columns") ? f.integer("columns", 1) : 0;
    if (f.has("columns") && (columns < 1 || columns > 1000))
      f.fail("columns", fmt::format("must be 1 .. 1000, got {}", columns));
    checkWallCount(f, "rows", columns == 0 ? rows * (rows + 1.0) / 2.0 : rows * static_cast<double>(columns) + rows / 2,
                   walls.size(), "pegs");
    if (!(2.0 * radius < pitch))
      f.fail("radius", fmt::format("= {} m: neighbouring pegs {} m apart would touch", radius, pitch));
    // Cylinders need finite ends: a board 1 m deep unless `z` says otherwise (2D ignores it).
    auto [z0, z1] = f.has("z") ? zRange(f) : std::pair<double, double>{-0.5, 0.5};
    for (int r = 0; r < rows; ++r) {
      const int n = columns == 0 ? r + 1 : columns + r % 2;
      for (int c = 0; c < n; ++c) {
        Wall peg = w;
        peg.name = fmt::format("{}[{},{}]", w.name, r, c);
        const double x = top[0] + (c - 0.5 * (n - 1)) * pitch, y = top[1] - r * spacing;
        peg.shape = Cylinder{{x, y, z0}, {x, y, z1}, radius};
        walls.push_back(peg);
      }
    }
  } else if (type == "divider_array") {
    // Bins: `bins` equal bins across x = [x0, x1] separated by bins - 1 upright plates of
    // `thickness`, from y0 to y1 (the sides of the outer bins are the scene's own walls).
    allow({"x", "y", "bins", "thickness", "z"});
    auto xs = f.numbers("x", 2), ys = f.numbers("y", 2);
    if (!(xs[1] > xs[0])) f.fail("x", fmt::format("must be [x0, x1] with x1 > x0, got [{}, {}]", xs[0], xs[1]));
    if (!(ys[1] > ys[0])) f.fail("y", fmt::format("must be [y0, y1] with y1 > y0, got [{}, {}]", ys[0], ys[1]));
    const int bins = f.integer("bins", 2);
    if (bins < 2 || bins > 1000) f.fail("bins", fmt::format("must be 2 .. 1000, got {}", bins));
    checkWallCount(f, "bins", bins - 1.0, walls.size(), "plates");
    const double t = f.positive("thickness", 0.0), width = (xs[1] - xs[0]) / bins;
    if (!(t < width)) f.fail("thickness", fmt::format("= {} m is not less than the bins' width {} m", t, width));
    auto [z0, z1] = zRange(f);
    for (int k = 1; k < bins; ++k) {
      Wall plate = w;
      plate.name = fmt::format("{}[{}]", w.name, k - 1);
      const double x = xs[0] + k * width;
      plate.shape =
          Prism{{{x - 0.5 * t, ys[0]}, {x + 0.5 * t, ys[0]}, {x + 0.5 * t, ys[1]}, {x - 0.5 * t, ys[1]}}, z0, z1};
      walls.push_back(plate);
    }
  } else {
    f.fail(
        "type",
        fmt::format("must be plane, box, prism, cylinder, lozenge_array, peg_array or divider_array, got '{}'", type));
  }
}

// An emitter's grain sizes: one `radius`, a range `radius_min`/`radius_max` drawn by
// `distribution`, or discrete `radii` with `fractions` counted `by` number or volume.
void parseSizes(const Fields& e, EmitterSpec& em) {
  const bool one = e.has("radius"), range = e.has("radius_min") || e.has("radius_max"),
             discrete = e.has("radii") || e.has("fractions");
  const char* kWays = "give one of radius, radius_min with radius_max, or radii with fractions";
  if (one && range)
    e.fail(e.has("radius_min") ? "radius_min" : "radius_max", fmt::format("conflicts with radius: {}", kWays));
  if (one && discrete) e.fail(e.has("radii") ? "radii" : "fractions", fmt::format("conflicts with radius: {}", kWays));
  if (range && discrete)
    e.fail(e.has("radii") ? "radii" : "fractions", fmt::format("conflicts with radius_min/radius_max: {}", kWays));
  if (!range && e.has("distribution")) e.fail("distribution", "applies to radius_min/radius_max only");
  if (!discrete && e.has("by")) e.fail("by", "applies to radii/fractions only");
  if (range) {
    if (!e.has("radius_min")) e.fail("radius_min", "is required with radius_max");
    if (!e.has("radius_max")) e.fail("radius_max", "is required with radius_min");
    em.radiusMin = e.number("radius_min", 0.0);
    em.radiusMax = e.number("radius_max", 0.0);
    const std::string d = e.string("distribution", "uniform");
    if (d == "uniform")
      em.sizes = EmitterSpec::Sizes::Uniform;
    else if (d == "uniform_volume")
      em.sizes = EmitterSpec::Sizes::UniformVolume;
    else
      e.fail("distribution", fmt::format("must be uniform or uniform_volume, got '{}'", d));
  } else if (discrete) {
    if (!e.has("radii")) e.fail("radii", "is required with fractions");
    if (!e.has("fractions")) e.fail("fractions", "is required with radii (one per radius, summing to 1)");
    em.sizes = EmitterSpec::Sizes::Discrete;
    em.radii = e.list("radii");
    em.fractions = e.list("fractions");
    const std::string by = e.string("by", "number");
    if (by == "number")
      em.by = EmitterSpec::FractionsBy::Number;
    else if (by == "volume")
      em.by = EmitterSpec::FractionsBy::Volume;
    else
      e.fail("by", fmt::format("must be number or volume, got '{}'", by));
  } else {
    if (!one) e.fail("radius", fmt::format("is required ({})", kWays));
    em.radius = e.number("radius", 0.0);
  }
  if (auto bad = sizeProblem(em)) e.fail(bad->field, bad->what);
}

toml::table parseToml(const std::string& text, const std::string& origin) {
  try {
    return toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw Error(fmt::format("{}:{}:{}: malformed TOML: {}", origin, e.source().begin.line, e.source().begin.column,
                            e.description()));
  }
}

// The arrays of tables a scene holds: a key into one the scene lacks is refused by name, not
// created as a plain table (which parseScene would refuse less clearly).
constexpr std::string_view kArraysOfTables[] = {"wall", "emitter", "particle"};

bool isIndex(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Applies one override to a parsed scene: walks the key's parts, creating missing tables.
class FieldSetter {
 public:
  FieldSetter(const FieldOverride& o, std::vector<std::string> parts)
      : text_(overrideText(o)), parts_(std::move(parts)) {}

  [[noreturn]] void fail(const std::string& cause) const { throw Error(fmt::format("--set {}: {}", text_, cause)); }

  // Sets parts_[at..] under t to `value`.
  void set(toml::table& t, std::size_t at, const toml::node& value) const {
    const std::string& head = parts_[at];
    if (at + 1 == parts_.size()) {
      t.insert_or_assign(head, value);
      return;
    }
    toml::node* n = t.get(head);
    const bool arrayOfTables =
        at == 0 && std::find(std::begin(kArraysOfTables), std::end(kArraysOfTables), head) != std::end(kArraysOfTables);
    if (!n) {
      if (arrayOfTables) fail(fmt::format("the scene has no [[{}]]", head));
      t.insert(head, toml::table{});
      n = t.get(head);
    }
    if (toml::table* sub = n->as_table()) return set(*sub, at + 1, value);
    toml::array* a = n->as_array();
    const bool tables = a && std::all_of(a->begin(), a->end(), [](const toml::node& e) { return e.is_table(); });
    if (!tables) fail(fmt::format("{} is a {}, not a table", dotted(at), typeName(*n)));
    if (a->empty()) fail(fmt::format("the scene has no [[{}]]", head));
    // One part left: a field of every table. More: the next one picks the table.
    if (at + 2 == parts_.size()) {
      if (isIndex(parts_[at + 1]))
        fail(fmt::format("{} names a whole [[{}]]; add the field to set in it", dotted(at + 1), head));
      for (toml::node& e : *a) set(*e.as_table(), at + 1, value);
      return;
    }
    const std::string& pick = parts_[at + 1];
    if (isIndex(pick)) {
      std::size_t k = 0;
      auto [end, ec] = std::from_chars(pick.data(), pick.data() + pick.size(), k);
      if (ec != std::errc() || k >= a->size()) fail(fmt::format("the scene has {} [[{}]]", a->size(), head));
      return set(*(*a)[k].as_table(), at + 2, value);
    }
    bool found = false;
    std::string names;
    std::size_t unnamed = 0;
    for (toml::node& e : *a) {
      const toml::node* name = e.as_table()->get("name");
      if (!name || !name->is_string()) {
        ++unnamed;
        continue;
      }
      const std::string s = *name->value<std::string>();  // a copy: value() returns a temporary optional
      names += (names.empty() ? "" : ", ") + s;
      if (s == pick) {
        set(*e.as_table(), at + 2, value);
        found = true;  // names should be unique; every table of that name gets the value
      }
    }
    if (found) return;
    std::string list = names.empty() ? fmt::format("no [[{}]] has a name", head) : fmt::format("{}s: {}", head, names);
    if (!names.empty() && unnamed) list += fmt::format("; {} unnamed", unnamed);
    fail(fmt::format("no [[{}]] named '{}' ({})", head, pick, list));
  }

 private:
  std::string dotted(std::size_t at) const {
    std::string s;
    for (std::size_t k = 0; k <= at; ++k) s += (k ? "." : "") + parts_[k];
    return s;
  }
  static const char* typeName(const toml::node& n) {
    if (n.is_array()) return "array of values";
    if (n.is_string()) return "string";
    if (n.is_number()) return "number";
    if (n.is_boolean()) return "boolean";
    return "value";
  }

  std::string text_;
  std::vector<std::string> parts_;
};

std::vector<std::string> keyParts(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// VALUE as a TOML node: parsed as the right-hand side of `v = VALUE`. A bare word that is not
// TOML is a string; text that starts like a TOML value (a quote, a bracket, a digit, a sign)
// and does not parse is refused, so a typo in `[0, -9.81, 0]` is not taken for a string.
toml::table valueDocument(const FieldOverride& o) {
  try {
    toml::table doc = toml::parse("v = " + o.value + "\n");
    if (doc.size() == 1 && doc.contains("v")) return doc;
  } catch (const toml::parse_error& e) {
    const char c = o.value.empty() ? ' ' : o.value.front();
    if (std::string_view("\"'[{+-.0123456789").find(c) != std::string_view::npos)
      throw Error(fmt::format("--set {}: not a TOML value: {}", overrideText(o), e.description()));
  }
  toml::table doc;
  doc.insert("v", o.value);
  return doc;
}

// TOML text of a parsed scene. toml++'s own formatter writes every float with 17 digits
// (this build of the library has no floating-point to_chars: 0.3 comes out as
// 0.29999999999999999); here floats are the shortest text that reads back to the same double,
// and toml++ writes the rest (strings, integers, booleans). Tables keep toml++'s key order.
class TomlWriter {
 public:
  std::string text(const toml::table& root) {
    table(root, "");
    return out_.str();
  }

 private:
  static std::string key(const std::string& k) {
    const bool bare = !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
    if (bare) return k;
    std::ostringstream ss;
    ss << toml::toml_formatter(toml::value<std::string>(k));
    return ss.str();
  }
  static bool arrayOfTables(const toml::node& n) {
    const toml::array* a = n.as_array();
    return a && !a->empty() && std::all_of(a->begin(), a->end(), [](const toml::node& e) { return e.is_table(); });
  }
  void value(const toml::node& n) {
    if (const toml::value<double>* d = n.as_floating_point()) {
      char buf[64];
      const auto res = std::to_chars(buf, buf + sizeof buf, d->get());
      const std::string_view v(buf, static_cast<std::size_t>(res.ptr - buf));
      out_ << v << (v.find_first_of(".eEn") == std::string_view::npos ? ".0" : "");
    } else if (const toml::array* a = n.as_array()) {
      out_ << "[";
      for (std::size_t k = 0; k < a->size(); ++k) {
        out_ << (k ? ", " : "");
        value((*a)[k]);
      }
      out_ << "]";
    } else if (const toml::table* t = n.as_table()) {
      out_ << "{";
      bool first = true;
      for (auto&& [k, v] : *t) {
        out_ << (first ? " " : ", ") << key(std::string(k.str())) << " = ";
        value(v);
        first = false;
      }
      out_ << (first ? "}" : " }");
    } else {
      out_ << toml::toml_formatter(n);
    }
  }
  // Plain fields first, then sub-tables ([path.key]), then arrays of tables ([[path.key]]).
  void table(const toml::table& t, const std::string& path) {
    for (auto&& [k, v] : t) {
      if (v.is_table() || arrayOfTables(v)) continue;
      out_ << key(std::string(k.str())) << " = ";
      value(v);
      out_ << "\n";
    }
    for (auto&& [k, v] : t) {
      if (!v.is_table()) continue;
      const std::string name = path.empty() ? key(std::string(k.str())) : path + "." + key(std::string(k.str()));
      out_ << "\n[" << name << "]\n";
      table(*v.as_table(), name);
    }
    for (auto&& [k, v] : t) {
      if (!arrayOfTables(v)) continue;
      const std::string name = path.empty() ? key(std::string(k.str())) : path + "." + key(std::string(k.str()));
      for (const toml::node& e : *v.as_array()) {
        out_ << "\n[[" << name << "]]\n";
        table(*e.as_table(), name);
      }
    }
  }

  std::ostringstream out_;
};

// The field named first in a parser message "ORIGIN: FIELD: cause", e.g. "emitter[0].radius".
std::string messageField(const std::string& message, const std::string& origin) {
  if (message.compare(0, origin.size() + 2, origin + ": ") != 0) return {};
  std::size_t start = origin.size() + 2, end = message.find(": ", start);
  return end == std::string::npos ? std::string() : message.substr(start, end - start);
}

}  // namespace

FieldOverride parseFieldOverride(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos) throw Error(fmt::format("--set {}: expected KEY=VALUE", arg));
  FieldOverride o{arg.substr(0, eq), arg.substr(eq + 1)};
  auto isKeyChar = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; };
  for (const std::string& part : keyParts(o.key))
    if (part.empty() || !std::all_of(part.begin(), part.end(), isKeyChar))
      throw Error(
          fmt::format("--set {}: KEY must be dotted names of letters, digits, '_' and '-', got '{}'", arg, o.key));
  if (o.value.empty()) throw Error(fmt::format("--set {}: no value after '=' (an empty string is \"\")", arg));
  return o;
}

std::string overrideText(const FieldOverride& o) { return o.key + "=" + o.value; }

std::string overrideScene(const std::string& text, const std::vector<FieldOverride>& overrides,
                          const std::string& origin) {
  if (overrides.empty()) return text;
  toml::table root = parseToml(text, origin);
  for (const FieldOverride& o : overrides) {
    const toml::table doc = valueDocument(o);
    FieldSetter(o, keyParts(o.key)).set(root, 0, *doc.get("v"));
  }
  return TomlWriter().text(root);
}

SceneSpec parseScene(const std::string& text, const std::string& origin, const std::vector<FieldOverride>& overrides) {
  const std::string changed = overrideScene(text, overrides, origin);
  try {
    return parseScene(changed, origin);
  } catch (const Error& e) {
    // Name the override behind a refused field: same first part (table) and last (field).
    const std::string field = messageField(e.what(), origin);
    const std::size_t cut = field.find_first_of(".["), last = field.find_last_of(".]");
    if (field.empty() || cut == std::string::npos) throw;
    const std::string table = field.substr(0, cut), name = field.substr(last + 1);
    std::string from;
    for (const FieldOverride& o : overrides) {
      const std::vector<std::string> parts = keyParts(o.key);
      if (parts.front() == table && parts.back() == name)
        from += (from.empty() ? " (from --set " : ", --set ") + overrideText(o);
    }
    if (from.empty()) throw;
    throw Error(std::string(e.what()) + from + ")");
  }
}

SceneSpec parseScene(const std::string& text, const std::string& origin) {
  toml::table root = parseToml(text, origin);
  Fields top(root, "", origin);
  top.only({"name", "simulation", "grain", "walls", "wall", "emitter", "particle", "release", "outlet", "output"});
  SceneSpec s;
  s.source = text;
  s.name = top.string("name", "scene");
  // A mesh wall's relative `file` is relative to the scene file. The source a checkpoint keeps
  // names it by its absolute path, so a restart finds it from anywhere.
  if (toml::array* ws = root.get_as<toml::array>("wall")) {
    std::error_code ec;
    const bool fromFile = std::filesystem::is_regular_file(origin, ec);
    const std::filesystem::path base =
        fromFile ? std::filesystem::absolute(origin, ec).parent_path() : std::filesystem::path();
    bool changed = false;
    for (std::size_t k = 0; k < ws->size(); ++k) {
      toml::table* t = (*ws)[k].as_table();
      if (!t || (*t)["type"].value_or(std::string()) != "mesh") continue;
      const std::optional<std::string> file = (*t)["file"].value<std::string>();
      if (!file || file->empty() || std::filesystem::path(*file).is_absolute()) continue;
      const std::filesystem::path full =
          (base.empty() ? std::filesystem::absolute(*file, ec) : base / *file).lexically_normal();
      t->insert_or_assign("file", full.string());
      changed = true;
    }
    if (changed) s.source = TomlWriter().text(root);
  }

  Fields sim = top.sub("simulation");
  sim.only({"dimension", "dt", "dt_safety", "until", "gravity", "skin", "threads", "softening", "clip", "impact_speed",
            "fidelity", "precision", "seed", "thickness", "friction_history", "periodic_x", "periodic_y", "periodic_z",
            "rebalance_above"});
  int dim = sim.integer("dimension", 3);
  if (dim != 2 && dim != 3) sim.fail("dimension", fmt::format("must be 2 or 3, got {}", dim));
  s.simulation.dimension = dim == 2 ? Dimension::Two : Dimension::Three;
  // A thickness in 3D would be ignored in silence: refused, like a misspelt field.
  s.simulation.thickness = sim.positive("thickness", s.simulation.thickness);
  if (sim.has("thickness") && dim != 2)
    sim.fail("thickness", fmt::format("= {} m applies to 2D disks only (dimension = 2); 3D grains are spheres",
                                      s.simulation.thickness));
  if (sim.has("dt")) s.simulation.dt = sim.positive("dt", 0.0);
  s.simulation.dtSafety = sim.positive("dt_safety", s.simulation.dtSafety);
  s.simulation.until = sim.positive("until", s.simulation.until);
  s.simulation.gravity = sim.vec3("gravity", s.simulation.gravity);
  if (sim.has("skin")) s.simulation.skin = sim.positive("skin", 0.0);
  s.simulation.threads = sim.integer("threads", 0);
  s.simulation.rebalanceAbove = sim.number("rebalance_above", s.simulation.rebalanceAbove);
  if (!(s.simulation.rebalanceAbove >= 0.0 && std::isfinite(s.simulation.rebalanceAbove)))
    sim.fail("rebalance_above",
             fmt::format("must be a share >= 0 (0.05: 5 % over the mean), got {}", s.simulation.rebalanceAbove));
  s.simulation.softening = sim.number("softening", 1.0);
  if (!(s.simulation.softening >= 1.0))
    sim.fail("softening", fmt::format("must be >= 1, got {}", s.simulation.softening));
  if (sim.has("clip")) s.simulation.clip = parseClip(sim.string("clip", ""), sim.name("clip"));
  s.simulation.impactSpeed = sim.positive("impact_speed", s.simulation.impactSpeed);
  if (sim.has("precision")) s.simulation.fp64 = parsePrecision(sim.string("precision", ""), sim.name("precision"));
  if (sim.has("friction_history"))
    s.simulation.frictionHistory =
        parseFrictionHistory(sim.string("friction_history", ""), sim.name("friction_history"));
  if (s.simulation.threads < 0) sim.fail("threads", fmt::format("must be >= 0, got {}", s.simulation.threads));
  s.simulation.seed = sim.natural("seed", 0);
  for (int a = 0; a < 3; ++a) {
    const std::string key = fmt::format("periodic_{}", "xyz"[a]);
    if (!sim.has(key)) continue;
    const std::vector<double> span = sim.numbers(key, 2);
    if (!(span[1] > span[0])) sim.fail(key, fmt::format("[{}, {}]: hi must exceed lo", span[0], span[1]));
    if (a == 2 && s.simulation.dimension == Dimension::Two)
      sim.fail(key, "a 2D scene has no depth to wrap (disks move in the xy plane)");
    s.simulation.periodic[a] = {true, span[0], span[1]};
  }

  Fields g = top.sub("grain");
  g.only({"density", "kn", "ks", "damping", "restitution", "tangential_damping", "friction", "model", "young_modulus",
          "poisson_ratio", "rolling_friction"});
  if (g.has("model")) s.grain.model = parseContactModel(g.string("model", ""), g.name("model"));
  s.grain.youngModulus = g.nonNegative("young_modulus", 0.0);
  s.grain.poissonRatio = g.number("poisson_ratio", s.grain.poissonRatio);
  if (s.grain.model == ContactModel::HertzMindlin && !(s.grain.youngModulus > 0.0))
    g.fail("young_modulus", "is required (> 0, Pa) for model = \"hertz_mindlin\"");
  s.grain.density = g.positive("density", s.grain.density);
  s.grain.kn = g.positive("kn", s.grain.kn);
  s.grain.ks = g.nonNegative("ks", s.grain.ks);
  s.grain.muN = g.nonNegative("damping", 0.0);
  if (g.has("restitution")) {
    s.grain.restitution = g.number("restitution", 1.0);
    if (!(s.grain.restitution > 0.0 && s.grain.restitution <= 1.0))
      g.fail("restitution", fmt::format("must be in (0, 1], got {}", s.grain.restitution));
  }
  s.grain.muS = g.nonNegative("tangential_damping", 0.0);
  s.grain.friction = g.nonNegative("friction", 0.0);
  s.grain.rollingFriction = g.nonNegative("rolling_friction", 0.0);

  Fields wd = top.sub("walls");
  wd.only({"kn", "ks", "damping", "restitution", "friction", "tangential_damping", "model", "young_modulus",
           "poisson_ratio", "rolling_friction"});
  s.wallDefaults.model = wd.has("model") ? parseContactModel(wd.string("model", ""), wd.name("model")) : s.grain.model;
  s.wallDefaults.youngModulus = wd.nonNegative("young_modulus", 0.0);
  s.wallDefaults.poissonRatio = wd.number("poisson_ratio", s.wallDefaults.poissonRatio);
  s.wallDefaults.kn = wd.positive("kn", s.wallDefaults.kn);
  s.wallDefaults.ks = wd.nonNegative("ks", s.wallDefaults.ks);
  s.wallDefaults.muN = wd.nonNegative("damping", 0.0);
  if (wd.has("restitution")) {
    s.wallDefaults.restitution = wd.number("restitution", 1.0);
    if (!(s.wallDefaults.restitution > 0.0 && s.wallDefaults.restitution <= 1.0))
      wd.fail("restitution", fmt::format("must be in (0, 1], got {}", s.wallDefaults.restitution));
  }
  s.wallDefaults.friction = wd.nonNegative("friction", 0.0);
  s.wallDefaults.rollingFriction = wd.nonNegative("rolling_friction", 0.0);
  s.wallDefaults.muS = wd.nonNegative("tangential_damping", 0.0);

  for (const Fields& w : tablesOf(top, "wall")) {
    parseWall(w, s.wallDefaults, s.walls);
    // The arrays count theirs before building them; single walls count here.
    if (static_cast<double>(s.walls.size()) > kMaxWalls)
      w.fail("type", fmt::format("takes the scene past {:.0f} walls, the most a scene holds", kMaxWalls));
  }

  int nextTag = 0;
  for (const Fields& e : tablesOf(top, "emitter")) {
    e.only({"min", "max", "radius", "radius_min", "radius_max", "distribution", "radii", "fractions", "by", "batches",
            "start", "interval", "per_batch", "lattice", "spacing", "jitter", "velocity", "random_speed", "first_tag"});
    EmitterSpec em;
    em.min = e.vec3("min");
    em.max = e.vec3("max");
    parseSizes(e, em);
    em.batches = e.integer("batches", 1);
    if (em.batches < 1) e.fail("batches", fmt::format("must be >= 1, got {}", em.batches));
    em.start = e.nonNegative("start", 0.0);
    em.interval = e.nonNegative("interval", 0.1);
    em.perBatch = e.integer("per_batch", 0);
    if (em.perBatch < 0) e.fail("per_batch", fmt::format("must be >= 0, got {}", em.perBatch));
    std::string lattice = e.string("lattice", "cubic");
    if (lattice == "cubic")
      em.lattice = EmitterSpec::Lattice::Cubic;
    else if (lattice == "fcc")
      em.lattice = EmitterSpec::Lattice::Fcc;
    else
      e.fail("lattice", fmt::format("must be cubic or fcc, got '{}'", lattice));
    em.spacing = e.number("spacing", em.spacing);
    if (!(em.spacing >= 1.0)) e.fail("spacing", fmt::format("must be >= 1 (diameters), got {}", em.spacing));
    em.jitter = e.nonNegative("jitter", std::min(em.jitter, 0.5 * (em.spacing - 1.0)));
    em.velocity = e.vec3("velocity", em.velocity);
    em.randomSpeed = e.nonNegative("random_speed", 0.0);
    em.firstTag = e.integer("first_tag", nextTag);
    nextTag = em.firstTag + em.batches;
    s.emitters.push_back(em);
  }

  for (const Fields& q : tablesOf(top, "particle")) {
    q.only({"position", "velocity", "angular_velocity", "radius", "tag"});
    ParticleInit pi;
    Eigen::Vector3d x = q.vec3("position");
    Eigen::Vector3d v = q.vec3("velocity", Eigen::Vector3d::Zero());
    Eigen::Vector3d w = q.vec3("angular_velocity", Eigen::Vector3d::Zero());
    pi.x = x.x();
    pi.y = x.y();
    pi.z = x.z();
    pi.vx = v.x();
    pi.vy = v.y();
    pi.vz = v.z();
    pi.wx = w.x();
    pi.wy = w.y();
    pi.wz = w.z();
    pi.radius = static_cast<float>(q.positive("radius", 0.0));
    pi.tag = q.integer("tag", 0);
    s.particles.push_back(pi);
  }

  if (top.has("release")) {
    Fields r = top.sub("release");
    r.only({"time", "wall", "action", "velocity"});
    s.release.time = r.nonNegative("time", 0.0);
    s.release.wall = r.string("wall", "");
    if (s.release.wall.empty()) r.fail("wall", "is required (the name of the wall to remove or move)");
    std::string action = r.string("action", "move");
    if (action == "move")
      s.release.action = ReleaseSpec::Action::Move;
    else if (action == "remove")
      s.release.action = ReleaseSpec::Action::Remove;
    else
      r.fail("action", fmt::format("must be move or remove, got '{}'", action));
    s.release.velocity = r.vec3("velocity", Eigen::Vector3d::Zero());
  }
  if (top.has("outlet")) {
    Fields o = top.sub("outlet");
    o.only({"y", "remove_below"});
    s.outlet.enabled = true;
    s.outlet.y = o.number("y", 0.0);
    if (o.has("remove_below")) {
      s.outlet.removeBelow = o.number("remove_below", 0.0);
      if (!(s.outlet.removeBelow <= s.outlet.y))
        o.fail("remove_below", fmt::format("must be <= outlet.y = {}, got {}", s.outlet.y, s.outlet.removeBelow));
    }
  }
  Fields out = top.sub("output");
  out.only({"series_every", "vtk_every", "checkpoint_every", "measures", "mixing_every", "mixing_cell", "mixing_by",
            "jam_window", "histogram", "histogram_bins", "surface_every", "surface_from", "surface_column"});
  s.output.seriesEvery = out.positive("series_every", s.output.seriesEvery);
  s.output.vtkEvery = out.nonNegative("vtk_every", s.output.vtkEvery);
  s.output.checkpointEvery = out.nonNegative("checkpoint_every", 0.0);
  s.output.measures = out.boolean("measures", false);
  s.output.mixingEvery = out.positive("mixing_every", s.output.mixingEvery);
  s.output.mixingCell = out.nonNegative("mixing_cell", s.output.mixingCell);
  const std::string mixingBy = out.string("mixing_by", "halves");
  if (mixingBy == "halves")
    s.output.mixingBy = OutputSpec::MixingLabel::Halves;
  else if (mixingBy == "size")
    s.output.mixingBy = OutputSpec::MixingLabel::Size;
  else
    out.fail("mixing_by", fmt::format("must be halves or size, got '{}'", mixingBy));
  s.output.jamWindow = out.positive("jam_window", s.output.jamWindow);
  s.output.surfaceEvery = out.nonNegative("surface_every", 0.0);
  s.output.surfaceFrom = out.nonNegative("surface_from", 0.0);
  s.output.surfaceColumn = out.nonNegative("surface_column", 0.0);
  if (s.output.surfaceEvery > 0.0 && !s.output.measures)
    out.fail("surface_every", "is one of the measures: set measures = true");
  if (out.has("histogram") || out.has("histogram_bins")) {
    if (!out.has("histogram")) out.fail("histogram_bins", "needs histogram = [x0, x1] (m)");
    auto h = out.numbers("histogram", 2);
    if (!(h[1] > h[0])) out.fail("histogram", fmt::format("must be [x0, x1] with x1 > x0, got [{}, {}]", h[0], h[1]));
    s.output.histogramX0 = h[0];
    s.output.histogramX1 = h[1];
    s.output.histogramBins = out.integer("histogram_bins", 10);
    if (s.output.histogramBins < 1 || s.output.histogramBins > 1000)
      out.fail("histogram_bins", fmt::format("must be 1 .. 1000, got {}", s.output.histogramBins));
    if (!s.output.measures) out.fail("histogram", "is one of the measures: set measures = true");
  }

  // A preset sets several knobs (it needs the grains' radii, so it comes last); the scene's own
  // knob fields, parsed above, still win over it.
  if (sim.has("fidelity")) {
    const SimulationSpec own = s.simulation;
    applyFidelity(s, parseFidelity(sim.string("fidelity", ""), sim.name("fidelity")));
    if (sim.has("softening")) s.simulation.softening = own.softening;
    if (sim.has("skin")) s.simulation.skin = own.skin;
    if (sim.has("clip")) s.simulation.clip = own.clip;
  }
  return s;
}

std::string readSceneText(const std::string& path) { return readFile(path, "scene file"); }

SceneSpec loadScene(const std::string& path, const std::vector<FieldOverride>& overrides) {
  return parseScene(readSceneText(path), path, overrides);
}

}  // namespace dem
