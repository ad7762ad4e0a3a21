/// Checkpoints: the scene text plus every allocated column, the neighbour list and wall
/// candidates of the last build, and the loop state, so that a restart continues bit for bit.
/// The list is stored because nothing kept could rebuild it: it was measured on the positions
/// at its build, which the state does not keep (the rebuild trigger bounds displacements).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <type_traits>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

namespace dem {

namespace {

// The last byte is the format: '2' since the u columns moved into the neighbour records, '3'
// since angular velocity and 1/I are one spin record per grain, '4' since the list and wall
// candidates are stored instead of the positions at the last build, '5' since radius and 1/m
// live in the records only, '6' since positions are fixed point (quanta in the records), '7'
// since the list stores no neighbour counts, '8' since tags are 16-bit, '9' since exit records
// carry the exit's x and the grain's mass, 'A' since walls turn (each wall's angle and the
// angles at the last build), 'B' since the energy account's sums are kept, 'C' since probes'
// states (the mixing measure's labels and samples) are kept after them.
constexpr char kMagic[8] = {'D', 'E', 'M', 'C', 'K', 'P', 'T', 'C'};

class Writer {
 public:
  explicit Writer(const std::string& path) : out_(path, std::ios::binary) {}
  bool ok() const { return static_cast<bool>(out_); }
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class V>
  void vec(const V& v) {
    std::uint64_t n = v.size();
    pod(n);
    out_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(v[0])));
  }
  void str(const std::string& s) { vec(s); }
  void close() { out_.close(); }

 private:
  std::ofstream out_;
};

class Reader {
 public:
  Reader(const std::string& path) : in_(path, std::ios::binary), path_(path) {
    if (!in_) throw Error(fmt::format("{}: cannot open checkpoint", path));
    std::error_code ec;
    left_ = std::filesystem::file_size(path, ec);
    if (ec) throw Error(fmt::format("{}: cannot open checkpoint: {}", path, ec.message()));
  }
  template <class T>
  void pod(T& v) {
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!in_) throw Error(fmt::format("{}: checkpoint is truncated", path_));
    left_ -= std::min<std::uint64_t>(left_, sizeof(T));
  }
  template <class V>
  void vec(V& v) {
    std::uint64_t n = 0;
    pod(n);
    // A count larger than the bytes left is a damaged file: refuse it before allocating (a
    // fuzzed count of 2^34 elements asked for gigabytes and ran out of memory).
    if (n > left_ / sizeof(v[0]))
      throw Error(fmt::format("{}: checkpoint is corrupt (array of {} elements, {} bytes left)", path_, n, left_));
    v.resize(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(v[0])));
    if (!in_) throw Error(fmt::format("{}: checkpoint is truncated", path_));
    left_ -= n * sizeof(v[0]);
  }
  /// Bytes not read yet: an upper bound on any count the file can still hold.
  std::uint64_t left() const { return left_; }
  void str(std::string& s) { vec(s); }
  /// A bool stored as one byte: anything but 0 or 1 is a damaged file (not a bool to load).
  void flag(bool& b) {
    std::uint8_t v = 0;
    pod(v);
    if (v > 1) throw Error(fmt::format("{}: checkpoint is corrupt (flag byte {})", path_, v));
    b = v == 1;
  }

 private:
  std::ifstream in_;
  std::string path_;
  std::uint64_t left_ = 0;  // bytes, of the file not read yet
};

}  // namespace

void World::writeCheckpoint(const std::string& path, const std::vector<const Probe*>& probes) const {
  if (distributed()) {
    // Split over processes: rank 0 writes the whole world, as one process would have.
    if (std::optional<World> whole = gathered()) whole->writeCheckpoint(path, probes);
    return;
  }
  if (spec_.source.empty())
    throw Error(fmt::format("{}: this world was not built from a scene file, so it cannot be checkpointed", path));
  std::string tmp = path + ".tmp";
  {
    Writer w(tmp);
    if (!w.ok()) throw Error(fmt::format("{}: cannot write checkpoint: {}", tmp, std::strerror(errno)));
    w.pod(kMagic);
    w.str(spec_.source);
    w.pod(time_);
    w.pod(steps_);
    w.pod(rebuilds_);
    w.pod(release_.released());
    w.vec(emitters_.done());
    w.vec(exits_);
    w.vec(exited_);
    w.vec(wallDisp0_);
    w.vec(wallAngle0_);
    std::uint64_t nw = walls_.size();
    w.pod(nw);
    for (const Wall& wall : walls_) {
      w.pod(wall.active);
      for (int a = 0; a < 3; ++a) {
        w.pod(wall.velocity[a]);
        w.pod(wall.displacement[a]);
      }
      w.pod(wall.angle);
    }
    std::uint64_t n = p_.size();
    w.pod(n);
    std::uint32_t next = p_.nextId();
    w.pod(next);
    const_cast<Particles&>(p_).forEachColumn([&](auto& c) { w.vec(c); });
    w.pod(moved_);
    // Field by field: the struct's tail padding would write indeterminate bytes.
    const PositionFrame& frame = p_.frame();
    w.pod(frame.origin);
    w.pod(frame.scale);
    w.pod(frame.quantum);
    w.pod(list_.narrowOffsets);
    w.vec(list_.blockStart);
    w.vec(list_.narrowOffsets ? list_.near : Column<std::int16_t>{});
    w.vec(list_.narrowOffsets ? Column<std::int32_t>{} : list_.far);
    w.vec(wallGrain_);
    w.vec(wallStart_);
    w.vec(wallIndex_);
    w.vec(list_.sx);
    w.vec(list_.sy);
    w.vec(list_.sz);
    w.vec(wsx_);
    w.vec(wsy_);
    w.vec(wsz_);
    w.pod(lastMaxOverlap_);
    w.pod(lastContacts_);
    w.pod(lastWallContacts_);
    w.pod(lastWallForce_);
    w.pod(wallPowerSum_.fixed);
    w.pod(placedElastic_.fixed);
    w.pod(inserted_.fixed);
    w.pod(removed_.fixed);
    std::uint64_t kept = 0;
    for (const Probe* probe : probes) kept += !probe->stateName().empty();
    w.pod(kept);
    for (const Probe* probe : probes)
      if (!probe->stateName().empty()) {
        w.str(probe->stateName());
        w.vec(probe->saveState());
      }
    w.close();
    if (!w.ok()) throw Error(fmt::format("{}: writing checkpoint failed: {}", tmp, std::strerror(errno)));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(fmt::format("{}: cannot rename checkpoint into place: {}", path, ec.message()));
}

World World::readCheckpoint(const std::string& path) {
  Reader r(path);
  char magic[8];
  r.pod(magic);
  if (std::memcmp(magic, kMagic, 7) == 0 && magic[7] != kMagic[7])
    throw Error(fmt::format(
        "{}: checkpoint format {} is not this build's ({}): it was written by another version of dem; "
        "rerun from its scene file",
        path,
        std::isprint(static_cast<unsigned char>(magic[7])) ? std::string(1, magic[7])
                                                           : std::to_string(static_cast<unsigned char>(magic[7])),
        kMagic[7]));
  if (std::memcmp(magic, kMagic, 8) != 0) throw Error(fmt::format("{}: not a dem checkpoint (bad magic)", path));
  std::string source;
  r.str(source);
  World w(parseScene(source, path + " (embedded scene)"), RestoreTag{});
  r.pod(w.time_);
  r.pod(w.steps_);
  std::uint64_t rebuilds = 0;
  r.pod(rebuilds);
  r.flag(w.release_.released());
  r.vec(w.emitters_.done());
  if (w.emitters_.done().size() != w.spec_.emitters.size())
    throw Error(fmt::format("{}: checkpoint has {} emitters, its scene {}", path, w.emitters_.done().size(),
                            w.spec_.emitters.size()));
  for (std::size_t e = 0; e < w.spec_.emitters.size(); ++e) {
    const int done = w.emitters_.done()[e], batches = w.spec_.emitters[e].batches;
    if (done < 0 || done > batches)  // the next batch's tag and sites follow from it
      throw Error(
          fmt::format("{}: checkpoint is corrupt (emitter[{}] placed {} of {} batches)", path, e, done, batches));
  }
  r.vec(w.exits_);
  r.vec(w.exited_);
  r.vec(w.wallDisp0_);
  if (w.wallDisp0_.size() != 3 * w.walls_.size())
    throw Error(fmt::format("{}: checkpoint is corrupt (wall displacements)", path));
  r.vec(w.wallAngle0_);
  if (w.wallAngle0_.size() != w.walls_.size())
    throw Error(fmt::format("{}: checkpoint is corrupt (wall angles)", path));
  std::uint64_t nw = 0;
  r.pod(nw);
  if (nw != w.walls_.size())
    throw Error(fmt::format("{}: checkpoint has {} walls, its scene {}", path, nw, w.walls_.size()));
  for (Wall& wall : w.walls_) {
    r.flag(wall.active);
    for (int a = 0; a < 3; ++a) {
      r.pod(wall.velocity[a]);
      r.pod(wall.displacement[a]);
    }
    r.pod(wall.angle);
    if (!std::isfinite(wall.angle))
      throw Error(fmt::format("{}: checkpoint is corrupt (wall '{}' angle {})", path, wall.name, wall.angle));
  }
  std::uint64_t n = 0;
  r.pod(n);
  std::uint32_t next = 0;
  r.pod(next);
  // Every grain has a record in the columns that follow: a count beyond the bytes left (or the
  // grains a scene may hold) is damaged, refused before resize allocates for it.
  if (!(static_cast<double>(n) <= kMaxGrains) || n > r.left())
    throw Error(fmt::format("{}: checkpoint is corrupt ({} grains, {} bytes left)", path, n, r.left()));
  w.p_.resize(n);
  w.p_.setNextId(next);
  w.p_.forEachColumn([&](auto& c) {
    r.vec(c);
    if (c.size() != padded(n))
      throw Error(fmt::format("{}: checkpoint column has {} entries, expected {}", path, c.size(), padded(n)));
  });
  w.refreshWallKernels();
  w.rebuilds_ = rebuilds;
  r.pod(w.moved_);
  NeighborList& L = w.list_;
  PositionFrame frame;
  r.pod(frame.origin);
  r.pod(frame.scale);
  r.pod(frame.quantum);
  w.p_.restoreFrame(frame);
  r.flag(L.narrowOffsets);
  r.vec(L.blockStart);
  r.vec(L.near);
  r.vec(L.far);
  r.vec(w.wallGrain_);
  r.vec(w.wallStart_);
  r.vec(w.wallIndex_);
  w.checkRestoredLayout(path);
  w.watchOutlet();
  r.vec(w.list_.sx);
  r.vec(w.list_.sy);
  r.vec(w.list_.sz);
  r.vec(w.wsx_);
  r.vec(w.wsy_);
  r.vec(w.wsz_);
  // All six slip columns: a damaged file may keep one the right length and cut another.
  if (keepsHistory(w.effects_) && !w.historySized())
    throw Error(fmt::format("{}: checkpoint history does not match the rebuilt neighbour list", path));
  r.pod(w.lastMaxOverlap_);
  r.pod(w.lastContacts_);
  r.pod(w.lastWallContacts_);
  r.pod(w.lastWallForce_);
  r.pod(w.wallPowerSum_.fixed);
  r.pod(w.placedElastic_.fixed);
  r.pod(w.inserted_.fixed);
  r.pod(w.removed_.fixed);
  std::uint64_t kept = 0;
  r.pod(kept);
  // Each state is at least its two counts: more than the bytes left is a damaged file.
  if (kept > r.left() / 16)
    throw Error(fmt::format("{}: checkpoint is corrupt ({} probe states, {} bytes left)", path, kept, r.left()));
  w.probeStates_.resize(kept);
  for (auto& [name, bytes] : w.probeStates_) {
    r.str(name);
    r.vec(bytes);
  }
  w.needRebuild_ = false;
  return w;
}

bool World::restoreProbe(Probe& probe) const {
  const std::string name = probe.stateName();
  if (name.empty()) return false;
  for (const auto& [kept, bytes] : probeStates_)
    if (kept == name) {
      probe.restoreState(bytes);
      return true;
    }
  return false;
}

std::string World::layoutError(bool history) {
  NeighborList& L = list_;
  const std::size_t n = p_.size();
  if (!std::isfinite(moved_) || moved_ < 0.0) return fmt::format("displacement bound {}", moved_);
  if (!p_.frame().wellFormed()) return "position frame";
  // Ids within the ones handed out (outputs index by id) and each held once, padding lanes inert.
  // Held once by sorting the ids the file holds, not by a flag per id handed out: a damaged
  // file's count of ids handed out may be 4e9 (an allocation the fuzzer found).
  for (std::size_t i = 0; i < n; ++i)
    if (p_.id[i] >= p_.nextId()) return fmt::format("particle id {} of {}", p_.id[i], p_.nextId());
  std::vector<std::uint32_t> ids(p_.id.begin(), p_.id.begin() + static_cast<std::ptrdiff_t>(n));
  std::sort(ids.begin(), ids.end());
  if (const auto twice = std::adjacent_find(ids.begin(), ids.end()); twice != ids.end())
    return fmt::format("particle id {} held twice", *twice);
  for (std::size_t i = n; i < p_.paddedSize(); ++i)
    if (p_.rec[i].radius != 0.0f || p_.rec[i].invMass != 0.0f) return "padding records";
  const std::string why = L.layoutError(n);
  if (!why.empty()) return why;
  if (wallStart_.size() != wallGrain_.size() + 1 || wallStart_[0] != 0 || wallStart_.back() != wallIndex_.size())
    return "wall candidates";
  for (std::size_t g = 0; g < wallGrain_.size(); ++g)
    if (wallStart_[g + 1] <= wallStart_[g] || wallGrain_[g] >= n || (g > 0 && wallGrain_[g] <= wallGrain_[g - 1]))
      return "wall candidates";
  for (std::uint16_t wi : wallIndex_)
    if (wi >= walls_.size()) return "wall candidates";
  if (history && keepsHistory(effects_) && !historySized()) return "slip history does not match the neighbour list";
  return "";
}

bool World::historySized() const {
  const std::size_t slots = list_.historySlots(), wslots = wallIndex_.size();
  return list_.sx.size() == slots && list_.sy.size() == slots && list_.sz.size() == slots && wsx_.size() == wslots &&
         wsy_.size() == wslots && wsz_.size() == wslots;
}

bool World::layoutSound() {
  const std::string why = layoutError(true);
  if (!why.empty())
    std::fprintf(stderr, "dem: world layout at step %llu: %s\n", static_cast<unsigned long long>(steps_), why.c_str());
  return why.empty();
}

void World::checkRestoredLayout(const std::string& path) {
  // A damaged file must not send the kernels outside the columns: every index is checked.
  const std::string why = layoutError(false);
  if (!why.empty()) throw Error(fmt::format("{}: checkpoint is corrupt ({})", path, why));
  // 1/m and 1/I are derived from the radius, the density and the body (Particles::add), so a
  // restored grain must carry its body's: a 2D checkpoint written while disks had a sphere's
  // mass would otherwise mix those grains with disk coefficients and disk-mass batches.
  const std::size_t n = p_.size();
  const GrainBody& body = p_.body();
  const double rho = static_cast<double>(static_cast<float>(spec_.grain.density));
  for (std::size_t i = 0; i < n; ++i) {
    const double r = static_cast<double>(p_.rec[i].radius), m = body.mass(rho, r);
    const bool massOk = p_.rec[i].invMass == static_cast<float>(1.0 / m);
    if (massOk && (!p_.hasRotation() || p_.spin[i].invInertia == static_cast<float>(1.0 / body.inertia(m, r))))
      continue;
    throw Error(fmt::format(
        "{}: grain id {} of radius {} m has 1/m = {} 1/kg{}, not its body's ({} 1/kg of a {}): the checkpoint "
        "was written by a build whose 2D grains carried a sphere's mass, or is damaged; rerun from its scene file",
        path, p_.id[i], r, static_cast<double>(p_.rec[i].invMass),
        p_.hasRotation() ? fmt::format(", 1/I = {} 1/(kg m^2)", static_cast<double>(p_.spin[i].invInertia)) : "",
        1.0 / m, body.kind == GrainBody::Kind::Disk ? fmt::format("disk {} m thick", body.thickness) : "sphere"));
  }
  list_.packed = false;
}

}  // namespace dem
