// The SIMD force kernel against the scalar reference, for every effect set.
//
// Tolerance: none. Both kernels evaluate contactForce<E, T> with the same operations in the
// same order per particle (no FMA, the same fixed-point differences in both), masked lanes add exact
// zeros, so forces, torques and tangential history must agree bit for bit; a mismatch of one ulp
// is a real divergence (e.g. an implicit FMA or a reordered sum), not noise.
#include <cmath>
#include <cstring>
#include <random>

#include <catch2/catch.hpp>

#include "core/integrate/stepper.hpp"
#include "core/scenes/packing.hpp"
#include "core/world.hpp"

using namespace dem;

namespace {

// A jittered, slightly compressed lattice: most neighbour pairs overlap by up to ~2 % of d, a few
// are in the skin only; random predicted and angular velocities and history. n is chosen so the
// last block has padding lanes (tails).
struct Fixture {
  Particles p{RotationColumns::Present};
  CellGrid grid;
  NeighborList list;
  std::vector<std::uint32_t> wallStart;
  std::vector<std::uint16_t> wallIndex;
  std::vector<ForceTotals> partials;
  Dimension dim;

  Fixture(std::size_t n, Dimension d, unsigned seed, std::int32_t narrowSpan = NeighborList::kNarrowSpan) : dim(d) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double diam = 0.01, pitch = 0.99 * diam;
    int side = d == Dimension::Three ? static_cast<int>(std::ceil(std::cbrt(double(n))))
                                     : static_cast<int>(std::ceil(std::sqrt(double(n))));
    for (std::size_t k = 0; k < n; ++k) {
      ParticleInit q;
      int ix = static_cast<int>(k % side), iy = static_cast<int>((k / side) % side),
          iz = static_cast<int>(k / side / side);
      // Offset far from the origin (a tall tower) so the double differences matter.
      q.x = 0.3 + ix * pitch + 0.01 * diam * u(rng);
      q.y = 1.0 + iy * pitch + 0.01 * diam * u(rng);
      q.z = d == Dimension::Three ? 0.2 + iz * pitch + 0.01 * diam * u(rng) : 0.0;
      q.radius = static_cast<float>(0.5 * diam * (1.0 + 0.05 * u(rng)));
      p.add(q);
    }
    std::vector<ParticleIndex> order;
    grid.sortParticles(p, 0.012f, d, order);
    grid.setNarrowSpan(narrowSpan);
    grid.buildNeighbors(p, 0.012f, 0.002f, d, list);
    for (std::size_t i = 0; i < n; ++i) {
      // The records take u = v at the start of a run (context().kick is off).
      p.vx[i] = static_cast<float>(0.1 * u(rng));
      p.vy[i] = static_cast<float>(0.1 * u(rng));
      p.vz[i] = d == Dimension::Three ? static_cast<float>(0.1 * u(rng)) : 0.0f;
      p.spin[i].wx = static_cast<float>(10 * u(rng));
      p.spin[i].wy = static_cast<float>(10 * u(rng));
      p.spin[i].wz = static_cast<float>(10 * u(rng));
    }
    std::size_t slots = list.historySlots();
    list.sx.assign(slots, 0.0f);
    list.sy.assign(slots, 0.0f);
    list.sz.assign(slots, 0.0f);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < list.neighbors(i); ++k) {
        std::size_t h = list.historySlot(i, k);
        list.sx[h] = static_cast<float>(2e-6 * u(rng));
        list.sy[h] = static_cast<float>(2e-6 * u(rng));
        list.sz[h] = static_cast<float>(2e-6 * u(rng));
      }
    wallStart.assign(1, 0);  // no wall grains
  }

  StepContext context(const ContactCoefficients& k, int threads) {
    StepContext c;
    c.p = &p;
    c.list = &list;
    c.wallStart = wallStart.data();
    c.wallIndex = wallIndex.data();
    c.pp = k;
    c.dt = 5e-6;
    c.threads = threads;
    c.partials = &partials;
    return c;
  }
};

template <class C>
bool sameBits(const C& a, const C& b, std::size_t n) {
  // n == 0: an empty column's data() may be null, which memcmp must not see (UBSan).
  return n == 0 || std::memcmp(a.data(), b.data(), n * sizeof(a[0])) == 0;
}

ContactCoefficients paperCoefficients() {
  ContactCoefficients k;
  k.kn = 5.5e5f;
  k.ks = 5.5e5f;
  k.muN = 600.0f;
  k.muS = 300.0f;
  k.friction = 0.5f;
  // Read only with Effect::RollingResistance. The fixture's spins (10 rad/s) put most contacts'
  // rolling torque at its one-step cap and those barely touching at mu_r R_eff |F_n|.
  k.rolling = 0.1f;
  return k;
}

// One coefficient set per law (the fixture's radii differ by up to 10 %, so the per-pair terms
// differ between lanes), each with a clipping floor set as well as not.
std::vector<ContactCoefficients> everyLaw() {
  std::vector<ContactCoefficients> out;
  ContactCoefficients lin = paperCoefficients();
  out.push_back(lin);
  ContactCoefficients pair = lin;
  pair.law = LawKind::LinearPair;
  pair.pairDamping = static_cast<float>(2.0 * dampingRatio(0.5) * std::sqrt(5.5e5));
  out.push_back(pair);
  ContactCoefficients hm = lin;
  hm.law = LawKind::HertzMindlin;
  hm.hertzK = static_cast<float>(4.0 / 3.0 * 5e7);
  hm.tangentRatio = static_cast<float>(std::sqrt(8.0 * 2e7 / (4.0 / 3.0 * 5e7)));
  hm.alpha = static_cast<float>(alphaFromRestitution(0.5));
  out.push_back(hm);
  ContactCoefficients clipped = hm;
  setClip(clipped, NormalClip::Force);
  out.push_back(clipped);
  return out;
}

// Runs one kernel on a copy of the fixture and returns the copy.
Fixture run(const Fixture& f0, EffectSet e, KernelKind kind, const ContactCoefficients& k,
            ForceTotals* totals = nullptr, int threads = 1) {
  Fixture f = f0;
  StepContext c = f.context(k, threads);
  ForceTotals t = kernelFor(e, kind, k.law).forces(c);
  if (totals) *totals = t;
  return f;
}

void checkSame(const Fixture& a, const Fixture& b, bool friction) {
  std::size_t n = a.p.size();
  CHECK(sameBits(a.p.fx, b.p.fx, a.p.paddedSize()));
  CHECK(sameBits(a.p.fy, b.p.fy, a.p.paddedSize()));
  CHECK(sameBits(a.p.fz, b.p.fz, a.p.paddedSize()));
  if (friction) {
    CHECK(sameBits(a.p.tx, b.p.tx, n));
    CHECK(sameBits(a.p.ty, b.p.ty, n));
    CHECK(sameBits(a.p.tz, b.p.tz, n));
    CHECK(sameBits(a.list.sx, b.list.sx, a.list.historySlots()));
    CHECK(sameBits(a.list.sy, b.list.sy, a.list.historySlots()));
    CHECK(sameBits(a.list.sz, b.list.sz, a.list.historySlots()));
  }
}

}  // namespace

TEST_CASE("simd kernel equals the scalar reference bit for bit, every law and effect set, tails included", "[simd]") {
  for (Dimension d : {Dimension::Three, Dimension::Two}) {
    for (std::size_t n : {std::size_t(1), std::size_t(37), std::size_t(1000), std::size_t(5003)}) {
      Fixture f(n, d, 7u + static_cast<unsigned>(n));
      for (std::size_t index = 0; index < kKernelVariants; ++index)
        for (const ContactCoefficients& k : everyLaw()) {
          // Every table entry; one whose rolling bit needs friction names the entry without it.
          const std::uint32_t bits = kernelBits(index);
          EffectSet e{bits};
          if (e.has(Effect::Planar2D) != (d == Dimension::Two)) continue;
          INFO("n " << n << " effects " << bits << " law " << lawName(k.law) << " clip " << k.clipNormal);
          ForceTotals ts, tv;
          Fixture a = run(f, e, KernelKind::Scalar, k, &ts);
          Fixture b = run(f, e, KernelKind::Simd, k, &tv);
          checkSame(a, b, e.has(Effect::Friction));
          CHECK(ts.pairSlots == tv.pairSlots);
          CHECK(ts.maxOverlap == tv.maxOverlap);
          if (n >= 37) CHECK(ts.pairSlots > n);  // the fixture really has contacts
          if (n >= 37 && e.has(Effect::RollingResistance)) {
            // The rolling torque is there: the torques differ from friction's alone.
            Fixture plain =
                run(f, EffectSet{bits & ~static_cast<std::uint32_t>(Effect::RollingResistance)}, KernelKind::Simd, k);
            CHECK_FALSE(sameBits(plain.p.tz, b.p.tz, n));
          }
          // Padding lanes stay inert.
          for (std::size_t i = n; i < a.p.paddedSize(); ++i) CHECK(b.p.fx[i] == 0.0f);
        }
    }
  }
}

TEST_CASE("int16 and int32 neighbour offsets give the same forces, both kernels", "[simd]") {
  // Same particles and history (same seed), one list forced to int32 offsets.
  for (Dimension d : {Dimension::Three, Dimension::Two}) {
    Fixture narrow(2003, d, 11u), wide(2003, d, 11u, 0);
    REQUIRE(narrow.list.narrow());
    REQUIRE_FALSE(wide.list.narrow());
    for (std::size_t index = 0; index < kKernelVariants; ++index) {
      const std::uint32_t bits = kernelBits(index);
      EffectSet e{bits};
      if (e.has(Effect::Planar2D) != (d == Dimension::Two)) continue;
      INFO("effects " << bits);
      for (KernelKind kind : {KernelKind::Simd, KernelKind::Scalar}) {
        ForceTotals tn, tw;
        Fixture a = run(narrow, e, kind, paperCoefficients(), &tn);
        Fixture b = run(wide, e, kind, paperCoefficients(), &tw);
        checkSame(a, b, e.has(Effect::Friction));
        CHECK(tn.pairSlots == tw.pairSlots);
        CHECK(tn.pairSlots > 2003);
      }
    }
  }
}

TEST_CASE("simd specialisations equal the all-effects kernel with zeroed coefficients", "[simd]") {
  for (Dimension d : {Dimension::Three, Dimension::Two}) {
    Fixture f(1000, d, 3u);
    const std::uint32_t dim = d == Dimension::Two ? static_cast<std::uint32_t>(Effect::Planar2D) : 0u;
    const EffectSet all{
        dim | static_cast<std::uint32_t>(Effect::Gravity) | static_cast<std::uint32_t>(Effect::NormalDamping) |
        static_cast<std::uint32_t>(Effect::Friction) | static_cast<std::uint32_t>(Effect::RollingResistance)};
    const std::uint32_t friction = static_cast<std::uint32_t>(Effect::Friction);
    for (std::uint32_t extra : {0u, static_cast<std::uint32_t>(Effect::NormalDamping), friction,
                                friction | static_cast<std::uint32_t>(Effect::RollingResistance)}) {
      EffectSet e{dim | extra};
      ContactCoefficients k = paperCoefficients();
      // Zero what e lacks: a specialisation is the general kernel with its terms switched off.
      if (!e.has(Effect::NormalDamping)) k.muN = 0.0f;
      if (!e.has(Effect::Friction)) {
        k.ks = 0.0f;
        k.muS = 0.0f;
        k.friction = 0.0f;
      }
      if (!e.has(Effect::RollingResistance)) k.rolling = 0.0f;
      INFO("effects " << e.bits);
      for (KernelKind kind : {KernelKind::Scalar, KernelKind::Simd}) {
        Fixture spec = run(f, e, kind, k), gen = run(f, all, kind, k);
        CHECK(sameBits(spec.p.fx, gen.p.fx, f.p.size()));
        CHECK(sameBits(spec.p.fy, gen.p.fy, f.p.size()));
        CHECK(sameBits(spec.p.fz, gen.p.fz, f.p.size()));
      }
    }
  }
}

TEST_CASE("simd kernel: 1 and 2 threads give the same forces and the same state hash", "[simd][threads]") {
  Fixture f(6000, Dimension::Three, 11u);
  EffectSet e{static_cast<std::uint32_t>(Effect::NormalDamping) | static_cast<std::uint32_t>(Effect::Friction)};
  ForceTotals t1, t2;
  Fixture a = run(f, e, KernelKind::Simd, paperCoefficients(), &t1, 1);
  Fixture b = run(f, e, KernelKind::Simd, paperCoefficients(), &t2, 2);
  checkSame(a, b, true);
  CHECK(t1.pairSlots == t2.pairSlots);

  // Whole worlds: the packing with friction, SIMD vs scalar and 1 vs 2 threads.
  for (auto [mu, mr] : {std::pair{0.0, 0.0}, std::pair{0.5, 0.0}, std::pair{0.5, 0.1}}) {
    PackingOptions po;
    po.particles = 7000;  // 7 chunks: two threads used (threadsFor)
    po.friction = mu;
    po.rollingFriction = mr;
    // The hash covers positions and velocities; the spins (kicked after each force pass, not
    // with the velocities) and torques are compared bit for bit.
    std::uint64_t hash[3];
    std::vector<SpinRecord> spin[3];
    std::vector<float> torque[3];
    int k = 0;
    for (auto [kind, threads] :
         {std::pair{KernelKind::Scalar, 1}, std::pair{KernelKind::Simd, 1}, std::pair{KernelKind::Simd, 2}}) {
      World w(packingScene(po));
      w.setKernel(kind);
      w.setThreads(threads);
      REQUIRE(w.threadsUsed() == threads);
      // The packing starts as a touching bed (~4.7 contacts per grain): every step has contacts.
      for (int s = 0; s < 600; ++s) w.step();
      CHECK(w.diagnostics().contacts > w.particles().size());
      const Particles& p = w.particles();
      spin[k].assign(p.spin.begin(), p.spin.end());
      torque[k].assign(p.tz.begin(), p.tz.end());
      hash[k++] = w.stateHash();
    }
    INFO("friction " << mu << " rolling friction " << mr);
    CHECK(hash[0] == hash[1]);
    CHECK(hash[1] == hash[2]);
    REQUIRE((mu > 0) == !spin[0].empty());
    for (int run = 1; run < 3; ++run) {
      REQUIRE(spin[run].size() == spin[0].size());
      CHECK(
          (spin[0].empty() || std::memcmp(spin[0].data(), spin[run].data(), spin[0].size() * sizeof(SpinRecord)) == 0));
      CHECK(torque[run] == torque[0]);
    }
    if (mu > 0) {  // the spins did turn: the comparison is not of zeros
      float most = 0;
      for (const SpinRecord& s : spin[0]) most = std::max(most, std::abs(s.wx) + std::abs(s.wy) + std::abs(s.wz));
      CHECK(most > 0.0f);
    }
  }
}

TEST_CASE("the drift's record stores equal a repack from the columns, tails included", "[simd]") {
  // The drift writes positions and u into the records (AVX-512: transposed whole-line
  // stores); a repack after it computes them from the columns instead. Both kernels read the
  // records, so an error here would not show as a SIMD / scalar difference.
  for (Dimension d : {Dimension::Three, Dimension::Two}) {
    for (std::size_t n : {std::size_t(37), std::size_t(1000), std::size_t(5003)}) {
      Fixture f(n, d, 5u + static_cast<unsigned>(n));
      for (bool friction : {false, true}) {
        std::uint32_t bits =
            static_cast<std::uint32_t>(Effect::Gravity) | static_cast<std::uint32_t>(Effect::NormalDamping);
        if (friction) bits |= static_cast<std::uint32_t>(Effect::Friction);
        if (d == Dimension::Two) bits |= static_cast<std::uint32_t>(Effect::Planar2D);
        EffectSet e{bits};
        INFO("n " << n << " effects " << bits);
        Fixture g = f;
        StepContext c = g.context(paperCoefficients(), 1);
        c.gravity[1] = -9.81;
        kernelFor(e).forces(c);  // forces for the drift's kick
        c.kick = true;
        kernelFor(e).kickDrift(c);
        REQUIRE(g.list.packed);
        auto rec = g.p.rec;
        g.list.packed = false;
        kernelFor(e).forces(c);  // repacks first, from the drifted columns
        CHECK(std::memcmp(rec.data(), g.p.rec.data(), rec.size() * sizeof(rec[0])) == 0);
      }
    }
  }
}

TEST_CASE("the fp64 reference kernel agrees with the fp32 kernels to fp32's rounding, every law", "[simd][fp64]") {
  // Not bit for bit: double arithmetic is the point. The fixture's overlaps are ~1e-4 m on
  // 0.01 m centre distances, so fp32's relative error in a force is ~1e-7 / 1e-2 of the distance
  // over the overlap, ~1e-5; the bound is 1e-4 of the largest force.
  Fixture f(1000, Dimension::Three, 5u);
  const EffectSet friction{static_cast<std::uint32_t>(Effect::NormalDamping) |
                           static_cast<std::uint32_t>(Effect::Friction)};
  for (const EffectSet e : {friction, friction.with(Effect::RollingResistance)})
    for (const ContactCoefficients& k : everyLaw()) {
      Fixture a = run(f, e, KernelKind::Simd, k), b = run(f, e, KernelKind::ScalarFp64, k);
      double worst = 0.0, largest = 0.0, worstT = 0.0, largestT = 0.0;
      for (std::size_t i = 0; i < f.p.size(); ++i) {
        largest = std::max(largest, std::abs(static_cast<double>(b.p.fx[i])));
        worst = std::max(worst, std::abs(static_cast<double>(a.p.fx[i]) - static_cast<double>(b.p.fx[i])));
        largestT = std::max(largestT, std::abs(static_cast<double>(b.p.tz[i])));
        worstT = std::max(worstT, std::abs(static_cast<double>(a.p.tz[i]) - static_cast<double>(b.p.tz[i])));
      }
      INFO("effects " << e.bits << " law " << lawName(k.law) << ": largest |f| " << largest
                      << " N, largest fp32 - fp64 " << worst << " N; largest |t_z| " << largestT
                      << " N m, largest fp32 - fp64 " << worstT << " N m");
      CHECK(largest > 0.0);
      CHECK(worst < 1e-4 * largest);
      CHECK(worst > 0.0);  // the two arithmetics really differ
      // Torques, the rolling torque's included, to the same bound.
      CHECK(largestT > 0.0);
      CHECK(worstT < 1e-4 * largestT);
    }
}
