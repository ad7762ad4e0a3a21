#include "core/geometry/triangle_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <numeric>
#include <sstream>
#include <utility>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/io/files.hpp"

namespace dem {

namespace {

// Triangles as loose corners, three per triangle, before welding.
using Corners = std::vector<Eigen::Vector3d>;

Corners readBinary(const std::string& bytes) {
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);
  Corners out;
  out.reserve(3 * static_cast<std::size_t>(count));
  for (std::uint32_t t = 0; t < count; ++t) {
    const char* rec = bytes.data() + 84 + 50 * static_cast<std::size_t>(t);
    for (int v = 0; v < 3; ++v) {
      float xyz[3];
      std::memcpy(xyz, rec + 12 + 12 * v, 12);  // after the facet normal, which the winding replaces
      out.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
  }
  return out;
}

// ASCII STL: "facet normal ... outer loop vertex x y z (x3) endloop endfacet", repeated, in one
// or more "solid NAME ... endsolid" blocks (CAD exports write a block per body: all are read).
// Only the vertices matter (the winding gives the normal); the keywords are checked so a text
// file that is not an STL is refused rather than read as nothing.
Corners readAscii(const std::string& bytes, const std::string& path) {
  std::istringstream in(bytes);
  std::string word;
  Corners out;
  std::size_t line = 1;
  auto fail = [&](const std::string& what) {
    throw Error(fmt::format("{}: not a valid ASCII STL ({} near line {})", path, what, line));
  };
  // Counts the lines of what was skipped, for messages.
  auto next = [&](std::string& w) -> bool {
    while (in.peek() != EOF && std::isspace(in.peek())) {
      if (in.get() == '\n') ++line;
    }
    return static_cast<bool>(in >> w);
  };
  if (!next(word) || word != "solid") fail("it does not start with 'solid'");
  std::getline(in, word);  // the solid's name
  ++line;
  while (next(word)) {
    if (word == "endsolid") {
      std::getline(in, word);  // the name again, if any
      ++line;
      if (!next(word)) return out;
      if (word != "solid") fail(fmt::format("'{}' after 'endsolid' where only another 'solid' may follow", word));
      std::getline(in, word);
      ++line;
      continue;
    }
    if (word != "facet") fail(fmt::format("'{}' where 'facet' or 'endsolid' was expected", word));
    std::getline(in, word);  // normal ni nj nk
    ++line;
    if (!next(word) || word != "outer" || !next(word) || word != "loop") fail("no 'outer loop'");
    for (int v = 0; v < 3; ++v) {
      if (!next(word) || word != "vertex") fail("a facet with fewer than 3 vertices");
      double xyz[3];
      for (double& c : xyz) {
        // strtod, not >>: "nan" and "inf" read as numbers, refused as non-finite later.
        char* end = nullptr;
        if (!next(word) || (c = std::strtod(word.c_str(), &end), end != word.c_str() + word.size()))
          fail("a vertex without three numbers");
      }
      out.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    if (!next(word) || word != "endloop") fail("a facet with more than 3 vertices, or no 'endloop'");
    if (!next(word) || word != "endfacet") fail("no 'endfacet'");
  }
  fail("no 'endsolid'");
  return out;
}

// A key of a double's bits: vertices weld where their coordinates are the same numbers.
std::array<std::uint64_t, 3> bitsOf(const Eigen::Vector3d& v) {
  std::array<std::uint64_t, 3> k{};
  for (int a = 0; a < 3; ++a) {
    const double c = v[a] == 0.0 ? 0.0 : v[a];  // -0 and +0 weld
    std::memcpy(&k[a], &c, 8);
  }
  return k;
}

}  // namespace

TriangleMesh makeTriangleMesh(std::vector<Eigen::Vector3d> vertices, std::vector<std::array<std::uint32_t, 3>> faces,
                              const std::string& name) {
  TriangleMesh m;
  m.file = name;
  m.vertices = std::move(vertices);
  for (std::size_t v = 0; v < m.vertices.size(); ++v)
    if (!m.vertices[v].allFinite()) throw Error(fmt::format("{}: vertex {} has a non-finite coordinate", name, v));
  // Faces of zero area carry no surface: dropped (CAD exports hold slivers of repeated vertices).
  for (const auto& f : faces) {
    for (std::uint32_t v : f)
      if (v >= m.vertices.size())
        throw Error(fmt::format("{}: a face names vertex {} of {}", name, v, m.vertices.size()));
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) continue;
    const Eigen::Vector3d& a = m.vertices[f[0]];
    const Eigen::Vector3d n = (m.vertices[f[1]] - a).cross(m.vertices[f[2]] - a);
    if (!(n.norm() > 0.0)) continue;
    m.faces.push_back(f);
    m.faceNormal.push_back(n.normalized());
  }
  if (m.faces.empty()) throw Error(fmt::format("{}: the mesh has no triangle of non-zero area", name));

  // Neighbours across each edge, and the winding check: two faces sharing an edge must run it
  // in opposite directions. An edge of one face is the open boundary; of three or more, a seam
  // where the side is not defined. Both keep no neighbour and no sign.
  const std::size_t nf = m.faces.size();
  m.neighbour.assign(nf, {TriangleMesh::kNone, TriangleMesh::kNone, TriangleMesh::kNone});
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> edges;  // (lo, hi) -> 3 f + k
  for (std::uint32_t f = 0; f < nf; ++f)
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t a = m.faces[f][k], b = m.faces[f][(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back(3 * f + k);
    }
  std::vector<std::uint8_t> openVertex(m.vertices.size(), 0);
  for (const auto& [key, uses] : edges) {
    if (uses.size() == 2) {
      const std::uint32_t f = uses[0] / 3, k = uses[0] % 3, g = uses[1] / 3, l = uses[1] % 3;
      if (m.faces[f][k] == m.faces[g][l])
        throw Error(
            fmt::format("{}: triangles {} and {} run their shared edge the same way: the faces must all be "
                        "counter-clockwise seen from the same side",
                        name, f, g));
      m.neighbour[f][k] = g;
      m.neighbour[g][l] = f;
    } else {
      openVertex[key.first] = openVertex[key.second] = 1;
    }
  }
  // Pseudonormals: an edge's is the sum of its two faces' normals; a vertex's the sum of its
  // faces' normals weighted by the face's angle at it. Zero on the open boundary and seams.
  m.edgeNormal.assign(nf, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  m.vertexNormal.assign(m.vertices.size(), Eigen::Vector3d::Zero());
  for (std::uint32_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t g = m.neighbour[f][k];
      if (g != TriangleMesh::kNone) m.edgeNormal[f][k] = (m.faceNormal[f] + m.faceNormal[g]).normalized();
      const Eigen::Vector3d& p = m.vertices[m.faces[f][k]];
      const Eigen::Vector3d e1 = (m.vertices[m.faces[f][(k + 1) % 3]] - p).normalized();
      const Eigen::Vector3d e2 = (m.vertices[m.faces[f][(k + 2) % 3]] - p).normalized();
      m.vertexNormal[m.faces[f][k]] += std::acos(std::clamp(e1.dot(e2), -1.0, 1.0)) * m.faceNormal[f];
    }
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    const double len = m.vertexNormal[v].norm();
    m.vertexNormal[v] =
        openVertex[v] || !(len > 0.0) ? Eigen::Vector3d::Zero() : Eigen::Vector3d(m.vertexNormal[v] / len);
  }
  return m;
}

TriangleMesh readStl(const std::string& path, double scale, const Eigen::Vector3d& offset, bool flip) {
  const std::string bytes = readFile(path, "mesh file");
  // Binary when the size matches the header's triangle count (binary files may start with
  // "solid" too); else ASCII, which must start with "solid".
  Corners corners;
  std::uint32_t count = 0;
  if (bytes.size() >= 84) std::memcpy(&count, bytes.data() + 80, 4);
  if (bytes.size() >= 84 && bytes.size() == 84 + 50 * static_cast<std::size_t>(count)) {
    corners = readBinary(bytes);
  } else if (bytes.compare(0, 5, "solid") == 0 && bytes.find('\0') == std::string::npos) {
    corners = readAscii(bytes, path);
  } else if (bytes.size() >= 84) {
    throw Error(
        fmt::format("{}: not an STL file: {} bytes, where a binary STL of {} triangles has {} (truncated?), and not "
                    "ASCII text starting with 'solid'",
                    path, bytes.size(), count, 84 + 50 * static_cast<std::size_t>(count)));
  } else {
    throw Error(fmt::format("{}: not an STL file ({} bytes, shorter than a binary STL's header)", path, bytes.size()));
  }
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
  std::map<std::array<std::uint64_t, 3>, std::uint32_t> index;
  for (std::size_t t = 0; t + 2 < corners.size(); t += 3) {
    std::array<std::uint32_t, 3> f{};
    for (int v = 0; v < 3; ++v) {
      const Eigen::Vector3d& c = corners[t + v];
      if (!c.allFinite()) throw Error(fmt::format("{}: triangle {} has a non-finite coordinate", path, t / 3));
      const Eigen::Vector3d x = scale * c + offset;
      const auto [it, fresh] = index.try_emplace(bitsOf(x), static_cast<std::uint32_t>(vertices.size()));
      if (fresh) vertices.push_back(x);
      f[v] = it->second;
    }
    if (flip) std::swap(f[1], f[2]);
    faces.push_back(f);
  }
  return makeTriangleMesh(std::move(vertices), std::move(faces), path);
}

std::vector<std::vector<std::uint32_t>> meshParts(const TriangleMesh& mesh, double creaseAngle) {
  const std::size_t nf = mesh.faces.size();
  std::vector<std::uint32_t> root(nf);
  std::iota(root.begin(), root.end(), 0u);
  auto find = [&](std::uint32_t f) {
    while (root[f] != f) f = root[f] = root[root[f]];
    return f;
  };
  const double cosCrease = std::cos(creaseAngle);
  for (std::uint32_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t g = mesh.neighbour[f][k];
      if (g == TriangleMesh::kNone || g < f) continue;
      // Concave seen from the grains: g's far corner lies in front of f's plane.
      const std::uint32_t a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3];
      std::uint32_t c = mesh.faces[g][0];
      for (std::uint32_t v : mesh.faces[g])
        if (v != a && v != b) c = v;
      const Eigen::Vector3d& pa = mesh.vertices[a];
      const double rise = (mesh.vertices[c] - pa).dot(mesh.faceNormal[f]);
      const double scale = (mesh.vertices[c] - pa).norm();
      const bool concave = rise > 1e-12 * scale;
      if (concave && mesh.faceNormal[f].dot(mesh.faceNormal[g]) < cosCrease) continue;
      const std::uint32_t rf = find(f), rg = find(g);
      if (rf != rg) root[std::max(rf, rg)] = std::min(rf, rg);
    }
  std::vector<std::vector<std::uint32_t>> parts;
  std::vector<std::uint32_t> partOf(nf, TriangleMesh::kNone);
  for (std::uint32_t f = 0; f < nf; ++f) {
    const std::uint32_t r = find(f);
    if (partOf[r] == TriangleMesh::kNone) {
      partOf[r] = static_cast<std::uint32_t>(parts.size());
      parts.emplace_back();
    }
    parts[partOf[r]].push_back(f);
  }
  return parts;
}

}  // namespace dem
