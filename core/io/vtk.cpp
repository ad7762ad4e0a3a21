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
  std::fprintf(f, "        <DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"ascii\">\n", type, name, comps);
  for (std::size_t i = 0; i < n; ++i) value(f, i);
  std::fprintf(f, "        </DataArray>\n");
}
}  // namespace

void writeVtp(const World& world, const std::string& path) {
  if (world.distributed()) {
    if (std::optional<World> whole = world.gathered()) writeVtp(*whole, path);
    return;
  }
  const Particles& p = world.particles();
  std::size_t n = p.size();
  std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw Error(fmt::format("{}: cannot write VTK file: {}", tmp, std::strerror(errno)));
  std::fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
  std::fprintf(f, "  <PolyData>\n    <Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n", n);
  std::fprintf(f, "      <Points>\n");
  dataArray(f, "Float64", "Points", 3, n, [&](std::FILE* o, std::size_t i) { std::fprintf(o, "%.9g %.9g %.9g\n", p.px(i), p.py(i), p.pz(i)); });
  std::fprintf(f, "      </Points>\n      <PointData Scalars=\"radius\">\n");
  dataArray(f, "Float32", "radius", 1, n, [&](std::FILE* o, std::size_t i) { std::fprintf(o, "%.6g\n", double(p.rec[i].radius)); });
  dataArray(f, "Int32", "tag", 1, n, [&](std::FILE* o, std::size_t i) { std::fprintf(o, "%d\n", p.tag[i]); });
  dataArray(f, "UInt32", "id", 1, n, [&](std::FILE* o, std::size_t i) { std::fprintf(o, "%u\n", p.id[i]); });
  dataArray(f, "Float32", "velocity", 3, n, [&](std::FILE* o, std::size_t i) {
    std::fprintf(o, "%.6g %.6g %.6g\n", p.vx[i], p.vy[i], p.vz[i]);
  });
  std::fprintf(f, "      </PointData>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
  bool ok = std::ferror(f) == 0;
  ok = std::fclose(f) == 0 && ok;
  if (!ok) throw Error(fmt::format("{}: writing VTK file failed: {}", tmp, std::strerror(errno)));
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(fmt::format("{}: cannot rename into place: {}", path, ec.message()));
}

SeriesWriter::SeriesWriter(const std::string& path, bool append) : path_(path) {
  if (path.empty()) return;
  f_ = std::fopen(path.c_str(), append ? "a" : "w");
  if (!f_) throw Error(fmt::format("{}: cannot write series: {}", path, std::strerror(errno)));
  if (!append)
    std::fprintf(f_, "time_s,particles,kinetic_energy_J,discharged,max_overlap_m,contacts,potential_energy_J,"
                     "elastic_energy_J,wall_work_J,inserted_energy_J,removed_energy_J,dissipated_energy_J\n");
}

SeriesWriter::~SeriesWriter() {
  if (f_) std::fclose(f_);
}

EnergyBudget SeriesWriter::row(const World& w) {
  Diagnostics d = w.diagnostics();
  EnergyBudget e = w.energies();
  if (!f_) return e;
  std::fprintf(f_, "%.6f,%zu,%.9g,%zu,%.6g,%zu,%.12g,%.9g,%.9g,%.12g,%.12g,%.9g\n", w.time(), w.grainCount(), d.kineticEnergy,
               d.discharged, d.maxOverlap, d.contacts, e.potential, e.elastic, e.wallWork, e.inserted, e.removed, e.dissipated());
  if (std::fflush(f_) != 0) throw Error(fmt::format("{}: writing series failed: {}", path_, std::strerror(errno)));
  return e;
}

}  // namespace dem
