#pragma once
/// Triangle meshes for walls: STL files read (ASCII and binary), welded into shared vertices,
/// checked for a consistent winding, given the normals a signed distance needs, and split into
/// the parts a grain touches one point of (see meshParts).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace dem {

/// A welded triangle mesh, counter-clockwise seen from the side the grains live on. Beside the
/// faces it holds the angle-weighted pseudonormals of edges and vertices (Baerentzen and Aanaes,
/// IEEE TVCG 11(3), 2005): the sign of (x - closest point) against the closest feature's
/// pseudonormal says whether x is in front of a closed surface or behind it. A feature on the
/// open boundary of the mesh has no sign: its pseudonormal is zero, and a point near it counts
/// as in front.
struct TriangleMesh {
  std::string file;                                        // where it was read from (messages)
  std::vector<Eigen::Vector3d> vertices;                   // m
  std::vector<std::array<std::uint32_t, 3>> faces;         // vertex indices, counter-clockwise
  std::vector<Eigen::Vector3d> faceNormal;                 // unit, towards the grains
  std::vector<std::array<Eigen::Vector3d, 3>> edgeNormal;  // per face: edge k from vertex k to k + 1
  std::vector<Eigen::Vector3d> vertexNormal;               // per vertex
  std::vector<std::array<std::uint32_t, 3>> neighbour;     // per face: the face across edge k (kNone)
  static constexpr std::uint32_t kNone = 0xffffffffu;
};

/// Reads an ASCII or binary STL file (binary unless it starts with "solid" and parses as ASCII),
/// scales it about the origin, then offsets it (m), welds vertices with the same coordinates,
/// drops triangles of zero area, reverses the winding when `flip` (grains inside a closed mesh
/// whose normals point out), and fills the normals. Throws dem::Error naming the file: it cannot
/// be read, is truncated or malformed, holds a non-finite coordinate or no triangle of non-zero
/// area, or two faces wind a shared edge the same way (the faces do not agree on a side).
TriangleMesh readStl(const std::string& path, double scale, const Eigen::Vector3d& offset, bool flip);

/// Builds a mesh from vertices and faces in memory (tests, generated shapes): the same welding
/// of faces into neighbours, checks and normals as readStl. `name` stands for the file in messages.
TriangleMesh makeTriangleMesh(std::vector<Eigen::Vector3d> vertices, std::vector<std::array<std::uint32_t, 3>> faces,
                              const std::string& name);

/// The faces of `mesh` grouped into parts, each ascending, the parts ordered by their first face.
/// Faces meet in one part across every shared edge except a concave one (seen from the grains)
/// whose faces turn by more than creaseAngle (rad): a grain touches each part at one point (its
/// closest), so a grain in a box's corner feels each face that holds it, while one sliding over
/// a smooth or convex stretch feels one contact that moves across the edges without a jump.
std::vector<std::vector<std::uint32_t>> meshParts(const TriangleMesh& mesh, double creaseAngle);

}  // namespace dem
