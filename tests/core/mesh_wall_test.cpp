// Mesh walls from STL files: reading (ASCII and binary, scale, offset, flip, refusals), the exact
// signed distance against a box's, the distance's continuity across shared edges and over a
// ridge, the parts between creases, and in a running world: a grain sliding over a triangulated
// floor feels what it feels on a plane, and one in a mesh box's corner what it feels in a box
// of planes.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/geometry/triangle_mesh.hpp"
#include "core/geometry/wall_kernel.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"
#include "support/helpers.hpp"

using namespace dem;

namespace {

using Faces = std::vector<std::array<std::uint32_t, 3>>;
using Points = std::vector<Eigen::Vector3d>;

// The unit cube [0, 1]^3 (times `size`, from `at`), 12 triangles wound counter-clockwise seen
// from outside.
void cube(Points& v, Faces& f, double size = 1.0, const Eigen::Vector3d& at = Eigen::Vector3d::Zero()) {
  v.clear();
  f.clear();
  for (int k = 0; k < 8; ++k) v.push_back(at + size * Eigen::Vector3d(k & 1, (k >> 1) & 1, (k >> 2) & 1));
  const Eigen::Vector3d centre = at + Eigen::Vector3d::Constant(0.5 * size);
  // Each face as its four corners in a cycle, then two triangles turned to face outwards.
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& q : quads)
    for (const std::array<std::uint32_t, 3> t :
         {std::array<std::uint32_t, 3>{std::uint32_t(q[0]), std::uint32_t(q[1]), std::uint32_t(q[2])},
          std::array<std::uint32_t, 3>{std::uint32_t(q[0]), std::uint32_t(q[2]), std::uint32_t(q[3])}}) {
      const Eigen::Vector3d n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
      f.push_back(n.dot(v[t[0]] - centre) > 0 ? t : std::array<std::uint32_t, 3>{t[0], t[2], t[1]});
    }
}

// A flat floor y = 0 over [-L, L] x [-L, L] in z, n x n squares split along alternating
// diagonals with the inner vertices jittered in the plane, wound to face +y.
void floorMesh(Points& v, Faces& f, double L, int n, std::uint32_t seed) {
  v.clear();
  f.clear();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  const double h = 2 * L / n;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const bool inner = i > 0 && i < n && j > 0 && j < n;
      v.emplace_back(-L + h * (i + (inner ? jitter(rng) : 0.0)), 0.0, -L + h * (j + (inner ? jitter(rng) : 0.0)));
    }
  auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      // Seen from +y, (x, z) runs clockwise: a, d, c is counter-clockwise about +y.
      if ((i + j) % 2 == 0) {
        f.push_back({a, d, c});
        f.push_back({a, c, b});
      } else {
        f.push_back({a, d, b});
        f.push_back({b, d, c});
      }
    }
}

void writeAscii(const std::string& path, const Points& v, const Faces& f) {
  std::ofstream out(path);
  out << "solid test\n";
  for (const auto& t : f) {
    out << "  facet normal 0 0 0\n    outer loop\n";
    for (std::uint32_t k : t)
      out << fmt::format("      vertex {:.17g} {:.17g} {:.17g}\n", v[k].x(), v[k].y(), v[k].z());
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid test\n";
}

void writeBinary(const std::string& path, const Points& v, const Faces& f) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = "solid but binary";  // binary files may start with "solid" too
  out.write(header, 80);
  const auto count = static_cast<std::uint32_t>(f.size());
  out.write(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : f) {
    float rec[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) rec[3 + 3 * k + a] = static_cast<float>(v[t[k]][a]);
    out.write(reinterpret_cast<const char*>(rec), 48);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

// The vertex of the largest x + y + z (a cube's far corner).
std::size_t farCorner(const Points& v) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < v.size(); ++k)
    if (v[k].sum() > v[best].sum()) best = k;
  return best;
}

// A step that went as it should: no overlap past a tenth of a radius, nothing non-finite.
bool sound(StepStatus s) { return !any(s, StepStatus::LargeOverlap | StepStatus::NonFinite); }

// Writes `text` as `path` and loads it, so relative files are the scene's.
SceneSpec sceneFile(const std::string& path, const std::string& text) {
  { std::ofstream(path) << text; }
  return loadScene(path);
}

// A wall of all of m's faces as one part.
Wall meshWall(const TriangleMesh& m) {
  Wall w;
  w.name = "mesh";
  std::vector<std::uint32_t> all(m.faces.size());
  for (std::uint32_t k = 0; k < all.size(); ++k) all[k] = k;
  w.shape = Mesh{std::make_shared<const TriangleMesh>(m), all};
  return w;
}

WallKernel meshKernel(const TriangleMesh& m) { return makeWallKernel(meshWall(m), {}); }

WallKernel boxKernel() {
  Wall w;
  w.name = "box";
  w.shape = Prism{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}, 0.0, 1.0};
  return makeWallKernel(w, {});
}

}  // namespace

TEST_CASE("mesh cube: the signed distance and normal of a box, faces, edges and corners", "[mesh][geometry]") {
  // A box prism's distance is exact (faces, edges, corners outside; the nearest face inside):
  // the closed mesh of the same cube must give the same, signed by its pseudonormals.
  Points v;
  Faces f;
  cube(v, f);
  const WallKernel mesh = meshKernel(makeTriangleMesh(v, f, "cube"));
  const WallKernel box = boxKernel();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 1.6);
  int outside = 0, inside = 0, near = 0;
  for (int k = 0; k < 4000; ++k) {
    const double x = u(rng), y = u(rng), z = u(rng);
    const SurfaceDistance b = surfaceDistance(box, x, y, z, DepthMode::Use);
    const SurfaceDistance m = surfaceDistance(mesh, x, y, z, DepthMode::Use);
    CHECK(m.dist == Approx(b.dist).margin(1e-12));
    if (b.dist > 0) {
      ++outside;
      CHECK(m.nx == Approx(b.nx).margin(1e-9));
      CHECK(m.ny == Approx(b.ny).margin(1e-9));
      CHECK(m.nz == Approx(b.nz).margin(1e-9));
    } else {
      ++inside;
    }
    // With a cutoff (one grid cell), exact within it and at least the cutoff beyond.
    const double cutoff = 0.3;
    const SurfaceDistance c = surfaceDistance(mesh, x, y, z, DepthMode::Use, cutoff);
    if (std::abs(b.dist) < cutoff) {
      ++near;
      CHECK(c.dist == m.dist);
    } else {
      CHECK(c.dist >= cutoff);
    }
  }
  CHECK(outside > 1000);
  CHECK(inside > 200);
  CHECK(near > 1000);
  // A corner region: along the diagonal from (1, 1, 1), the distance to the corner.
  const SurfaceDistance corner = surfaceDistance(mesh, 1.1, 1.2, 1.3, DepthMode::Use);
  CHECK(corner.dist == Approx(std::sqrt(0.01 + 0.04 + 0.09)).epsilon(1e-14));
}

TEST_CASE("a turning mesh cube is where the turning box prism is", "[mesh][geometry][turn]") {
  // Both turn about z through their centre (each shape's default pivot): the mesh is measured
  // in its rest frame like any turning shape, so the distances must agree with the prism's.
  Points v;
  Faces f;
  cube(v, f);
  Wall mesh = meshWall(makeTriangleMesh(v, f, "cube")), box;
  box.name = "box";
  box.shape = Prism{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}, 0.0, 1.0};
  for (Wall* w : {&mesh, &box}) {
    w->angularVelocity = Eigen::Vector3d(0, 0, 2.0);
    w->angle = 0.7;
    w->displacement = Eigen::Vector3d(0.1, -0.2, 0.05);
  }
  CHECK(wallPivot(mesh).isApprox(wallPivot(box), 1e-15));
  const WallKernel m = makeWallKernel(mesh, {}), b = makeWallKernel(box, {});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.8, 1.8);
  for (int k = 0; k < 2000; ++k) {
    const double x = u(rng), y = u(rng), z = u(rng);
    const SurfaceDistance dm = surfaceDistance(m, x, y, z, DepthMode::Use),
                          db = surfaceDistance(b, x, y, z, DepthMode::Use);
    CHECK(dm.dist == Approx(db.dist).margin(1e-12));
    if (db.dist > 0) CHECK(dm.nx == Approx(db.nx).margin(1e-9));
  }
}

TEST_CASE("mesh distance is continuous: across a floor's shared edges and over a ridge", "[mesh][geometry]") {
  // The distance to a surface is 1-Lipschitz, and the contact force is k (r - d): a jump in d
  // at an edge between faces would be a jump in force. Walked in steps of 1e-5 m.
  const double h = 1e-5;
  SECTION("a flat floor of jittered triangles: the height, exactly, and the normal +y") {
    Points v;
    Faces f;
    floorMesh(v, f, 0.05, 10, 3);
    const WallKernel w = meshKernel(makeTriangleMesh(v, f, "floor"));
    int faces = 0;
    for (int k = 0; k < 9000; ++k) {
      const double x = -0.045 + k * h, z = 0.3 * x + 0.001, y = 0.004 + 0.001 * std::sin(300 * x);
      const SurfaceDistance d = surfaceDistance(w, x, y, z, DepthMode::Use, 0.0045);
      CHECK(d.dist == Approx(y).epsilon(1e-13));
      CHECK(d.ny == Approx(1.0).epsilon(1e-13));
      faces += d.dist == y;
    }
    CHECK(faces > 8000);  // most of the way over a face interior, the rest over edges
  }
  SECTION("a ridge: two faces turning down by 60 degrees, the normal turning with the edge") {
    // Faces y = 0 for x < 0 and y = -tan(60 deg) x for x > 0, z in [-1, 1]; a point at height
    // 0.004 over the path sees the face, then the edge (the normal turns), then the next face.
    const double t = std::tan(std::numbers::pi / 3);
    Points v = {{-1, 0, -1}, {-1, 0, 1}, {0, 0, -1}, {0, 0, 1}, {1, -t, -1}, {1, -t, 1}};
    Faces f = {{0, 1, 3}, {0, 3, 2}, {2, 3, 5}, {2, 5, 4}};
    const WallKernel w = meshKernel(makeTriangleMesh(v, f, "ridge"));
    SurfaceDistance last = surfaceDistance(w, -0.01, 0.004, 0.1, DepthMode::Use);
    CHECK(last.dist == Approx(0.004).epsilon(1e-12));
    double maxStep = 0.0, maxTurn = 0.0;
    for (int k = 1; k <= 3000; ++k) {
      const double x = -0.01 + k * h;
      const SurfaceDistance d = surfaceDistance(w, x, 0.004, 0.1, DepthMode::Use);
      maxStep = std::max(maxStep, std::abs(d.dist - last.dist));
      maxTurn = std::max(maxTurn, std::hypot(d.nx - last.nx, d.ny - last.ny, d.nz - last.nz));
      last = d;
    }
    CHECK(maxStep <= h * (1 + 1e-9));
    CHECK(maxTurn <= h / 0.004 * (1 + 1e-6));  // over the edge the normal turns at 1/d
    // Past the edge, the sloped face: the distance to the plane through the edge.
    const double x = 0.02, dExpect = (0.004 + t * x) * std::cos(std::numbers::pi / 3);
    CHECK(last.dist == Approx(dExpect).epsilon(1e-9));
    CHECK(last.nx == Approx(std::sin(std::numbers::pi / 3)).epsilon(1e-9));
  }
}

TEST_CASE("STL files: ASCII and binary read the same mesh, scaled, offset and flipped", "[mesh][io]") {
  const std::string dir = test::scratchDir("mesh_stl");
  Points v;
  Faces f;
  cube(v, f);  // corners at 0 and 1: exact in float
  writeAscii(dir + "/cube_ascii.stl", v, f);
  writeBinary(dir + "/cube_binary.stl", v, f);
  const Eigen::Vector3d offset(0.5, -0.25, 2.0);
  const TriangleMesh a = readStl(dir + "/cube_ascii.stl", 0.01, offset, false);
  const TriangleMesh b = readStl(dir + "/cube_binary.stl", 0.01, offset, false);
  REQUIRE(a.vertices.size() == 8);  // welded: 36 corners, 8 vertices
  REQUIRE(a.faces.size() == 12);
  CHECK(a.vertices == b.vertices);
  CHECK(a.faces == b.faces);
  const std::size_t top = farCorner(a.vertices);
  CHECK(a.vertices[top].isApprox(Eigen::Vector3d(0.51, -0.24, 2.01), 1e-15));
  // A file of two solids (a CAD export of two bodies) reads both: the cube's halves.
  {
    std::ifstream in(dir + "/cube_ascii.stl");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t cut = 0;
    for (int k = 0; k < 7; ++k) cut = text.find("  facet", cut + 1);  // the 7th facet starts the second solid
    REQUIRE(cut != std::string::npos);
    std::ofstream(dir + "/two_solids.stl") << text.substr(0, cut) << "endsolid a\nsolid b\n" << text.substr(cut);
  }
  const TriangleMesh two = readStl(dir + "/two_solids.stl", 0.01, offset, false);
  CHECK(two.faces == a.faces);
  CHECK(two.vertices == a.vertices);
  // Closed: every edge and vertex has a pseudonormal; the corner's points out along the diagonal.
  CHECK(a.vertexNormal[top].isApprox(Eigen::Vector3d::Constant(1 / std::sqrt(3.0)), 1e-12));
  // Flipped, the normals point in: a point at the centre is in front of every face.
  const TriangleMesh in = readStl(dir + "/cube_binary.stl", 1.0, Eigen::Vector3d::Zero(), true);
  const SurfaceDistance centre = surfaceDistance(meshKernel(in), 0.5, 0.5, 0.5, DepthMode::Use);
  CHECK(centre.dist == Approx(0.5).epsilon(1e-14));
  const SurfaceDistance out = surfaceDistance(meshKernel(in), 0.5, 1.25, 0.5, DepthMode::Use);
  CHECK(out.dist == Approx(-0.25).epsilon(1e-14));
}

TEST_CASE("STL files: what cannot be read is refused, naming the file and the cause", "[mesh][io][errors]") {
  const std::string dir = test::scratchDir("mesh_stl_bad");
  Points v;
  Faces f;
  cube(v, f);
  auto refused = [&](const std::string& name, const std::string& cause) {
    INFO(name);
    CHECK_THROWS_WITH(readStl(dir + "/" + name, 1.0, Eigen::Vector3d::Zero(), false),
                      Catch::Contains(name) && Catch::Contains(cause));
  };
  CHECK_THROWS_WITH(readStl(dir + "/absent.stl", 1.0, Eigen::Vector3d::Zero(), false), Catch::Contains("cannot open"));
  CHECK_THROWS_WITH(readStl(dir, 1.0, Eigen::Vector3d::Zero(), false), Catch::Contains("not a regular file"));
  CHECK_THROWS_WITH(readStl("/dev/zero", 1.0, Eigen::Vector3d::Zero(), false), Catch::Contains("not a regular file"));
  { std::ofstream(dir + "/text.stl") << "hello, this is not a mesh\n"; }
  refused("text.stl", "not an STL file");
  { std::ofstream(dir + "/words.stl") << "solid x\nfacet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0\n"; }
  refused("words.stl", "a vertex without three numbers");
  { std::ofstream(dir + "/open.stl") << "solid x\n"; }
  refused("open.stl", "no 'endsolid'");
  writeBinary(dir + "/cut.stl", v, f);
  std::filesystem::resize_file(dir + "/cut.stl", 84 + 50 * 11 + 7);
  refused("cut.stl", "not an STL file");
  Faces wrong = f;
  std::swap(wrong[3][1], wrong[3][2]);  // one face turned over
  writeAscii(dir + "/turned.stl", v, wrong);
  refused("turned.stl", "counter-clockwise seen from the same side");
  Points flat = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  writeAscii(dir + "/sliver.stl", flat, {{0, 1, 2}});
  refused("sliver.stl", "no triangle of non-zero area");
  {
    std::ofstream(dir + "/nan.stl")
        << "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 nan\nvertex 1 0 0\nvertex 0 1 0\n"
           "endloop\nendfacet\nendsolid\n";
  }
  refused("nan.stl", "non-finite");
}

TEST_CASE("mesh parts: a box holding grains splits at its creases, a solid and a floor do not", "[mesh][geometry]") {
  Points v;
  Faces f;
  cube(v, f);
  const TriangleMesh solid = makeTriangleMesh(v, f, "cube");
  CHECK(meshParts(solid, 30 * std::numbers::pi / 180).size() == 1);  // convex seen from outside
  for (auto& t : f) std::swap(t[1], t[2]);
  const TriangleMesh box = makeTriangleMesh(v, f, "box");
  const auto parts = meshParts(box, 30 * std::numbers::pi / 180);
  REQUIRE(parts.size() == 6);  // seen from inside every edge between faces is a 90 degree valley
  for (const auto& p : parts) CHECK(p.size() == 2);
  CHECK(meshParts(box, std::numbers::pi).size() == 1);  // a crease angle of 180 degrees keeps one part
  floorMesh(v, f, 0.05, 6, 1);
  CHECK(meshParts(makeTriangleMesh(v, f, "floor"), 0.0).size() == 1);  // flat: no crease at all
}

namespace {

// A sphere launched along x over a floor at y = 0, with friction: it slides, then rolls.
std::string slideScene(const std::string& floor) {
  return fmt::format(R"(
[simulation]
until = 0.4
dt = 2e-5
gravity = [0, -9.81, 0]
[grain]
density = 2500.0
kn = 2e4
ks = 2e4
restitution = 0.6
friction = 0.3
[walls]
kn = 2e4
ks = 2e4
restitution = 0.6
friction = 0.3
{}
[[particle]]
position = [-0.04, 0.00495, 0.011]
velocity = [0.25, 0, 0.05]
radius = 0.005
)",
                     floor);
}

}  // namespace

TEST_CASE("a grain sliding over a triangulated floor feels the same force as on a plane", "[mesh][physics]") {
  // 200 triangles of about 1 cm under a 5 mm sphere that slides 7 cm and rolls: it crosses
  // some 15 edges, each a change of the face that holds the contact. The force (normal and
  // the tangential spring carried across) must follow the plane's step for step.
  const std::string dir = test::scratchDir("mesh_slide");
  Points v;
  Faces f;
  floorMesh(v, f, 0.06, 10, 11);
  writeBinary(dir + "/floor.stl", v, f);  // float coordinates: the jitter rounds, the plane y = 0 stays
  World plane(
      parseScene(slideScene("[[wall]]\nname = \"floor\"\ntype = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n"),
                 "plane floor"));
  World mesh(parseScene(slideScene("[[wall]]\nname = \"floor\"\ntype = \"mesh\"\nfile = \"" + dir + "/floor.stl\"\n"),
                        "mesh floor"));
  double worst = 0.0, peak = 0.0;
  for (int k = 0; k < 20000; ++k) {
    REQUIRE(sound(plane.step()));
    REQUIRE(sound(mesh.step()));
    const Diagnostics a = plane.diagnostics(), b = mesh.diagnostics();
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(a.wallForce[c] - b.wallForce[c]));
      peak = std::max(peak, std::abs(a.wallForce[c]));
    }
  }
  INFO("largest force difference " << worst << " N of " << peak << " N");
  CHECK(worst <= 1e-6 * peak);
  const Particles& p = plane.particles();
  const Particles& q = mesh.particles();
  CHECK(q.px(0) == Approx(p.px(0)).margin(1e-9));
  CHECK(q.pz(0) == Approx(p.pz(0)).margin(1e-9));
  CHECK(q.vx[0] == Approx(p.vx[0]).margin(1e-7));
  // It rolls by now: 5/7 of the launch speed along the path.
  CHECK(std::hypot(q.vx[0], q.vz[0]) == Approx(5.0 / 7.0 * std::hypot(0.25, 0.05)).epsilon(2e-3));
  CHECK(q.px(0) > 0.02);
}

TEST_CASE("a grain in a mesh box's corner rests where it rests in a box of planes", "[mesh][physics]") {
  // A closed cube flipped to hold its grains splits into six faces, so a sphere pushed into a
  // corner by gravity along the diagonal feels the three faces there, as with three planes.
  const std::string dir = test::scratchDir("mesh_corner");
  Points v;
  Faces f;
  cube(v, f, 0.05);
  writeAscii(dir + "/box.stl", v, f);
  const std::string body = R"(
[simulation]
until = 0.5
gravity = [-3, -9.81, -2]
[grain]
density = 2500.0
kn = 2e4
restitution = 0.3
[walls]
kn = 2e4
restitution = 0.3
{}
[[particle]]
position = [0.02, 0.02, 0.02]
radius = 0.005
)";
  const std::string planes = R"([[wall]]
type = "plane"
point = [0, 0, 0]
normal = [1, 0, 0]
[[wall]]
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
[[wall]]
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
)";
  World a(parseScene(fmt::format(fmt::runtime(body), planes), "planes"));
  World b(sceneFile(dir + "/scene.toml",
                    fmt::format(fmt::runtime(body),
                                "[[wall]]\nname = \"box\"\ntype = \"mesh\"\ninside = true\nfile = \"box.stl\"\n")));
  CHECK(b.walls().size() == 6);
  for (World* w : {&a, &b})
    while (w->time() < 0.5) REQUIRE(sound(w->step()));
  const Particles& p = a.particles();
  const Particles& q = b.particles();
  // At rest against three faces: each overlap is m g_a / k_n.
  const double m = 2500.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.005, 3);
  CHECK(p.px(0) == Approx(0.005 - m * 3.0 / 2e4).epsilon(1e-3));
  CHECK(q.px(0) == Approx(p.px(0)).epsilon(1e-9));
  CHECK(q.py(0) == Approx(p.py(0)).epsilon(1e-9));
  CHECK(q.pz(0) == Approx(p.pz(0)).epsilon(1e-9));
}

TEST_CASE("mesh wall fields: a relative file is the scene's, errors name the field", "[mesh][scene][errors]") {
  const std::string dir = test::scratchDir("mesh_fields");
  Points v;
  Faces f;
  cube(v, f, 0.02, Eigen::Vector3d(-0.01, 0.0, -0.01));
  writeAscii(dir + "/peg.stl", v, f);
  const std::string scene = dir + "/scene.toml";
  auto wall = [&](const std::string& fields) {
    return "[[wall]]\nname = \"peg\"\ntype = \"mesh\"\n" + fields +
           "\n[[particle]]\nposition = [0, 0.05, 0]\nradius = 0.004\n";
  };
  const SceneSpec s = sceneFile(scene, wall("file = \"peg.stl\"\nscale = 2.0\noffset = [0, 0.01, 0]"));
  REQUIRE(s.walls.size() == 1);
  const Mesh& m = std::get<Mesh>(s.walls[0].shape);
  CHECK(m.mesh->vertices[farCorner(m.mesh->vertices)].isApprox(Eigen::Vector3d(0.02, 0.05, 0.02), 1e-15));
  // What a checkpoint keeps names the file wherever it is read from.
  CHECK_THAT(s.source, Catch::Contains("file = '" + dir + "/peg.stl'"));
  auto refused = [&](const std::string& fields, const std::string& what) {
    INFO(fields);
    CHECK_THROWS_WITH(sceneFile(scene, wall(fields)), Catch::Contains(what));
  };
  refused("", "wall[0].file: is required");
  refused("file = \"nothere.stl\"", "wall[0].file: " + dir + "/nothere.stl: cannot open mesh file");
  refused("file = \"peg.stl\"\ncrease_angle = 200", "wall[0].crease_angle: must be in [0, 180] degrees, got 200");
  refused("file = \"peg.stl\"\nscale = 0", "wall[0].scale: must be > 0");
  refused("file = \"peg.stl\"\nradius = 1", "wall[0].radius: unknown field for a mesh");
}

TEST_CASE("a run with a mesh wall restarts bit for bit from a checkpoint read elsewhere", "[mesh][checkpoint]") {
  const std::string dir = test::scratchDir("mesh_restart");
  Points v;
  Faces f;
  floorMesh(v, f, 0.06, 6, 5);
  writeAscii(dir + "/floor.stl", v, f);
  std::string text = slideScene("[[wall]]\nname = \"floor\"\ntype = \"mesh\"\nfile = \"floor.stl\"\n");
  World a(sceneFile(dir + "/scene.toml", text));
  for (int k = 0; k < 3000; ++k) REQUIRE(sound(a.step()));
  a.writeCheckpoint(dir + "/state.bin");
  // Read from another working folder: the checkpoint's scene names the mesh by its full path.
  const std::filesystem::path here = std::filesystem::current_path();
  std::filesystem::current_path("/");
  World b = World::readCheckpoint(dir + "/state.bin");
  std::filesystem::current_path(here);
  for (int k = 0; k < 3000; ++k) {
    REQUIRE(sound(a.step()));
    REQUIRE(sound(b.step()));
  }
  CHECK(a.stateHash() == b.stateHash());
}
