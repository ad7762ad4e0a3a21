#include "core/state/particles.hpp"

#include <numbers>

#include "core/error.hpp"

namespace dem {

Particles::Particles(RotationColumns rotation) : rotation_(rotation) {}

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
  std::size_t k = count_;
  resize(count_ + 1);
  x[k] = p.x; y[k] = p.y; z[k] = p.z;
  vx[k] = p.vx; vy[k] = p.vy; vz[k] = p.vz;
  rec[k].radius = p.radius;
  double r = p.radius;
  double mass = static_cast<double>(p.density) * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  rec[k].invMass = static_cast<float>(1.0 / mass);
  tag[k] = p.tag;
  id[k] = nextId_++;
  if (hasRotation()) spin[k].invInertia = static_cast<float>(1.0 / (0.4 * mass * r * r));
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
  // Each cycle k -> order[k] -> order[order[k]] ... is walked once per column: the first value
  // is held aside, every other moves once. `done` marks the indices already placed.
  std::vector<bool> done;
  forEachColumn([&](auto& c) {
    done.assign(order.size(), false);
    for (std::size_t s = 0; s < order.size(); ++s) {
      if (done[s]) continue;
      auto first = c[s];
      std::size_t k = s;
      for (;;) {
        done[k] = true;
        const std::size_t j = order[k];
        if (j == s) { c[k] = first; break; }
        c[k] = c[j];
        k = j;
      }
    }
  });
}

std::size_t Particles::bytes() const {
  std::size_t b = 0;
  const_cast<Particles*>(this)->forEachColumn([&](auto& c) { b += c.capacity() * sizeof(c[0]); });
  return b;
}

}  // namespace dem
