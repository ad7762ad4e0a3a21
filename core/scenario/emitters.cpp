#include "core/scenario/emitters.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace dem {

namespace {

// Deterministic uniform in [0, 1) from two integers (emitter draws: no RNG state to save, the
// same fill for any thread count and after a restart). a names the site (batch and site index),
// b the draw (1, 2, 3: the jitter's axes; 4: the radius) xor the scene's scrambled seed.
double hashUnit(std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull + (a << 6) + (a >> 2));
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ull;
  h ^= h >> 33;
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}
// The same in [-0.5, 0.5) (the jitter).
double hashUniform(std::uint64_t a, std::uint64_t b) { return hashUnit(a, b) - 0.5; }

// MurmurHash3's 64-bit finalizer: a bijection (distinct seeds stay distinct draws) that maps 0
// to 0, so seed 0 draws what the emitters drew before scenes had a seed.
std::uint64_t scrambleSeed(std::uint64_t s) {
  s ^= s >> 33;
  s *= 0xff51afd7ed558ccdull;
  s ^= s >> 33;
  s *= 0xc4ceb9fe1a85ec53ull;
  s ^= s >> 33;
  return s;
}

}  // namespace

Emitters::SizeDraw::SizeDraw(const EmitterSpec& e, bool planar) : sizes(e.sizes) {
  // Mass grows as r^D: a sphere's as r^3, a disk's (of fixed thickness) as r^2.
  const GrainBody body{planar ? GrainBody::Kind::Disk : GrainBody::Kind::Sphere};
  const double dim = body.massExponent();
  lo = smallestRadius(e);
  hi = largestRadius(e);
  if (sizes == EmitterSpec::Sizes::UniformVolume) {
    // Mass uniform in r: number density ~ r^-D, i.e. uniform in x = r^(1 - D), so
    // r = (x_lo + u (x_hi - x_lo))^(1 / (1 - D)).
    power = 1.0 / (1.0 - dim);
    xLo = std::pow(lo, 1.0 - dim);
    xHi = std::pow(hi, 1.0 - dim);
  }
  if (sizes == EmitterSpec::Sizes::Discrete) {
    // Number fractions, cumulated: by volume, a size's number goes as its fraction / r^D.
    radii = e.radii;
    double total = 0.0;
    for (std::size_t k = 0; k < radii.size(); ++k) {
      const double w =
          e.by == EmitterSpec::FractionsBy::Volume ? e.fractions[k] / std::pow(radii[k], dim) : e.fractions[k];
      total += w;
      cumulative.push_back(total);
    }
    for (double& c : cumulative) c /= total;
  }
}

double Emitters::SizeDraw::radius(double u) const {
  switch (sizes) {
    case EmitterSpec::Sizes::One:
      return lo;
    case EmitterSpec::Sizes::Uniform:
      return lo + u * (hi - lo);
    case EmitterSpec::Sizes::UniformVolume:
      return std::clamp(std::pow(xLo + u * (xHi - xLo), power), lo, hi);
    case EmitterSpec::Sizes::Discrete:
      break;
  }
  // The first size whose cumulated fraction exceeds u (the last if u is above all of them by
  // their last bit).
  std::size_t k = 0;
  while (k + 1 < radii.size() && !(u < cumulative[k])) ++k;
  return radii[k];
}

Emitters::Emitters(std::vector<EmitterSpec> specs, double density, bool planar, std::uint64_t seed)
    : specs_(std::move(specs)), density_(density), planar_(planar), seed_(scrambleSeed(seed)), done_(specs_.size(), 0) {
  for (const EmitterSpec& e : specs_) draws_.emplace_back(e, planar_);
}

bool Emitters::emitDue(double t, Particles& p, const std::vector<WallKernel>& walls, double maxRadius) {
  bool any = false;
  for (std::size_t e = 0; e < specs_.size(); ++e) {
    const EmitterSpec& em = specs_[e];
    while (done_[e] < em.batches && em.start + done_[e] * em.interval <= t) {
      emitBatch(e, done_[e], p, walls, maxRadius);
      ++done_[e];
      any = true;
    }
  }
  return any;
}

int Emitters::batchCount() const {
  int n = 0;
  for (const EmitterSpec& e : specs_) n = std::max(n, e.firstTag + e.batches);
  return n;
}

template <class F>
void Emitters::forEachSite(std::size_t k, int batch, const std::vector<WallKernel>& walls, F&& visit) const {
  const EmitterSpec& e = specs_[k];
  const SizeDraw& draw = draws_[k];
  const bool planar = planar_;
  DepthMode depth = planar ? DepthMode::Ignore : DepthMode::Use;
  // The lattice and the jitter are the largest grain's, so no two sites' grains overlap
  // whatever radii they draw.
  const double r = largestRadius(e);
  const Lattice L = latticeOf(e, planar);
  const double pitch = L.pitch, rise = L.rise, shift = L.shift;
  const int nx = static_cast<int>(L.nx), ny = static_cast<int>(L.ny), nz = static_cast<int>(L.nz);
  std::uint64_t site = 0;
  // Bottom layer first, so a capped batch fills the region from below.
  for (int iy = 0; iy < ny; ++iy)
    for (int iz = 0; iz < nz; ++iz)
      for (int ix = 0; ix < nx; ++ix, ++site) {
        const std::uint64_t key = static_cast<std::uint64_t>(batch) * 0x100000000ull + site;
        double j = e.jitter * 2.0 * r;
        ParticleInit pi;
        double odd = (iy % 2) * shift;
        pi.x = e.min.x() + r + odd + ix * pitch + j * hashUniform(key, seed_ ^ 1);
        pi.y = e.min.y() + r + iy * rise + j * hashUniform(key, seed_ ^ 2);
        pi.z = planar ? 0.0 : e.min.z() + r + (planar ? 0.0 : odd) + iz * pitch + j * hashUniform(key, seed_ ^ 3);
        // The site's own radius (one-radius emitters draw nothing: their fill is as it was).
        const double ri = draw.sizes == EmitterSpec::Sizes::One ? r : draw.radius(hashUnit(key, seed_ ^ 4));
        if (firstWallWithin(walls, pi.x, pi.y, pi.z, depth, ri).wall < walls.size()) continue;
        pi.vx = e.velocity.x();
        pi.vy = e.velocity.y();
        pi.vz = planar ? 0.0 : e.velocity.z();
        if (e.randomSpeed > 0.0) {
          // A direction uniform on the sphere (the circle in 2D): z uniform in [-1, 1], the
          // azimuth uniform (Archimedes).
          const double phi = 2.0 * M_PI * hashUnit(key, seed_ ^ 5);
          const double cz = planar ? 0.0 : 2.0 * hashUnit(key, seed_ ^ 6) - 1.0, s = std::sqrt(1.0 - cz * cz);
          pi.vx += e.randomSpeed * s * std::cos(phi);
          pi.vy += e.randomSpeed * s * std::sin(phi);
          pi.vz += e.randomSpeed * cz;
        }
        pi.radius = static_cast<float>(ri);
        pi.density = static_cast<float>(density_);
        pi.tag = e.firstTag + batch;
        if (!visit(pi, ri)) return;
      }
}

Emitters::Lattice Emitters::latticeOf(const EmitterSpec& e, bool planar) {
  const double r = largestRadius(e), near = e.spacing * 2.0 * r;
  // In-layer pitch, layer spacing and the shift of odd layers (see EmitterSpec::Lattice).
  const bool fcc = e.lattice == EmitterSpec::Lattice::Fcc;
  Lattice L;
  L.pitch = near;
  L.rise = !fcc ? near : planar ? near * std::sqrt(3.0) / 2.0 : near / std::sqrt(2.0);
  L.shift = fcc ? 0.5 * L.pitch : 0.0;
  // In doubles: a region of 1e15 sites must be counted, not overflow an int.
  auto count = [](double span, double pitch) { return std::max(0.0, std::floor(span / pitch) + 1.0); };
  L.nx = count(e.max.x() - e.min.x() - 2 * r - L.shift, L.pitch);
  L.ny = count(e.max.y() - e.min.y() - 2 * r, L.rise);
  L.nz = planar ? 1.0 : count(e.max.z() - e.min.z() - 2 * r - L.shift, L.pitch);
  return L;
}

double Emitters::latticeSites(const EmitterSpec& e, bool planar) {
  const Lattice L = latticeOf(e, planar);
  return L.nx * L.ny * L.nz;
}

double Emitters::grainBound(const EmitterSpec& e, bool planar) {
  const double sites = latticeSites(e, planar);
  return (e.perBatch > 0 ? std::min(sites, static_cast<double>(e.perBatch)) : sites) * e.batches;
}

std::size_t Emitters::sitesPerBatch(std::size_t k, int batch, const std::vector<WallKernel>& walls) const {
  const EmitterSpec& e = specs_[k];
  const std::size_t cap =
      e.perBatch > 0 ? static_cast<std::size_t>(e.perBatch) : std::numeric_limits<std::size_t>::max();
  std::size_t sites = 0;
  forEachSite(k, batch, walls, [&](const ParticleInit&, double) { return ++sites < cap; });
  return sites;
}

std::size_t Emitters::planned(const std::vector<WallKernel>& walls) const {
  std::size_t total = 0;
  for (std::size_t k = 0; k < specs_.size(); ++k) {
    const std::size_t sites = sitesPerBatch(k, 0, walls);
    total += sites * static_cast<std::size_t>(specs_[k].batches);
  }
  return total;
}

void Emitters::emitBatch(std::size_t k, int batch, Particles& p, const std::vector<WallKernel>& walls,
                         double maxRadius) {
  const EmitterSpec& e = specs_[k];
  // Existing grains, hashed by cell, so new ones never overlap them: a cell of the largest
  // diameter holds every pair that can touch in the 3 x 3 x 3 cells centred on a new grain.
  double h = 2.0 * std::max(maxRadius, largestRadius(e));
  auto cellKey = [&](double x, double y, double z) {
    auto c = [&](double v) { return static_cast<std::int64_t>(std::floor(v / h)) & 0x1FFFFF; };
    return (c(x) << 42) | (c(y) << 21) | c(z);
  };
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> occupied;
  for (std::size_t i = 0; i < p.size(); ++i)
    occupied[cellKey(p.px(i), p.py(i), p.pz(i))].push_back(static_cast<std::uint32_t>(i));
  auto freeAt = [&](const ParticleInit& q, double r) {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = occupied.find(cellKey(q.x + dx * h, q.y + dy * h, q.z + dz * h));
          if (it == occupied.end()) continue;
          for (std::uint32_t j : it->second) {
            double ddx = q.x - p.px(j), ddy = q.y - p.py(j), ddz = q.z - p.pz(j);
            double rs = r + static_cast<double>(p.rec[j].radius);
            if (ddx * ddx + ddy * ddy + ddz * ddz < rs * rs) return false;
          }
        }
    return true;
  };
  // Across a periodic seam too: the site's images one period on either side (grains are kept
  // in the period, so a site within it meets a grain across the seam only there).
  const PositionFrame& frame = p.frame();
  auto freeOfGrains = [&](const ParticleInit& q, double r) {
    const int sx = frame.periodic(0) ? 1 : 0, sy = frame.periodic(1) ? 1 : 0, sz = frame.periodic(2) ? 1 : 0;
    for (int ix = -sx; ix <= sx; ++ix)
      for (int iy = -sy; iy <= sy; ++iy)
        for (int iz = -sz; iz <= sz; ++iz) {
          ParticleInit image = q;
          image.x += ix * frame.period[0];
          image.y += iy * frame.period[1];
          image.z += iz * frame.period[2];
          if (!freeAt(image, r)) return false;
        }
    return true;
  };
  // The sites are visited, not listed (a 1M-grain batch would hold 64 bytes a grain of them at
  // the set-up's peak), and the columns reserved once for the most this batch can place, so
  // they do not grow by doubling (old and new copies at once).
  // Growing by half at least: many small batches (the dryer's) do not copy every column each.
  auto reserveFor = [&](std::size_t more) {
    const std::size_t need = p.size() + more;
    if (need > p.capacity()) p.reserve(std::max(need, p.capacity() + p.capacity() / 2));
  };
  int placed = 0;
  if (!shareOccupancy) {
    reserveFor(sitesPerBatch(k, batch, walls));
    forEachSite(k, batch, walls, [&](const ParticleInit& q, double r) {
      if (e.perBatch > 0 && placed >= e.perBatch) return false;
      if (freeOfGrains(q, r)) {
        p.add(q);
        ++placed;
      }
      return true;
    });
    return;
  }
  // Split over processes: every site's test first, made global, then the same placement as
  // above on every process (the test reads only the grains there before the batch), each
  // keeping its share: a batch of 1M grains is not held whole by every process.
  std::vector<std::uint8_t> taken;
  forEachSite(k, batch, walls, [&](const ParticleInit& q, double r) {
    taken.push_back(freeOfGrains(q, r) ? 0 : 1);
    return true;
  });
  shareOccupancy(taken);
  std::size_t free = 0;
  for (std::uint8_t t : taken) free += t == 0;
  if (e.perBatch > 0) free = std::min(free, static_cast<std::size_t>(e.perBatch));
  // Not a structured binding: the lambda below captures them (clang before 16 refuses that).
  const std::pair<std::size_t, std::size_t> share =
      shareOf ? shareOf(free) : std::pair<std::size_t, std::size_t>{0, free};
  const std::size_t first = share.first, last = share.second;
  reserveFor(last - first);
  std::size_t site = 0;
  forEachSite(k, batch, walls, [&](const ParticleInit& q, double) {
    if (e.perBatch > 0 && placed >= e.perBatch) return false;
    if (!taken[site++]) {
      const auto at = static_cast<std::size_t>(placed);
      if (at >= first && at < last)
        p.add(q);
      else
        p.skip(q);
      ++placed;
    }
    return true;
  });
}

}  // namespace dem
