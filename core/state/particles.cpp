#include "core/state/particles.hpp"

#include <cstring>
#include <numbers>

#include "core/error.hpp"

namespace dem {

Particles::Particles(RotationColumns rotation, GrainBody body) : rotation_(rotation), body_(body) {}

void Particles::resize(std::size_t n) {
  count_ = n;
  std::size_t cap = padded(n);
  // Grow every column; the padding lanes are reset to zero (radius 0, inverse mass 0: inert).
  forEachColumn([&](auto& c) {
    c.resize(cap);
    for (std::size_t k = n; k < cap; ++k) c[k] = {};
  });
}

ParticleIndex Particles::add(const ParticleInit& p) {
  DEM_ASSERT(p.radius > 0.0f && p.density > 0.0f);
  frameFor(p.x, p.y, p.z);
  std::size_t k = count_;
  resize(count_ + 1);
  frame_.encode(p.x, 0, rec[k].qx, rx[k]);
  frame_.encode(p.y, 1, rec[k].qy, ry[k]);
  frame_.encode(p.z, 2, rec[k].qz, rz[k]);
  vx[k] = p.vx;
  vy[k] = p.vy;
  vz[k] = p.vz;
  rec[k].radius = p.radius;
  const auto r = static_cast<double>(p.radius);
  double mass = body_.mass(static_cast<double>(p.density), r);
  rec[k].invMass = static_cast<float>(1.0 / mass);
  DEM_ASSERT(p.tag >= kTagMin && p.tag <= kTagMax);
  tag[k] = static_cast<std::int16_t>(p.tag);
  id[k] = nextId_++;
  if (hasRotation()) {
    spin[k].invInertia = static_cast<float>(1.0 / body_.inertia(mass, r));
    spin[k].wx = static_cast<float>(p.wx);
    spin[k].wy = static_cast<float>(p.wy);
    spin[k].wz = static_cast<float>(p.wz);
  }
  return static_cast<ParticleIndex>(k);
}

void Particles::bounds(double lo[3], double hi[3]) const {
  for (int a = 0; a < 3; ++a) lo[a] = hi[a] = 0.0;
  for (std::size_t i = 0; i < count_; ++i) {
    const double v[3] = {px(i), py(i), pz(i)};
    for (int a = 0; a < 3; ++a) {
      lo[a] = i == 0 ? v[a] : std::min(lo[a], v[a]);
      hi[a] = i == 0 ? v[a] : std::max(hi[a], v[a]);
    }
  }
}

void Particles::frameFor(double x, double y, double z) {
  // 1/32 of the range as room (6 cm in a 1 m frame): the grain may drift a step or more before
  // the build that emitting it asks for.
  constexpr double kRoom = 67108864.0;
  if (framed_ && frame_.holds(x, 0, kRoom) && frame_.holds(y, 1, kRoom) && frame_.holds(z, 2, kRoom)) return;
  // The new point and every grain so far, with a margin as wide as their extent: a line of
  // grains placed outward from one end reframes a logarithmic number of times, not per grain.
  double lo[3], hi[3];
  bounds(lo, hi);
  if (sharedBounds) sharedBounds(lo, hi, count_ > 0);
  const bool none = count_ == 0 && !sharedBounds;
  const double v[3] = {x, y, z};
  double extent = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (none) lo[a] = hi[a] = v[a];
    lo[a] = std::min(lo[a], v[a]);
    hi[a] = std::max(hi[a], v[a]);
    extent = std::max(extent, hi[a] - lo[a]);
  }
  reframe(PositionFrame::covering(lo, hi, std::max(extent, 0.05)));
}

void Particles::setPeriod(int axis, double lo, double hi) {
  DEM_ASSERT(count_ == 0 && hi > lo);
  frame_.setPeriod(axis, lo, hi);
}

void Particles::reframe(const PositionFrame& fitted) {
  PositionFrame f = fitted;
  f.keepPeriods(frame_);
  if (f.quantum == frame_.quantum) {
    // The usual build (the extent rarely crosses a power of two): reencode reduces to adding
    // a whole number of quanta to q, which this does without its 128-bit arithmetic and two
    // frexp per coordinate (0.084 ms a build on the softened dryer that way, 0.002 ms this way).
    const std::uint32_t dx = f.quantaShift(frame_, 0), dy = f.quantaShift(frame_, 1), dz = f.quantaShift(frame_, 2);
    for (std::size_t i = 0; i < count_; ++i) {
      rec[i].qx = static_cast<std::int32_t>(static_cast<std::uint32_t>(rec[i].qx) + dx);
      rec[i].qy = static_cast<std::int32_t>(static_cast<std::uint32_t>(rec[i].qy) + dy);
      rec[i].qz = static_cast<std::int32_t>(static_cast<std::uint32_t>(rec[i].qz) + dz);
    }
  } else {
    for (std::size_t i = 0; i < count_; ++i) {
      f.reencode(frame_, 0, rec[i].qx, rx[i]);
      f.reencode(frame_, 1, rec[i].qy, ry[i]);
      f.reencode(frame_, 2, rec[i].qz, rz[i]);
    }
  }
  frame_ = f;
  framed_ = true;
}

std::size_t Particles::packedBytes() const {
  std::size_t bytes = 0;
  forEachColumn([&](const auto& c) { bytes += sizeof(c[0]); });
  return bytes;
}

void Particles::pack(std::size_t i, std::vector<std::byte>& out) const {
  forEachColumn([&](const auto& c) {
    const auto* b = reinterpret_cast<const std::byte*>(&c[i]);
    out.insert(out.end(), b, b + sizeof(c[i]));
  });
}

ParticleIndex Particles::unpack(const std::vector<std::byte>& in, std::size_t& at) {
  const std::size_t k = count_;
  resize(count_ + 1);
  forEachColumn([&](auto& c) {
    std::memcpy(static_cast<void*>(&c[k]), in.data() + at, sizeof(c[k]));
    at += sizeof(c[k]);
  });
  return static_cast<ParticleIndex>(k);
}

void Particles::removeFlagged(std::span<const std::uint8_t> flags) {
  DEM_ASSERT(flags.size() >= count_);
  std::size_t kept = 0;
  std::size_t n = count_;
  forEachColumn([&](auto& c) {
    std::size_t w = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (!flags[k]) c[w++] = c[k];
    kept = w;
  });
  resize(kept);
}

void Particles::permute(std::span<const ParticleIndex> order) {
  DEM_ASSERT(order.size() == count_);
  // The cycles k -> order[k] -> order[order[k]] ... are found once, by their first index, and
  // every column walks only them: the first value is held aside, every other moves once. Grains
  // that kept their place (fixed points) are not visited per column. (A walk of every index per
  // column, with a `done` bit each, made the sort 0.14 ms a build on the softened dryer; 0.075
  // now.)
  std::vector<std::uint32_t> starts;
  {
    std::vector<bool> done(order.size(), false);
    for (std::size_t s = 0; s < order.size(); ++s) {
      if (done[s] || order[s] == s) continue;
      starts.push_back(static_cast<std::uint32_t>(s));
      for (std::size_t k = s; !done[k]; k = order[k]) done[k] = true;
    }
  }
  forEachColumn([&](auto& c) {
    for (const std::uint32_t s : starts) {
      auto first = c[s];
      std::size_t k = s;
      for (;;) {
        const std::size_t j = order[k];
        if (j == s) {
          c[k] = first;
          break;
        }
        c[k] = c[j];
        k = j;
      }
    }
  });
}

void Particles::shrinkToFit() {
  if (rec.capacity() <= padded(count_) + padded(count_) / 4) return;
  forEachColumn([](auto& c) { c.shrink_to_fit(); });
}

std::size_t Particles::bytes() const {
  std::size_t b = 0;
  const_cast<Particles*>(this)->forEachColumn([&](auto& c) { b += c.capacity() * sizeof(c[0]); });
  return b;
}

}  // namespace dem
