#include "core/scenes/fidelity.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "core/contact/families.hpp"
#include "core/error.hpp"

namespace dem {

namespace {

double number(std::string_view name, std::string_view value) {
  double v = 0.0;
  const char* end = value.data() + value.size();
  auto [ptr, ec] = std::from_chars(value.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v))
    throw Error(fmt::format("{} = '{}': not a finite number", name, value));
  return v;
}

double positive(std::string_view name, std::string_view value) {
  const double v = number(name, value);
  if (!(v > 0.0)) throw Error(fmt::format("{} = {}: must be > 0", name, value));
  return v;
}

}  // namespace

const std::vector<KnobInfo>& accuracyKnobs() {
  static const std::vector<KnobInfo> kKnobs = {
      {"dt", "time step, s (fixed; replaces the scene's dt or dt_safety)"},
      {"dt_safety", "time step as a fraction of the shortest contact time (derived dt)"},
      {"softening", "every stiffness divided by this at the same restitution (>= 1)"},
      {"law",
       "contact law: linear or hertz_mindlin (a linear scene gets the Hertz modulus of the "
       "same contact time at simulation.impact_speed)"},
      {"skin", "Verlet skin in grain radii (the list's reach beyond contact)"},
      {"clip", "normal force at the end of a damped contact: none, cap or force"},
      {"precision", "kernel arithmetic: fp32 (SIMD) or fp64 (the scalar kernel in double)"},
      {"friction_history", "tangential slip per contact: full (Eq. 4's spring) or none (a capped viscous stick)"},
      {"fidelity", "a preset: reference, paper, fast or interactive"},
  };
  return kKnobs;
}

void applyKnob(SceneSpec& s, std::string_view name, std::string_view value) {
  SimulationSpec& sim = s.simulation;
  if (name == "dt") {
    sim.dt = positive(name, value);
  } else if (name == "dt_safety") {
    sim.dtSafety = positive(name, value);
    sim.dt = 0.0;
  } else if (name == "softening") {
    const double v = number(name, value);
    if (!(v >= 1.0)) throw Error(fmt::format("softening = {}: must be >= 1 (1: the scene's stiffness)", value));
    sim.softening = v;
  } else if (name == "law") {
    const ContactModel m = parseContactModel(value, name);
    if (m == ContactModel::HertzMindlin && !(s.grain.youngModulus > 0.0)) {
      // A linear scene: the modulus whose Hertz contact lasts as long as the linear one at
      // the impact speed, for the smallest grain (walls rigid).
      if (!std::isfinite(smallestRadius(s))) throw Error("law: the scene places no grains");
      s.grain.youngModulus = hertzYoungForLinear(s.grain.kn, familyReference(s), s.grain.poissonRatio);
    }
    s.grain.model = m;
    s.wallDefaults.model = m;
    for (Wall& w : s.walls) w.material.hertzMindlin = m == ContactModel::HertzMindlin;
  } else if (name == "skin") {
    const double r = largestRadius(s);
    if (!(r > 0.0)) throw Error("skin: the scene places no grains to measure the skin by");
    sim.skin = positive(name, value) * r;
  } else if (name == "clip") {
    sim.clip = parseClip(value, name);

  } else if (name == "precision") {
    sim.fp64 = parsePrecision(value, name);
  } else if (name == "friction_history") {
    sim.frictionHistory = parseFrictionHistory(value, name);
  } else if (name == "fidelity") {
    applyFidelity(s, parseFidelity(value, name));
  } else {
    std::string known;
    for (const KnobInfo& k : accuracyKnobs()) known += (known.empty() ? "" : ", ") + k.name;
    throw Error(fmt::format("unknown knob '{}' (knobs: {})", name, known));
  }
}

const char* fidelityName(Fidelity f) {
  switch (f) {
    case Fidelity::Reference:
      return "reference";
    case Fidelity::Paper:
      return "paper";
    case Fidelity::Fast:
      return "fast";
    case Fidelity::Interactive:
      return "interactive";
    case Fidelity::AsWritten:
      break;
  }
  return "as_written";
}

Fidelity parseFidelity(std::string_view n, std::string_view field) {
  for (Fidelity f : {Fidelity::Reference, Fidelity::Paper, Fidelity::Fast, Fidelity::Interactive})
    if (n == fidelityName(f)) return f;
  throw Error(fmt::format("{} must be reference, paper, fast or interactive, got '{}'", field, n));
}

void applyFidelity(SceneSpec& s, Fidelity f) {
  SimulationSpec& sim = s.simulation;
  const double r = largestRadius(s);
  switch (f) {
    case Fidelity::Reference:
      // dt_safety 0.04 with the scene's dt as a ceiling (World::setup takes the smaller).
      sim.dtSafety = 0.04;
      sim.dtCeiling = sim.dt;
      sim.dt = 0.0;
      sim.softening = 1.0;
      sim.clip = NormalClip::None;
      break;
    case Fidelity::Fast:
      sim.softening = 100.0;
      if (r > 0.0) sim.skin = 0.8 * r;
      break;
    case Fidelity::Interactive:
      // The scene's steps per contact: at 0.2 of the contact time the dryer ran in 1.4 s
      // instead of 1.9 s, but past the packed-bed guideline of 0.17 sqrt(m/k) (a warning). A
      // skin of one radius: 1.6 radii halved the list builds but made the force pass slower by
      // more (the dryer 3.1 s vs 2.6 s before the rebuild was made cheaper).
      sim.softening = 1000.0;
      if (r > 0.0) sim.skin = 1.0 * r;
      break;
    case Fidelity::Paper:
    case Fidelity::AsWritten:
      break;
  }
  sim.fidelity = f;
}

const char* contactModelName(ContactModel m) { return m == ContactModel::HertzMindlin ? "hertz_mindlin" : "linear"; }

ContactModel parseContactModel(std::string_view n, std::string_view field) {
  if (n == "linear") return ContactModel::Linear;
  if (n == "hertz_mindlin") return ContactModel::HertzMindlin;
  throw Error(fmt::format("{} must be linear or hertz_mindlin, got '{}'", field, n));
}

const char* clipName(NormalClip c) { return c == NormalClip::Cap ? "cap" : c == NormalClip::Force ? "force" : "none"; }

NormalClip parseClip(std::string_view n, std::string_view field) {
  for (NormalClip c : {NormalClip::None, NormalClip::Cap, NormalClip::Force})
    if (n == clipName(c)) return c;
  throw Error(fmt::format("{} must be none, cap or force, got '{}'", field, n));
}

bool parseFrictionHistory(std::string_view n, std::string_view field) {
  if (n == "full") return true;
  if (n == "none") return false;
  throw Error(fmt::format("{} must be full or none, got '{}'", field, n));
}

bool parsePrecision(std::string_view n, std::string_view field) {
  if (n == "fp32") return false;
  if (n == "fp64") return true;
  throw Error(fmt::format("{} must be fp32 or fp64, got '{}'", field, n));
}

}  // namespace dem
