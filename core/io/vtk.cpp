#include "core/io/vtk.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>

#include "core/error.hpp"

namespace dem {

namespace {
template <class F>
void dataArray(std::FILE* f, const char* type, const char* name, int comps, std::size_t n, F&& value) {
  std::fprintf(f, "        <DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"ascii\">\n", type,
               name, comps);
  for (std::size_t i = 0; i < n; ++i) value(f, i);
  std::fprintf(f, "        </DataArray>\n");
}
}  // namespace

namespace {

// Closes f, written to tmp, and renames it to path; on a failure removes tmp (nothing half
// written is left) and throws.
void finish(std::FILE* f, const std::string& tmp, const std::string& path) {
  bool ok = std::ferror(f) == 0;
  ok = std::fclose(f) == 0 && ok;
  const int err = errno;
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw Error(fmt::format("{}: writing VTK file failed: {}", tmp, std::strerror(err)));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw Error(fmt::format("{}: cannot rename into place: {}", path, ec.message()));
  }
}

// The grains [first, last) of p as one .vtp file, atomically (a temporary renamed into place).
void writePiece(const Particles& p, std::size_t first, std::size_t last, const std::string& path) {
  const std::size_t n = last - first;
  std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw Error(fmt::format("{}: cannot write VTK file: {}", tmp, std::strerror(errno)));
  std::fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
  std::fprintf(f,
               "  <PolyData>\n    <Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
               "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
               n);
  std::fprintf(f, "      <Points>\n");
  const auto at = [first](std::size_t k) { return first + k; };
  dataArray(f, "Float64", "Points", 3, n, [&](std::FILE* o, std::size_t k) {
    std::fprintf(o, "%.9g %.9g %.9g\n", p.px(at(k)), p.py(at(k)), p.pz(at(k)));
  });
  std::fprintf(f, "      </Points>\n      <PointData Scalars=\"radius\">\n");
  dataArray(f, "Float32", "radius", 1, n,
            [&](std::FILE* o, std::size_t k) { std::fprintf(o, "%.6g\n", double(p.rec[at(k)].radius)); });
  dataArray(f, "Int32", "tag", 1, n, [&](std::FILE* o, std::size_t k) { std::fprintf(o, "%d\n", p.tag[at(k)]); });
  dataArray(f, "UInt32", "id", 1, n, [&](std::FILE* o, std::size_t k) { std::fprintf(o, "%u\n", p.id[at(k)]); });
  dataArray(f, "Float32", "velocity", 3, n, [&](std::FILE* o, std::size_t k) {
    std::fprintf(o, "%.6g %.6g %.6g\n", p.vx[at(k)], p.vy[at(k)], p.vz[at(k)]);
  });
  std::fprintf(f, "      </PointData>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
  finish(f, tmp, path);
}

// The parallel file that names the pieces (their names relative to it) and their arrays.
void writeManifest(const std::string& path, const std::vector<std::string>& pieces) {
  std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw Error(fmt::format("{}: cannot write VTK file: {}", tmp, std::strerror(errno)));
  std::fprintf(f,
               "<?xml version=\"1.0\"?>\n<VTKFile type=\"PPolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
  std::fprintf(f, "  <PPolyData GhostLevel=\"0\">\n");
  std::fprintf(
      f,
      "    <PPoints>\n      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>\n    </PPoints>\n");
  std::fprintf(f, "    <PPointData Scalars=\"radius\">\n");
  std::fprintf(f, "      <PDataArray type=\"Float32\" Name=\"radius\" NumberOfComponents=\"1\"/>\n");
  std::fprintf(f, "      <PDataArray type=\"Int32\" Name=\"tag\" NumberOfComponents=\"1\"/>\n");
  std::fprintf(f, "      <PDataArray type=\"UInt32\" Name=\"id\" NumberOfComponents=\"1\"/>\n");
  std::fprintf(f, "      <PDataArray type=\"Float32\" Name=\"velocity\" NumberOfComponents=\"3\"/>\n");
  std::fprintf(f, "    </PPointData>\n");
  for (const std::string& piece : pieces) std::fprintf(f, "    <Piece Source=\"%s\"/>\n", piece.c_str());
  std::fprintf(f, "  </PPolyData>\n</VTKFile>\n");
  finish(f, tmp, path);
}

// Every process learns whether any failed (a collective: it also orders the writes). Then
// each removes what it wrote of the snapshot (`written`: nothing half done is left), and the one
// that failed rethrows its own error, the others name the snapshot.
void agreeOnFailure(const World& world, const std::string& error, const std::string& what, const std::string& written) {
  std::uint8_t failed = error.empty() ? 0 : 1;
  world.anyOf(&failed, 1);
  if (!failed) return;
  std::error_code ignored;
  if (!written.empty()) std::filesystem::remove(written, ignored);
  if (!error.empty()) throw Error(error);
  throw Error(fmt::format("{}: another process could not write its part", what));
}

}  // namespace

void writeVtp(const World& world, const std::string& path) {
  if (!world.distributed()) {
    writePiece(world.particles(), 0, world.particles().size(), path);
    return;
  }
  // Split over processes: each writes its own grains as a piece beside the parallel file,
  // which rank 0 writes once every piece is in place (no gather: each process holds only its
  // share). The pieces in rank order hold the grains in one process's storage order.
  // snapshot_00001.vtp -> snapshot_00001.pvtp naming snapshot_00001_0.vtp, _1.vtp, ...
  const std::string stem =
      path.size() > 4 && path.substr(path.size() - 4) == ".vtp" ? path.substr(0, path.size() - 4) : path;
  const std::string manifest = stem + ".pvtp";
  const auto pieceOf = [&stem](int rank) { return fmt::format("{}_{}.vtp", stem, rank); };
  const auto [first, last] = world.ownRange();
  const std::string piece = pieceOf(world.rank());
  std::string error;
  try {
    writePiece(world.particles(), first, last, piece);
  } catch (const Error& e) { error = e.what(); }
  agreeOnFailure(world, error, manifest, error.empty() ? piece : std::string());
  error.clear();
  if (world.rank() == 0) {
    std::vector<std::string> pieces;
    for (int r = 0; r < world.ranks(); ++r) pieces.push_back(std::filesystem::path(pieceOf(r)).filename().string());
    try {
      writeManifest(manifest, pieces);
    } catch (const Error& e) { error = e.what(); }
  }
  agreeOnFailure(world, error, manifest, piece);
}

SeriesWriter::SeriesWriter(const std::string& path, bool append) : path_(path) {
  if (path.empty()) return;
  f_ = std::fopen(path.c_str(), append ? "a" : "w");
  if (!f_) throw Error(fmt::format("{}: cannot write series: {}", path, std::strerror(errno)));
  if (!append)
    std::fprintf(f_,
                 "time_s,particles,kinetic_energy_J,discharged,max_overlap_m,contacts,potential_energy_J,"
                 "elastic_energy_J,wall_work_J,inserted_energy_J,removed_energy_J,dissipated_energy_J\n");
}

SeriesWriter::~SeriesWriter() {
  if (f_) std::fclose(f_);
}

EnergyBudget SeriesWriter::row(const World& w) {
  Diagnostics d = w.diagnostics();
  EnergyBudget e = w.energies();
  if (!f_) return e;
  std::fprintf(f_, "%.6f,%zu,%.9g,%zu,%.6g,%zu,%.12g,%.9g,%.9g,%.12g,%.12g,%.9g\n", w.time(), w.grainCount(),
               d.kineticEnergy, d.discharged, d.maxOverlap, d.contacts, e.potential, e.elastic, e.wallWork, e.inserted,
               e.removed, e.dissipated());
  if (std::fflush(f_) != 0) throw Error(fmt::format("{}: writing series failed: {}", path_, std::strerror(errno)));
  return e;
}

}  // namespace dem
