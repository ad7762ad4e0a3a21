// The contact laws and the accuracy knobs against closed forms: Hertz's elastic impact, the
// restitution of each law for equal and unequal pairs and against a wall, and what each knob
// changes. Tolerances are stated per check; dt = t_c / 50 unless a check says otherwise.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "core/analysis/observables.hpp"
#include "core/contact/families.hpp"
#include "core/contact/laws.hpp"
#include "core/scenes/fidelity.hpp"
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

using namespace dem;

namespace {

constexpr double kPi = 3.14159265358979323846;
double mass(double r) { return 1000.0 * 4.0 / 3.0 * kPi * r * r * r; }

// Grain 0 at the origin moving +x at v, grain 1 (or a wall at x = gap) approaching at -v
// (relative speed 2v), no gravity. `grain` is the [grain] table's body, `extra` more tables.
std::string impactScene(double r1, double r2, double v, double dt, const std::string& grain, bool wall = false,
                        const std::string& walls = "") {
  std::string s = fmt::format("[simulation]\ngravity = [0, 0, 0]\n{}\n[grain]\n{}\n",
                              dt > 0 ? fmt::format("dt = {}", dt) : "", grain);
  s += fmt::format("[[particle]]\nposition = [0, 0, 0]\nvelocity = [{}, 0, 0]\nradius = {}\n", v, r1);
  if (wall) {
    s += fmt::format(
        "[walls]\n{}\n[[wall]]\nname = \"target\"\ntype = \"plane\"\npoint = [{}, 0, 0]\nnormal = [-1, 0, 0]\n", walls,
        r1 + 1e-4);
  } else {
    s += fmt::format("[[particle]]\nposition = [{}, 0, 0]\nvelocity = [{}, 0, 0]\nradius = {}\n", r1 + r2 + 2e-4, -v,
                     r2);
  }
  return s;
}

struct Impact {
  double restitution = 0, contactTime = 0, peakOverlap = 0, peakForce = 0;
};

// Steps a two-body impact to its end, measured by dem accuracy's ImpactProbe (restitution from
// the free-flight speeds, contact time from the overlap's interpolated zero crossings, peak
// overlap through the top three steps); the peak force over the steps here.
Impact measure(World& w, bool wall) {
  const Particles& p = w.particles();
  ImpactProbe probe(w);
  probe.sample(w);
  w.addProbe(probe);
  Impact m;
  ImpactObservables o = probe.finish(w);
  while (std::isnan(o.contactTime) && w.time() < 0.5) {
    w.step();
    const std::size_t i = wall || p.id[0] == 0 ? 0 : 1;  // the grain of id 0
    m.peakForce = std::max(m.peakForce, std::abs(static_cast<double>(p.fx[i])));
    o = probe.finish(w);
  }
  w.removeProbe(probe);
  REQUIRE(std::isfinite(o.contactTime));
  m.contactTime = o.contactTime;
  m.restitution = o.restitution;
  m.peakOverlap = o.peakOverlap;
  return m;
}

Impact impact(const std::string& scene, bool wall = false) {
  World w(parseScene(scene, "impact"));
  return measure(w, wall);
}

const char* kHertzGrain = "model = \"hertz_mindlin\"\nyoung_modulus = 1e8\npoisson_ratio = 0.3\n";

}  // namespace

TEST_CASE("Tsuji's alpha gives back the restitution it was found for", "[physics][hertz]") {
  CHECK(alphaFromRestitution(1.0) == 0.0);
  for (double e : {0.95, 0.8, 0.5, 0.2, 0.05}) {
    const double a = alphaFromRestitution(e);
    INFO("e " << e << " alpha " << a);
    CHECK(a > 0.0);
    CHECK(std::abs(tsujiRestitution(a) - e) < 1e-6);
  }
  // The restitution falls with alpha.
  CHECK(tsujiRestitution(0.1) > tsujiRestitution(0.5));
}

TEST_CASE("Hertz-Mindlin elastic impact: peak overlap, peak force and contact time match Hertz within 1 %",
          "[physics][hertz]") {
  for (double v : {0.1, 0.5, 2.0}) {
    const double r = 0.005, mStar = 0.5 * mass(r), rStar = 0.5 * r;
    const double eStar = effectiveYoung(1e8, 0.3, 1e8, 0.3);
    const double tc = hertzContactTime(eStar, rStar, mStar, 2 * v);
    Impact m = impact(impactScene(r, r, v, tc / 50, kHertzGrain));
    INFO(fmt::format("v {}: t_c {:.5e} (Hertz {:.5e}), peak overlap {:.5e} ({:.5e}), force {:.5e} ({:.5e}), e {:.6f}",
                     2 * v, m.contactTime, tc, m.peakOverlap, hertzPeakOverlap(eStar, rStar, mStar, 2 * v), m.peakForce,
                     hertzPeakForce(eStar, rStar, mStar, 2 * v), m.restitution));
    CHECK(m.contactTime == Approx(tc).epsilon(0.01));
    CHECK(m.peakOverlap == Approx(hertzPeakOverlap(eStar, rStar, mStar, 2 * v)).epsilon(0.01));
    CHECK(m.peakForce == Approx(hertzPeakForce(eStar, rStar, mStar, 2 * v)).epsilon(0.01));
    CHECK(m.restitution == Approx(1.0).epsilon(0.002));
  }
}

TEST_CASE("restitution per pair: both laws give the asked e within 1-2 % for equal and unequal pairs and walls",
          "[physics][hertz]") {
  for (bool hertz : {false, true})
    for (double e : {0.9, 0.5, 0.2})
      for (auto [r1, r2, wall] :
           {std::tuple{0.005, 0.005, false}, std::tuple{0.005, 0.01, false}, std::tuple{0.005, 0.005, true}}) {
        const std::string law = hertz ? std::string(kHertzGrain) : "kn = 5.5e5\n";
        const std::string grain = law + fmt::format("restitution = {}\n", e);
        const std::string walls = fmt::format("restitution = {}\n", e) + (hertz ? "young_modulus = 2e8\n" : "");
        // dt = t_c / 50 of the scene's own shortest contact (dt_safety), at the impact speed.
        const std::string scene = impactScene(r1, r2, 0.5, 0.0, grain, wall, walls);
        SceneSpec spec = parseScene(scene, "impact");
        spec.simulation.dtSafety = 0.02;
        spec.simulation.impactSpeed = wall ? 0.5 : 1.0;
        World w(spec);
        Impact m = measure(w, wall);
        INFO(fmt::format("{} e {} r {} {} {}: measured {:.5f}, t_c {:.4e}, dt {:.4e}", hertz ? "hertz" : "linear", e,
                         r1, r2, wall ? "wall" : "pair", m.restitution, m.contactTime, w.timeStep().dt));
        // e = 0.2 under the linear law: within 2 % (the last step's dashpot pull, see the phase test).
        CHECK(m.restitution == Approx(e).epsilon(!hertz && e < 0.3 ? 0.02 : 0.01));
      }
}

TEST_CASE("knobs: softening keeps the restitution and the steps per contact", "[knobs]") {
  const std::string scene = impactScene(0.005, 0.005, 0.5, 2e-6, "kn = 5.5e5\nrestitution = 0.5\n");
  SceneSpec base = parseScene(scene, "impact");
  World w1(base);
  for (double s : {10.0, 100.0}) {
    SceneSpec soft = base;
    applyKnob(soft, "softening", fmt::format("{}", s));
    World ws(soft);
    INFO("softening " << s);
    // An explicit dt follows the contact time: sqrt(s) for the linear law.
    CHECK(ws.timeStep().dt == Approx(w1.timeStep().dt * std::sqrt(s)).epsilon(1e-6));
    CHECK(ws.timeStep().contactTime == Approx(w1.timeStep().contactTime * std::sqrt(s)).epsilon(1e-6));
    World wa(base);
    Impact a = measure(wa, false), b = measure(ws, false);
    CHECK(b.restitution == Approx(a.restitution).epsilon(0.01));
    CHECK(b.peakOverlap == Approx(a.peakOverlap * std::sqrt(s)).epsilon(0.03));
  }
  CHECK_THROWS_WITH(applyKnob(base, "softening", "0.5"), Catch::Contains("softening") && Catch::Contains("0.5"));
  CHECK_THROWS_WITH(applyKnob(base, "stiffness", "2"), Catch::Contains("unknown knob 'stiffness'"));
}

TEST_CASE("knobs: clipping the normal force removes the dashpot's pull and raises a damped contact's e", "[knobs]") {
  const std::string scene = impactScene(0.005, 0.005, 0.5, 1e-6, "kn = 5.5e5\nrestitution = 0.2\n");
  SceneSpec none = parseScene(scene, "impact"), force = none, cap = none;
  applyKnob(force, "clip", "force");
  applyKnob(cap, "clip", "cap");
  const double eNone = impact(scene).restitution;
  World wf(force), wc(cap);
  const double eForce = measure(wf, false).restitution, eCap = measure(wc, false).restitution;
  INFO("e none " << eNone << " force " << eForce << " cap " << eCap);
  CHECK(eNone == Approx(0.2).epsilon(0.01));
  CHECK(eForce > eNone + 0.02);  // no pull at the end: the grains leave faster
  CHECK(eCap == eNone);          // without friction the cap has nothing to cap
}

TEST_CASE("knobs: friction_history = none drops the slip columns, and needs friction", "[knobs][friction]") {
  // Two frictional grains within each other's reach: with history the list keeps a slip slot
  // for their pair, without it none (the physics is tests/core/friction_history_test.cpp).
  const std::string scene = impactScene(0.005, 0.005, 0.5, 2e-6, "kn = 5.5e5\nrestitution = 0.5\nfriction = 0.5\n");
  SceneSpec full = parseScene(scene, "impact"), none = full;
  applyKnob(none, "friction_history", "none");
  CHECK_FALSE(none.simulation.frictionHistory);
  World wf(full), wn(none);
  CHECK_FALSE(wf.effects().has(Effect::HistoryFree));
  CHECK(wn.effects().has(Effect::HistoryFree));
  CHECK(wn.effects().has(Effect::Friction));
  CHECK(wf.historyBytes() > 0);
  CHECK(wn.historyBytes() == 0);
  CHECK_THROWS_WITH(applyKnob(none, "friction_history", "partial"), Catch::Contains("friction_history") &&
                                                                        Catch::Contains("full or none") &&
                                                                        Catch::Contains("partial"));
  // A frictionless scene has no history to drop: refused by field, not ignored.
  SceneSpec smooth = parseScene(impactScene(0.005, 0.005, 0.5, 2e-6, "kn = 5.5e5\nrestitution = 0.5\n"), "impact");
  applyKnob(smooth, "friction_history", "none");
  CHECK_THROWS_WITH(World(smooth), Catch::Contains("simulation.friction_history") && Catch::Contains("needs friction"));
}

TEST_CASE("knobs: law = hertz_mindlin on a linear scene keeps the contact time at the impact speed", "[knobs][hertz]") {
  SceneSpec lin = parseScene(impactScene(0.005, 0.005, 0.5, 0.0, "kn = 5.5e5\n"), "impact");
  lin.simulation.dtSafety = 0.02;
  SceneSpec hm = lin;
  applyKnob(hm, "law", "hertz_mindlin");
  CHECK(hm.grain.model == ContactModel::HertzMindlin);
  CHECK(hm.grain.youngModulus > 0.0);
  World wl(lin), wh(hm);
  CHECK(wh.timeStep().contactTime == Approx(wl.timeStep().contactTime).epsilon(1e-6));
  const Impact a = measure(wl, false), b = measure(wh, false);
  // The impact speed is 1 m/s (2 x 0.5), the knob's default.
  CHECK(b.contactTime == Approx(a.contactTime).epsilon(0.01));
}

TEST_CASE("fidelity presets set their knobs, and the scene's own knob fields win", "[knobs]") {
  const std::string body = "[[emitter]]\nmin = [0, 0, 0]\nmax = [0.1, 0.1, 0.1]\nradius = 0.005\n";
  SceneSpec fast = parseScene("[simulation]\nfidelity = \"fast\"\n" + body, "f");
  CHECK(fast.simulation.softening == 100.0);
  CHECK(fast.simulation.skin == Approx(0.8 * 0.005));
  SceneSpec own = parseScene("[simulation]\nfidelity = \"interactive\"\nsoftening = 30\n" + body, "f");
  CHECK(own.simulation.softening == 30.0);
  SceneSpec ref = parseScene("[simulation]\nfidelity = \"reference\"\ndt = 1e-5\n" + body, "f");
  World wr(ref);
  CHECK(wr.timeStep().dt <= 1e-5);
  CHECK(wr.timeStep().dt == Approx(std::min(1e-5, 0.04 * wr.timeStep().contactTime)));
  CHECK_THROWS_WITH(parseScene("[simulation]\nfidelity = \"quick\"\n" + body, "f"),
                    Catch::Contains("fidelity") && Catch::Contains("quick"));
  CHECK_THROWS_WITH(parseScene("[grain]\nmodel = \"hertz_mindlin\"\n" + body, "f"), Catch::Contains("young_modulus"));
}

TEST_CASE("restitution over contact phases at dt = t_c / 50, equal grains", "[physics]") {
  // The contact starts at a different instant within a step for each initial gap. Measured
  // worst over 16 phases: e = 0.9 within 0.4 %, 0.5 within 0.2 %; e = 0.2 within 0.2 % but for one phase
  // at 6.4 %, where the last sample inside the contact has a tiny overlap and the dashpot's full
  // pull acts for a whole step (c dt / m is 6 % of the speed per step at e = 0.2). Weighting
  // the dashpot by the part of the step in contact (tau = delta / |v_n|) was tried: typical
  // phases 0.2 % worse, that one 3.8 %: dropped.
  for (auto [e, bound] : {std::pair{0.9, 0.005}, std::pair{0.5, 0.005}, std::pair{0.2, 0.07}}) {
    double worst = 0.0, typical = 0.0;
    std::vector<double> errs;
    for (int k = 0; k < 16; ++k) {
      const double r = 0.005, mStar = 0.5 * mass(r);
      const double muN = muNFromRestitution(e, 5.5e5, mStar), tc = contactTime(5.5e5, muN, mStar), dt = tc / 50;
      SceneSpec s = parseScene(impactScene(r, r, 0.5, dt, fmt::format("kn = 5.5e5\nrestitution = {}\n", e)), "impact");
      s.particles[1].x += 1.0 * dt * k / 16.0;  // relative speed 1 m/s: the start moves by k/16 of a step
      World w(s);
      errs.push_back(std::abs(measure(w, false).restitution / e - 1.0));
      worst = std::max(worst, errs.back());
    }
    std::sort(errs.begin(), errs.end());
    typical = errs[errs.size() / 2];
    INFO(fmt::format("e {}: relative error over 16 phases: median {:.4f}, worst {:.4f}", e, typical, worst));
    CHECK(typical < 0.005);
    CHECK(worst < bound);
  }
}
