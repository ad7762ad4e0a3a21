#pragma once
/// Parameter sweeps over scene fields: the axes (`--set KEY=V1,V2,...`), the cartesian product
/// of their values, the columns and rows of sweep.csv and the measures a run writes
/// (measures.json). Running the points is the `dem sweep` command's (apps/cmd_sweep.cpp).
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "core/scenes/scene_file.hpp"

namespace dem {

/// One axis of a sweep: a dotted scene field, its column in sweep.csv and its values (TOML
/// text, as given).
struct SweepAxis {
  std::string key;
  std::string column;
  std::vector<std::string> values;
};

/// Splits "V1,V2,..." at the commas outside brackets, braces and quotes, each part trimmed:
/// "[0,-9.81,0],[0,-5,0]" is two values.
std::vector<std::string> splitTopLevel(const std::string& list);

/// Parses "KEY=V1,V2,..." of `--set`; throws dem::Error (one line: option, key, values and
/// cause) on a missing '=', a bad key, no values, an empty value, a value given twice, or a
/// tab or line break in a value (sweep.csv and manifest.tsv keep one point per line).
SweepAxis parseSweepAxis(const std::string& arg);
/// The `--seeds N` axis: simulation.seed = 0 .. N-1, in the column `seed`.
SweepAxis seedAxis(int count);

/// The points of a sweep: the cartesian product of its axes. Point 0 takes every axis's first
/// value and the last axis varies fastest, so a point's index (its run folder) depends only on
/// the axes and their values.
class SweepPlan {
 public:
  /// Refuses (dem::Error) a product of more than kMaxPoints points and a field set twice.
  explicit SweepPlan(std::vector<SweepAxis> axes);
  static constexpr std::size_t kMaxPoints = 100000;

  std::size_t size() const { return size_; }
  const std::vector<SweepAxis>& axes() const { return axes_; }
  /// Each axis's value at point `index`, in axis order.
  std::vector<std::string> values(std::size_t index) const;
  /// The overrides that make point `index`'s scene.
  std::vector<FieldOverride> overrides(std::size_t index) const;
  /// "grain.friction=0.3 seed=1": the point's values under their column names.
  std::string label(std::size_t index) const;
  /// The header of sweep.csv: the axes' columns, status, the measures, wall_s.
  std::vector<std::string> columns() const;

 private:
  std::vector<SweepAxis> axes_;
  std::size_t size_ = 1;
};

/// The measures.json keys copied into sweep.csv, in column order (an absent file or key, or
/// null, is an empty cell).
inline constexpr const char* kSweepMeasures[] = {
    "blocked",     "flow_rate_grains_per_s", "residence_mean_s", "residence_spread_s", "fifo_index",
    "lacey_final", "grains_placed",          "grains_exited"};

/// A CSV cell: quoted (RFC 4180, inner quotes doubled) where it holds a comma, a quote or a
/// line break.
std::string csvCell(const std::string& s);
/// Cells joined by commas, each through csvCell, with no line break.
std::string csvRow(const std::vector<std::string>& cells);
/// The cells of one CSV line (RFC 4180 quoting; a trailing '\r' is dropped).
std::vector<std::string> csvSplit(const std::string& line);

/// The numbers of a flat JSON object by key, as written ("12.5", "3"); null is "", true and
/// false are "1" and "0"; strings, nested objects and arrays are skipped. Throws dem::Error
/// naming `origin` and the byte where the text is not JSON.
std::map<std::string, std::string> flatJsonNumbers(const std::string& text, const std::string& origin);

}  // namespace dem
