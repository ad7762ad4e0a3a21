#pragma once
/// Particle state as a structure of arrays: one aligned, padded column per quantity.
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <functional>
#include <span>
#include <vector>

#include "core/state/column.hpp"
#include "core/state/position_frame.hpp"

namespace dem {

/// Mass of a solid sphere of density rho (kg/m^3) and radius r (m), kg.
inline double sphereMass(double density, double r) { return density * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

/// What a grain is as a body, which sets its mass and moment of inertia from its radius: a
/// solid sphere (3D scenes) or a disk of a thickness (2D scenes, `dimension = 2`; PFC2D's
/// convention, the paper's 2D study, is a unit thickness: SceneSpec's default of 1 m).
struct GrainBody {
  enum class Kind : std::uint8_t { Sphere, Disk };
  Kind kind = Kind::Sphere;
  double thickness = 1.0;  ///< m, a disk's extent along z (spheres ignore it)

  /// kg: rho 4/3 pi r^3 (sphere) or rho pi r^2 t (disk).
  double mass(double density, double r) const {
    return kind == Kind::Sphere ? sphereMass(density, r) : density * std::numbers::pi * r * r * thickness;
  }
  /// I / (m r^2) about a centre axis: 2/5 for a solid sphere, 1/2 for a disk about its own axis
  /// (the only axis a 2D grain turns about).
  double inertiaFactor() const { return kind == Kind::Sphere ? 0.4 : 0.5; }
  /// Moment of inertia of a grain of mass m (kg) and radius r (m), kg m^2.
  double inertia(double m, double r) const { return inertiaFactor() * m * r * r; }
  /// The power of the radius that the mass grows with: 3 (sphere), 2 (disk of fixed thickness).
  int massExponent() const { return kind == Kind::Sphere ? 3 : 2; }
};

/// Stable identity of a particle: never changes, survives sorting and removal.
enum class ParticleId : std::uint32_t {};
/// Storage position of a particle: changes whenever the spatial sort permutes the columns.
using ParticleIndex = std::uint32_t;

/// Which optional column groups exist. Frictionless scenes never allocate rotation.
enum class RotationColumns : std::uint8_t { Absent, Present };

/// A grain's angular velocity and inverse moment of inertia in one 16-byte record: the force
/// kernels load it per partner (four at a time into 128-bit lanes, transposed in registers) and
/// form r w there, one product per component, the same bits a stored r w had. One record instead
/// of the four columns plus a derived r w record the kernels used to read: 16 bytes a grain less.
struct alignas(16) SpinRecord {
  float wx = 0, wy = 0, wz = 0;  ///< angular velocity, rad/s
  float invInertia = 0;          ///< 1/(kg m^2) (0 in padding: inert)
};
static_assert(sizeof(SpinRecord) == 16);

/// Everything a contact needs of one particle (32 bytes), what the force kernels load per
/// partner: the whole quanta of its fixed-point position (PositionFrame), the radius and 1/m,
/// whose only home this is (8 bytes a grain less), and the predicted velocity u, which every
/// drift rewrites.
struct alignas(32) PairRecord {
  std::int32_t qx = 0, qy = 0, qz = 0;  ///< whole quanta of the position (state: PositionFrame)
  float radius = 0;                     ///< m (0 in padding)
  float invMass = 0;                    ///< 1/kg (0 in padding: inert lanes)
  float ux = 0, uy = 0, uz = 0;         ///< predicted velocity, m/s (recomputed by each drift)
};
static_assert(sizeof(PairRecord) == 32);

/// Range of a grain's tag (fill batch), what its 16-bit column holds.
inline constexpr int kTagMin = -32768, kTagMax = 32767;

/// A new particle's initial state.
struct ParticleInit {
  double x = 0, y = 0, z = 0;     // m
  double vx = 0, vy = 0, vz = 0;  // m/s
  double wx = 0, wy = 0, wz = 0;  // rad/s, angular velocity (kept only with rotation columns)
  float radius = 0.005f;          // m
  float density = 1000.0f;        // kg/m^3
  std::int32_t tag = 0;           // fill batch (colour layer), in [kTagMin, kTagMax]
};

/// Structure-of-arrays particle storage.
///
/// Velocities are double for the same reason in time: a half kick g*dt/2 = 2.5e-5 m/s is ~1/4000 of
/// a 0.1 m/s speed, so fp32 accumulation drifts (0.1 % after 0.3 s of free fall, measured).
/// Positions are 64-bit fixed point (position_frame.hpp): the whole quanta in the records, the
/// residual in rx, ry, rz; an fp32 absolute coordinate in a 1 m tower would round to ~6e-8 m,
/// ~6 % of a deep bed's 1e-6 m overlap (see README, "Precision"). Everything else is fp32.
/// Padding lanes (size() .. capacity()) hold radius 0 and inverse mass 0, so they are inert.
/// Radius and 1/m live in the packed records (rec) only; the records' position and u are
/// The records' position quanta are the only home of the position's whole part (the drift
/// moves them); their u is recomputed by every drift (after a build or new grains, first set
/// from v: NeighborList::packed).
class Particles {
 public:
  /// body: what add() derives each grain's mass and inertia from (spheres unless a 2D scene).
  explicit Particles(RotationColumns rotation = RotationColumns::Absent, GrainBody body = {});

  /// Number of live particles.
  std::size_t size() const { return count_; }
  /// Allocated length of every column (a multiple of kPadding).
  std::size_t paddedSize() const { return padded(count_); }
  /// Whether angular velocity, torque and inverse inertia columns exist.
  bool hasRotation() const { return rotation_ == RotationColumns::Present; }
  /// What the grains are (sphere or disk) for their masses and inertias.
  const GrainBody& body() const { return body_; }

  /// Appends a particle with a fresh stable id; returns its index.
  ParticleIndex add(const ParticleInit& init);
  /// A particle another process keeps (a split run places each batch's grains in shares):
  /// its id is taken and the frame fitted to it as add() does, so every process makes the
  /// same frame (and sharedBounds' collective), but nothing is stored here.
  void skip(const ParticleInit& init) {
    frameFor(init.x, init.y, init.z);
    ++nextId_;
  }
  /// Removes the particles whose flag is non-zero, keeping the order of the rest.
  void removeFlagged(std::span<const std::uint8_t> flags);
  /// Reorders every column so that new index k holds old index order[k], in place (cycles of
  /// the permutation: no column-sized copy at a rebuild's peak).
  void permute(std::span<const ParticleIndex> order);
  /// Replaces the frame without re-expressing positions (checkpoints restore it with them).
  void restoreFrame(const PositionFrame& f) {
    const PositionFrame old = frame_;
    frame_ = f;
    frame_.keepPeriods(old);
    framed_ = true;
  }
  /// Makes `axis` periodic over [lo, hi): every position is kept in it and every difference
  /// is the nearest image's (PositionFrame::period). Before the first grain is added.
  void setPeriod(int axis, double lo, double hi);
  /// The next id add() will hand out (stored in checkpoints).
  std::uint32_t nextId() const { return nextId_; }
  void setNextId(std::uint32_t next) { nextId_ = next; }
  /// Bytes held by the columns (capacity, not size), records included.
  std::size_t bytes() const;
  /// Position of particle i, m.
  double px(std::size_t i) const { return frame_.decode(rec[i].qx, rx[i], 0); }
  double py(std::size_t i) const { return frame_.decode(rec[i].qy, ry[i], 1); }
  double pz(std::size_t i) const { return frame_.decode(rec[i].qz, rz[i], 2); }
  /// The frame the positions are expressed in.
  const PositionFrame& frame() const { return frame_; }
  /// Re-expresses every position in frame f (a build: the tightest frame over the grains).
  void reframe(const PositionFrame& f);
  /// Bounds of the live positions (lo = hi = 0 when empty).
  void bounds(double lo[3], double hi[3]) const;
  /// What a new frame for an added grain is fitted to instead of bounds() where the grains are
  /// split over processes: a collective that gives every process the same box (every process
  /// adds or skips the same grains, so all of them call it together). Empty: bounds().
  std::function<void(double lo[3], double hi[3], bool any)> sharedBounds;
  /// Bytes of one grain in pack() (every column).
  std::size_t packedBytes() const;
  /// Appends every column of particle i to `out` (a grain moving to another process).
  void pack(std::size_t i, std::vector<std::byte>& out) const;
  /// Appends a particle from pack()'s bytes at out[at...] (moved past them); returns its index.
  /// Its id and position are the packed ones, in this frame (the processes share one).
  ParticleIndex unpack(const std::vector<std::byte>& in, std::size_t& at);
  /// Bytes held by the records (part of bytes()).
  std::size_t recordBytes() const { return rec.capacity() * sizeof(PairRecord); }
  /// Resizes every column for n live particles (padding refilled inert); used by checkpoints.
  void resize(std::size_t n);
  /// Particles the columns hold without reallocating.
  std::size_t capacity() const { return rec.capacity(); }
  /// Gives back the columns' memory past the live grains (and their padding) when they hold
  /// over 1.25 times that: a process that handed most of its grains to others keeps N / R
  /// grains' worth, not N. Values are untouched.
  void shrinkToFit();
  /// Reserves every column for n particles (emitters, before a batch).
  void reserve(std::size_t n) {
    forEachColumn([&](auto& c) { c.reserve(padded(n)); });
  }

  /// Calls f(column) for every allocated column, in a fixed order (sort, checkpoint, hash).
  template <class F>
  void forEachColumn(F&& f) {
    f(rx);
    f(ry);
    f(rz);
    f(vx);
    f(vy);
    f(vz);
    f(fx);
    f(fy);
    f(fz);
    f(rec);
    f(tag);
    f(id);
    if (hasRotation()) {
      f(spin);
      f(tx);
      f(ty);
      f(tz);
    }
  }
  template <class F>
  void forEachColumn(F&& f) const {
    f(rx);
    f(ry);
    f(rz);
    f(vx);
    f(vy);
    f(vz);
    f(fx);
    f(fy);
    f(fz);
    f(rec);
    f(tag);
    f(id);
    if (hasRotation()) {
      f(spin);
      f(tx);
      f(ty);
      f(tz);
    }
  }

  // Hot columns, public like Box2D's solver arrays: kernels index them directly.
  Column<std::int32_t> rx, ry, rz;  ///< position residuals, 2^-32 quanta (the whole quanta: rec)
  Column<double> vx, vy, vz;        ///< velocity, m/s (double: fp32 loses g*dt/2 increments, README)
  Column<float> fx, fy, fz;         ///< force, N
  Column<PairRecord> rec;           ///< position quanta, radius and 1/m (state), u (recomputed each drift)
  Column<std::int16_t> tag;         ///< fill batch (16-bit: 2 bytes a grain less)
  Column<std::uint32_t> id;         ///< stable ParticleId value
  Column<SpinRecord> spin;          ///< angular velocity and 1/I (rotation only)
  Column<float> tx, ty, tz;         ///< torque, N m (rotation only)

 private:
  /// Grows the frame (reframing every grain) unless it holds (x, y, z) with room to spare.
  void frameFor(double x, double y, double z);

  RotationColumns rotation_;
  GrainBody body_;
  PositionFrame frame_;
  bool framed_ = false;  // a frame was set (the default one holds nothing useful)
  std::size_t count_ = 0;
  std::uint32_t nextId_ = 0;
};

}  // namespace dem
