#pragma once
/// The measure files a scene with `[output] measures = true` gets beside series.csv:
///   exits.csv       id,tag,fill_time_s,exit_time_s,exit_x_m: one row per grain that left
///   residence.csv   tag,bin_start_s,bin_end_s,grains: residence-time histogram per batch
///   mixing.csv      time_s,lacey,grains,cells: Lacey's index over the whole bed
///   mixing_rows.csv time_s,y_min_m,y_max_m,lacey,grains,cells: the same per row of cells
///   histogram.csv   bin_low_m,bin_high_m,grains,fraction,binomial: [output] histogram's bins
///   surface.csv     time_s,angle_deg,columns: the free surface's angle ([output] surface_every)
///   measures.json   the summary (flow rate, residence, FIFO, stalls, blocked, final Lacey,
///                   the bed's front, the histogram, the surface angle's mean and spread)
/// Each file is written whole under a temporary name and renamed into place.
#include <string>

#include "core/analysis/discharge.hpp"
#include "core/analysis/mixing.hpp"
#include "core/analysis/surface.hpp"

namespace dem {

/// Writes the files above into the folder `dir`; mixing and surface may be null (no mixing or
/// surface files, and lacey_final or surface_angle_deg is null).
void writeMeasures(const std::string& dir, const World& w, const DischargeMeasures& d, const MixingProbe* mixing,
                   const SurfaceProbe* surface = nullptr);

/// The summary as JSON (what measures.json holds).
std::string measuresJson(const World& w, const DischargeMeasures& d, const MixingProbe* mixing,
                         const SurfaceProbe* surface = nullptr);

}  // namespace dem
