#include "core/io/measures.hpp"

#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "core/analysis/profile.hpp"
#include "core/error.hpp"
#include "core/io/files.hpp"
#include "core/io/json.hpp"

namespace dem {

namespace {

/// A number for CSV: 9 significant digits, empty when not finite.
std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.9g}", v) : ""; }

std::string lacey(const LaceyResult& r) { return fmt::format("{},{},{}", num(r.index), r.grains, r.cells); }

/// The scene's histogram of the final x positions, if it asks for one.
std::optional<PositionHistogram> sceneHistogram(const World& w) {
  const OutputSpec& o = w.spec().output;
  if (o.histogramBins < 1) return std::nullopt;
  return histogramX(w.particles(), o.histogramX0, o.histogramX1, o.histogramBins);
}

/// The histogram as a JSON object: edges, counts, the grains outside, and the binomial of
/// bins - 1 rows (what an ideal Galton board with one bin per path end gives).
std::string histogramJson(const std::optional<PositionHistogram>& h) {
  if (!h) return "null";
  std::string counts, binomial;
  const std::vector<double> b = binomialHalf(static_cast<int>(h->counts.size()) - 1);
  for (std::size_t k = 0; k < h->counts.size(); ++k) {
    counts += fmt::format("{}{}", k ? ", " : "", h->counts[k]);
    binomial += fmt::format("{}{}", k ? ", " : "", jsonNumber(b[k], 9));
  }
  return fmt::format(
      "{{\"x0_m\": {}, \"x1_m\": {}, \"counts\": [{}], \"below\": {}, \"above\": {}, \"binomial\": [{}]}}",
      jsonNumber(h->x0, 9), jsonNumber(h->x1, 9), counts, h->below, h->above, binomial);
}

}  // namespace

std::string measuresJson(const World& w, const DischargeMeasures& d, const MixingProbe* mixing,
                         const SurfaceProbe* surface) {
  auto n = [](double v) { return jsonNumber(v, 9); };
  std::string batches;
  for (const ResidenceStats& b : d.residence.batches)
    batches += fmt::format("{}{{\"tag\": {}, \"grains\": {}, \"mean_s\": {}, \"spread_s\": {}}}",
                           batches.empty() ? "" : ", ", b.tag, b.count, n(b.mean), n(b.stddev));
  std::string stalls;
  for (const Stall& s : d.stalls)
    stalls += fmt::format("{}{{\"start_s\": {}, \"end_s\": {}}}", stalls.empty() ? "" : ", ", n(s.start), n(s.end));
  const bool hasResidence = d.residence.all.count > 0;
  double laceyFinal = kNaN;
  double spreadFinal = kNaN;
  if (mixing && !mixing->samples().empty()) {
    laceyFinal = mixing->samples().back().all.index;
    spreadFinal = mixing->samples().back().spreadRatio;
  }
  std::string held = "null";
  if (d.blocked) {
    held = fmt::format("{{\"x_m\": {}, \"y_m\": {}, \"wall\": {}}}", n(d.heldX), n(d.heldY), jsonString(d.heldWall));
  }
  return fmt::format(
      "{{\"scene\": {}, \"time_s\": {}, \"grains_placed\": {}, \"grains_exited\": {}, \"grains_above_outlet\": {}, "
      "\"blocked\": {}, "
      "\"blocked_threshold_grains\": {}, \"held_at\": {}, \"jam_window_s\": {}, \"watch_start_s\": {}, \"stalls\": "
      "[{}], "
      "\"flow_rate_grains_per_s\": {}, \"flow_rate_kg_per_s\": {}, \"residence_mean_s\": {}, \"residence_spread_s\": "
      "{}, "
      "\"residence_batches\": [{}], \"fifo_index\": {}, \"fifo_out_of_order\": {}, \"fifo_rank_correlation\": {}, "
      "\"lacey_final\": {}, "
      "\"large_over_small_distance_final\": {}, \"front_x_m\": {}, \"histogram\": {}, \"surface_angle_deg\": {}, "
      "\"surface_angle_spread_deg\": {}, \"surface_samples\": {}}}\n",
      jsonString(w.spec().name), n(w.time()), d.placed, d.exited, d.above, d.blocked ? 1 : 0, d.blockedGrains, held,
      n(d.jamWindow), n(d.watchStart), stalls, n(d.flowRate), n(d.massFlowRate),
      hasResidence ? n(d.residence.all.mean) : "null", hasResidence ? n(d.residence.all.stddev) : "null", batches,
      n(d.fifo.gamma), n(d.fifo.outOfOrder), n(d.fifo.rankCorrelation), n(laceyFinal), n(spreadFinal),
      n(frontX(w.particles())), histogramJson(sceneHistogram(w)), surface ? n(surface->meanDeg()) : "null",
      surface ? n(surface->spreadDeg()) : "null", surface ? surface->samples().size() : 0);
}

void writeMeasures(const std::string& dir, const World& w, const DischargeMeasures& d, const MixingProbe* mixing,
                   const SurfaceProbe* surface) {
  std::string exits = "id,tag,fill_time_s,exit_time_s,exit_x_m\n";
  for (const ExitRecord& e : w.exits())
    exits +=
        fmt::format("{},{},{},{},{}\n", e.id, e.tag, num(fillTime(w.spec().emitters, e.tag)), num(e.time), num(e.x));
  writeFileAtomically(dir + "/exits.csv", exits);

  std::string residence = "tag,bin_start_s,bin_end_s,grains\n";
  const ResidenceHistogram& h = d.histogram;
  for (std::size_t b = 0; b < h.tags.size(); ++b)
    for (std::size_t k = 0; k < h.counts[b].size(); ++k)
      residence += fmt::format("{},{},{},{}\n", h.tags[b], num(static_cast<double>(k) * h.binWidth),
                               num(static_cast<double>(k + 1) * h.binWidth), h.counts[b][k]);
  writeFileAtomically(dir + "/residence.csv", residence);

  if (mixing) {
    // Labels by size add the radial spread ratio of large over small grains.
    const bool bySize = mixing->labelledBy() == OutputSpec::MixingLabel::Size;
    std::string all = bySize ? "time_s,lacey,grains,cells,large_over_small_distance\n" : "time_s,lacey,grains,cells\n";
    std::string rows = "time_s,y_min_m,y_max_m,lacey,grains,cells\n";
    const MixingGrid& g = mixing->grid();
    for (const MixingSample& s : mixing->samples()) {
      all += bySize ? fmt::format("{},{},{}\n", num(s.time), lacey(s.all), num(s.spreadRatio))
                    : fmt::format("{},{}\n", num(s.time), lacey(s.all));
      for (std::size_t r = 0; r < s.rows.size(); ++r)
        rows += fmt::format("{},{},{},{}\n", num(s.time), num(g.bottom + static_cast<double>(r) * g.cell),
                            num(g.bottom + static_cast<double>(r + 1) * g.cell), lacey(s.rows[r]));
    }
    writeFileAtomically(dir + "/mixing.csv", all);
    writeFileAtomically(dir + "/mixing_rows.csv", rows);
  }
  if (const auto bins = sceneHistogram(w)) {
    const PositionHistogram& hx = *bins;
    std::string csv = "bin_low_m,bin_high_m,grains,fraction,binomial\n";
    const std::vector<double> b = binomialHalf(static_cast<int>(hx.counts.size()) - 1);
    std::size_t in = 0;
    for (std::size_t c : hx.counts) in += c;
    for (std::size_t k = 0; k < hx.counts.size(); ++k)
      csv += fmt::format("{},{},{},{},{}\n", num(hx.binLow(k)), num(hx.binHigh(k)), hx.counts[k],
                         num(in ? static_cast<double>(hx.counts[k]) / static_cast<double>(in) : kNaN), num(b[k]));
    writeFileAtomically(dir + "/histogram.csv", csv);
  }
  if (surface) {
    std::string csv = "time_s,angle_deg,columns\n";
    for (const SurfaceSample& s : surface->samples())
      csv += fmt::format("{},{},{}\n", num(s.time), num(s.line.angleDeg), s.line.columns);
    writeFileAtomically(dir + "/surface.csv", csv);
  }
  writeFileAtomically(dir + "/measures.json", measuresJson(w, d, mixing, surface));
}

}  // namespace dem
