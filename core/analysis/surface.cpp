#include "core/analysis/surface.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/world.hpp"

namespace dem {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMinGrains = 4;  // a column with fewer has no top to speak of
}  // namespace

SurfaceLine fitSurface(std::span<const double> x, std::span<const double> y, std::span<const float> radius,
                       double column, double middle) {
  SurfaceLine line{kNaN, 0};
  const std::size_t n = std::min({x.size(), y.size(), radius.size()});
  if (n == 0 || !(column > 0.0)) return line;
  double x0 = std::numeric_limits<double>::infinity(), largest = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) return line;  // no surface to speak of
    x0 = std::min(x0, x[i]);
    largest = std::max(largest, static_cast<double>(radius[i]));
  }
  // (column, top) pairs sorted by column: a grain far from the bed costs a pair, not columns.
  std::vector<std::pair<std::int64_t, double>> tops(n);
  for (std::size_t i = 0; i < n; ++i)
    tops[i] = {static_cast<std::int64_t>(std::min((x[i] - x0) / column, 1e15)), y[i] + static_cast<double>(radius[i])};
  std::sort(tops.begin(), tops.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : a.second > b.second;  // each column's highest first
  });
  struct Column {
    std::int64_t index;
    std::size_t begin, end;  // into tops
  };
  std::vector<Column> occupied;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j < n && tops[j].first == tops[i].first) ++j;
    if (j - i >= kMinGrains) occupied.push_back({tops[i].first, i, j});
    i = j;
  }
  const double reach = 4.0 * largest;
  const std::size_t m = occupied.size();
  const std::size_t skip = static_cast<std::size_t>(std::floor(0.5 * (1.0 - middle) * static_cast<double>(m)));
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int k = 0;
  for (std::size_t j = skip; j + skip < m; ++j) {
    // The highest top with two more within `reach` below it: the bed's, not a grain in flight's.
    const Column& c = occupied[j];
    std::size_t at = c.begin;
    while (at + 2 < c.end && tops[at].second - tops[at + 2].second > reach) ++at;
    const double cx = x0 + (static_cast<double>(c.index) + 0.5) * column, cy = tops[at].second;
    sx += cx;
    sy += cy;
    sxx += cx * cx;
    sxy += cx * cy;
    ++k;
  }
  line.columns = k;
  if (k < 3) return line;
  const double slope = (k * sxy - sx * sy) / (k * sxx - sx * sx);
  line.angleDeg = std::atan(slope) * 180.0 / M_PI;
  return line;
}

double surfaceColumnOf(const SceneSpec& scene, double column) {
  return column > 0.0 ? column : 4.0 * largestRadius(scene);
}

SurfaceProbe::SurfaceProbe(const World& w, double every, double from, double column)
    : SampledProbe(every, from), column_(surfaceColumnOf(w.spec(), column)) {
  if (!(every > 0.0) || !std::isfinite(every))
    throw Error(fmt::format("output.surface_every must be > 0 s, got {}", every));
  if (!(from >= 0.0) || !std::isfinite(from))
    throw Error(fmt::format("output.surface_from must be >= 0 s, got {}", from));
  if (!(column >= 0.0) || !std::isfinite(column))
    throw Error(fmt::format("output.surface_column must be >= 0 m, got {}", column));
  if (!(column_ > 0.0)) throw Error("output.surface_column: the scene places no grains, so give the column width (m)");
}

void SurfaceProbe::sample(const World& w) {
  const Particles& p = w.particles();
  const std::size_t n = p.size();
  x_.resize(n);
  y_.resize(n);
  r_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    x_[i] = p.px(i);
    y_[i] = p.py(i);
    r_[i] = p.rec[i].radius;
  }
  samples_.push_back({w.time(), fitSurface(x_, y_, r_, column_)});
}

double SurfaceProbe::meanDeg() const {
  double s = 0.0;
  int n = 0;
  for (const SurfaceSample& q : samples_)
    if (std::isfinite(q.line.angleDeg)) s += q.line.angleDeg, ++n;
  return n ? s / n : kNaN;
}

double SurfaceProbe::spreadDeg() const {
  const double mean = meanDeg();
  double s = 0.0;
  int n = 0;
  for (const SurfaceSample& q : samples_)
    if (std::isfinite(q.line.angleDeg)) s += (q.line.angleDeg - mean) * (q.line.angleDeg - mean), ++n;
  return n > 1 ? std::sqrt(s / (n - 1)) : kNaN;
}

// The state: next (double), the sample count (uint64), then per sample time, angle (double)
// and columns (int32), in native order.
std::vector<std::byte> SurfaceProbe::saveState() const {
  std::vector<std::byte> b(8 + 8 + samples_.size() * 20);
  std::byte* at = b.data();
  auto put = [&](const auto& v) {
    std::memcpy(at, &v, sizeof v);
    at += sizeof v;
  };
  put(next_);
  put(static_cast<std::uint64_t>(samples_.size()));
  for (const SurfaceSample& s : samples_) {
    put(s.time);
    put(s.line.angleDeg);
    put(static_cast<std::int32_t>(s.line.columns));
  }
  return b;
}

void SurfaceProbe::restoreState(const std::vector<std::byte>& bytes) {
  auto damaged = [](const std::string& what) {
    throw Error(fmt::format("checkpoint is corrupt (the surface measure's state: {})", what));
  };
  if (bytes.size() < 16) damaged("cut short");
  double next;
  std::uint64_t count;
  std::memcpy(&next, bytes.data(), 8);
  std::memcpy(&count, bytes.data() + 8, 8);
  if (!std::isfinite(next) || next < start_) damaged(fmt::format("next sample at {} s", next));
  if (count != (bytes.size() - 16) / 20 || (bytes.size() - 16) % 20 != 0) damaged(fmt::format("{} samples", count));
  std::vector<SurfaceSample> samples(count);
  const std::byte* at = bytes.data() + 16;
  for (SurfaceSample& s : samples) {
    std::int32_t columns;
    std::memcpy(&s.time, at, 8);
    std::memcpy(&s.line.angleDeg, at + 8, 8);
    std::memcpy(&columns, at + 16, 4);
    at += 20;
    if (!std::isfinite(s.time) || columns < 0) damaged(fmt::format("a sample at {} s of {} columns", s.time, columns));
    s.line.columns = columns;
  }
  next_ = next;
  samples_ = std::move(samples);
}

}  // namespace dem
