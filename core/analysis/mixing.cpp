#include "core/analysis/mixing.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/world.hpp"

namespace dem {

LaceyResult laceyIndex(const std::vector<std::size_t>& ones, const std::vector<std::size_t>& totals,
                       std::size_t minGrains) {
  LaceyResult r;
  double n1 = 0.0, n = 0.0;
  for (std::size_t c = 0; c < totals.size(); ++c) {
    if (totals[c] < std::max<std::size_t>(minGrains, 1)) continue;
    n1 += static_cast<double>(ones[c]);
    n += static_cast<double>(totals[c]);
    ++r.cells;
  }
  r.grains = static_cast<std::size_t>(n);
  if (r.cells < 2) return r;
  const double p = n1 / n;
  const double s0 = p * (1.0 - p);
  if (!(s0 > 0.0)) return r;
  double s2 = 0.0;
  for (std::size_t c = 0; c < totals.size(); ++c) {
    if (totals[c] < std::max<std::size_t>(minGrains, 1)) continue;
    const double f = static_cast<double>(ones[c]) / static_cast<double>(totals[c]);
    s2 += static_cast<double>(totals[c]) * (f - p) * (f - p);
  }
  s2 /= n;
  const double sr = s0 / (n / static_cast<double>(r.cells));
  r.index = (s0 - s2) / (s0 - sr);
  return r;
}

double radialSpreadRatio(const std::vector<double>& x, const std::vector<double>& y,
                         const std::vector<std::uint8_t>& label) {
  double cx = 0.0, cy = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (label[i] <= 1) {
      cx += x[i];
      cy += y[i];
      ++n;
    }
  if (n == 0) return kNaN;
  cx /= static_cast<double>(n);
  cy /= static_cast<double>(n);
  double sum[2] = {0.0, 0.0};
  std::size_t count[2] = {0, 0};
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (label[i] > 1) continue;
    sum[label[i]] += std::hypot(x[i] - cx, y[i] - cy);
    ++count[label[i]];
  }
  if (count[0] == 0 || count[1] == 0 || sum[0] <= 0.0) return kNaN;
  return (sum[1] / static_cast<double>(count[1])) / (sum[0] / static_cast<double>(count[0]));
}

CellCounts countCells(const MixingGrid& g, const std::vector<double>& x, const std::vector<double>& y,
                      const std::vector<std::uint8_t>& label) {
  CellCounts c;
  c.columns = 2 * g.halfColumns;
  double top = g.bottom;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (label[i] <= 1) top = std::max(top, y[i]);
  c.rows = static_cast<int>(std::floor((top - g.bottom) / g.cell)) + 1;
  c.ones.assign(static_cast<std::size_t>(c.rows * c.columns), 0);
  c.totals.assign(c.ones.size(), 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (label[i] > 1 || y[i] < g.bottom) continue;
    const int col =
        std::clamp(static_cast<int>(std::floor((x[i] - g.centre) / g.cell)) + g.halfColumns, 0, c.columns - 1);
    const int row = std::min(static_cast<int>(std::floor((y[i] - g.bottom) / g.cell)), c.rows - 1);
    const auto k = static_cast<std::size_t>(row * c.columns + col);
    ++c.totals[k];
    c.ones[k] += label[i];
  }
  return c;
}

MixingProbe::MixingProbe(const World& w, double every, double cell, OutputSpec::MixingLabel by)
    : SampledProbe(every, std::isfinite(w.releaseTime()) ? w.releaseTime() : 0.0), by_(by) {
  if (!(every > 0.0) || !std::isfinite(every))
    throw Error(fmt::format("output.mixing_every must be > 0 s, got {}", every));
  if (!(cell >= 0.0) || !std::isfinite(cell))
    throw Error(fmt::format("output.mixing_cell must be >= 0 m, got {}", cell));
  const SceneSpec& s = w.spec();
  const Eigen::AlignedBox3d b = w.bounds();
  grid_.centre = b.isEmpty() ? 0.0 : b.center().x();
  grid_.cell = cell > 0.0 ? cell : 8.0 * largestRadius(s);
  if (!(grid_.cell > 0.0) || !std::isfinite(grid_.cell))
    throw Error(fmt::format("output.mixing_cell: the scene places no grains, so give the cell size (m)"));
  const double half = b.isEmpty() ? 0.0 : 0.5 * b.sizes().x();
  grid_.halfColumns = std::max(1, static_cast<int>(std::floor(half / grid_.cell + 1e-9)));
  outletY_ = s.outlet.enabled ? s.outlet.y : -std::numeric_limits<double>::infinity();
  grid_.bottom = s.outlet.enabled ? s.outlet.y : (b.isEmpty() ? 0.0 : b.min().y());
  if (by_ == OutputSpec::MixingLabel::Size) {
    const double small = smallestRadius(s), large = largestRadius(s);
    if (!(large > small))
      throw Error(fmt::format(
          "output.mixing_by: 'size' needs grains of two sizes, but every grain of the scene has r = {} m", large));
    largeAbove_ = static_cast<float>(0.5 * (small + large));
  }
}

void MixingProbe::finish(const World& w) {
  if (w.time() + 0.5 * w.timeStep().dt < start_) return;
  if (!samples_.empty() && std::abs(samples_.back().time - w.time()) < 0.5 * w.timeStep().dt) return;
  sample(w);
}

void MixingProbe::sample(const World& w) {
  const Particles& p = w.particles();
  const bool bySize = by_ == OutputSpec::MixingLabel::Size;
  if (!bySize && label_.empty()) {
    label_.assign(p.nextId(), 255);
    for (std::size_t i = 0; i < p.size(); ++i) label_[p.id[i]] = p.px(i) < grid_.centre ? 0 : 1;
  }
  x_.clear();
  y_.clear();
  sampleLabel_.clear();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.py(i) < outletY_) continue;
    x_.push_back(p.px(i));
    y_.push_back(p.py(i));
    if (bySize)
      sampleLabel_.push_back(p.rec[i].radius > largeAbove_ ? 1 : 0);
    else
      sampleLabel_.push_back(p.id[i] < label_.size() ? label_[p.id[i]] : 255);
  }
  const CellCounts c = countCells(grid_, x_, y_, sampleLabel_);
  // A cell counts once it holds a few grains: a cell of two grains is mixed or not by chance.
  constexpr std::size_t kMinGrains = 4;
  MixingSample s;
  s.time = w.time();
  s.all = laceyIndex(c.ones, c.totals, kMinGrains);
  if (bySize) s.spreadRatio = radialSpreadRatio(x_, y_, sampleLabel_);
  const auto cols = static_cast<std::size_t>(c.columns);
  for (int r = 0; r < c.rows; ++r) {
    const auto from = static_cast<std::ptrdiff_t>(static_cast<std::size_t>(r) * cols);
    const std::vector<std::size_t> ones(c.ones.begin() + from,
                                        c.ones.begin() + from + static_cast<std::ptrdiff_t>(cols));
    const std::vector<std::size_t> totals(c.totals.begin() + from,
                                          c.totals.begin() + from + static_cast<std::ptrdiff_t>(cols));
    s.rows.push_back(laceyIndex(ones, totals, kMinGrains));
  }
  samples_.push_back(std::move(s));
}

namespace {
// The probe state's bytes: values in native order, counts as uint64 before what they count.
class StateOut {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t at = bytes.size();
    bytes.resize(at + sizeof(T));
    std::memcpy(bytes.data() + at, &v, sizeof(T));
  }
  void put(const LaceyResult& r) {
    put(r.index);
    put(static_cast<std::uint64_t>(r.grains));
    put(static_cast<std::uint64_t>(r.cells));
  }
  std::vector<std::byte> bytes;
};
class StateIn {
 public:
  explicit StateIn(const std::vector<std::byte>& b) : b_(b) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    if (b_.size() - at_ < sizeof(T)) damaged("cut short");
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  /// A count of items of at least `each` bytes: no more than the bytes left hold.
  std::size_t count(std::size_t each) {
    const auto n = get<std::uint64_t>();
    if (n > (b_.size() - at_) / each) damaged(fmt::format("a count of {}", n));
    return static_cast<std::size_t>(n);
  }
  LaceyResult lacey() {
    LaceyResult r;
    r.index = get<double>();
    r.grains = static_cast<std::size_t>(get<std::uint64_t>());
    r.cells = static_cast<std::size_t>(get<std::uint64_t>());
    return r;
  }
  bool done() const { return at_ == b_.size(); }
  [[noreturn]] static void damaged(const std::string& what) {
    throw Error(fmt::format("checkpoint is corrupt (the mixing measure's state: {})", what));
  }

 private:
  const std::vector<std::byte>& b_;
  std::size_t at_ = 0;
};
constexpr std::size_t kLaceyBytes = 24;
}  // namespace

std::vector<std::byte> MixingProbe::saveState() const {
  StateOut out;
  out.put(next_);
  out.put(static_cast<std::uint64_t>(label_.size()));
  for (std::uint8_t l : label_) out.put(l);
  out.put(static_cast<std::uint64_t>(samples_.size()));
  for (const MixingSample& s : samples_) {
    out.put(s.time);
    out.put(s.all);
    out.put(s.spreadRatio);
    out.put(static_cast<std::uint64_t>(s.rows.size()));
    for (const LaceyResult& r : s.rows) out.put(r);
  }
  return std::move(out.bytes);
}

void MixingProbe::restoreState(const std::vector<std::byte>& bytes) {
  StateIn in(bytes);
  const auto next = in.get<double>();
  if (!std::isfinite(next) || next < start_) StateIn::damaged(fmt::format("next sample at {} s", next));
  std::vector<std::uint8_t> label(in.count(1));
  for (std::uint8_t& l : label) {
    l = in.get<std::uint8_t>();
    if (l != 0 && l != 1 && l != 255) StateIn::damaged(fmt::format("label {}", l));
  }
  std::vector<MixingSample> samples(in.count(8 + kLaceyBytes + 8 + 8));
  for (MixingSample& s : samples) {
    s.time = in.get<double>();
    s.all = in.lacey();
    s.spreadRatio = in.get<double>();
    s.rows.resize(in.count(kLaceyBytes));
    for (LaceyResult& r : s.rows) r = in.lacey();
  }
  if (!in.done()) StateIn::damaged("bytes past its end");
  next_ = next;
  label_ = std::move(label);
  samples_ = std::move(samples);
}

}  // namespace dem
