#pragma once
/// Output files of a run: VTK PolyData snapshots (ParaView, OVITO) and the CSV time series.
#include <cstdio>
#include <string>

#include "core/world.hpp"

namespace dem {

/// Writes the grains as a .vtp file (points with radius, tag, id, velocity), atomically. Split
/// over processes, a collective: rank 0 writes every process's grains.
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
