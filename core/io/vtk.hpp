#pragma once
/// Output files of a run: VTK PolyData snapshots (ParaView, OVITO) and the CSV time series.
#include <cstdio>
#include <string>

#include "core/world.hpp"

namespace dem {

/// Writes the grains as a .vtp file (points with radius, tag, id, velocity), atomically. Split
/// over processes, a collective: each process writes its own grains as a piece (rank r of
/// snapshot_00001.vtp: snapshot_00001_r.vtp), and rank 0 the parallel file that names them,
/// `path` with .pvtp for .vtp (ParaView opens it as one data set). A failure on any process is
/// an Error on all.
void writeVtp(const World& world, const std::string& path);

/// series.csv: one row per call, flushed, so an interrupted run keeps what it wrote.
class SeriesWriter {
 public:
  /// Opens (truncating, or appending on a restart) and writes the header when new. An empty
  /// path writes nothing (a process that is not rank 0: row() still takes its reductions).
  SeriesWriter(const std::string& path, bool append);
  ~SeriesWriter();
  SeriesWriter(const SeriesWriter&) = delete;
  SeriesWriter& operator=(const SeriesWriter&) = delete;
  /// time, particles, kinetic energy, discharged, max overlap, contacts, then the energy
  /// account (EnergyBudget: potential, elastic, wall work, inserted, removed, dissipated);
  /// returns the account (on every process).
  EnergyBudget row(const World& world);

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
};

}  // namespace dem
