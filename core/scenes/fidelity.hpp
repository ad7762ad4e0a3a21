#pragma once
/// The accuracy knobs a scene or `dem accuracy` sets, and the fidelity presets that set several
/// at once. Each knob is a named field of the scene; what it costs in time and buys in accuracy
/// is measured by `dem accuracy` (docs/ACCURACY.md), never assumed.
#include <string>
#include <string_view>
#include <vector>

#include "core/scenes/scene.hpp"

namespace dem {

/// One knob: its name as `dem accuracy --vary NAME=...` and the scene take it, and what it does.
struct KnobInfo {
  std::string name;
  std::string help;
};
/// Every knob, in a fixed order.
const std::vector<KnobInfo>& accuracyKnobs();

/// Sets knob `name` to `value` (text, as on a command line) in s. Throws dem::Error naming the
/// knob and the value when either is unknown or the value out of range.
void applyKnob(SceneSpec& s, std::string_view name, std::string_view value);

/// "reference", "paper", "fast", "interactive" (AsWritten: "as_written").
const char* fidelityName(Fidelity f);
/// The preset named n; throws dem::Error naming `field` and n otherwise.
Fidelity parseFidelity(std::string_view n, std::string_view field);
/// Sets the preset's knobs in s (AsWritten and Paper change nothing):
/// - reference: dt derived at t_c / 25 (or the scene's dt where smaller), the scene's
///   stiffness, no clipping: what `dem accuracy` measures against;
/// - fast: stiffness / 100 (dt at the same steps per contact), a skin of 0.8 radii;
/// - interactive: stiffness / 1000, a skin of one radius: the teaching demos' preset.
void applyFidelity(SceneSpec& s, Fidelity f);

/// "linear" or "hertz_mindlin"; parseContactModel throws naming `field` and the value.
const char* contactModelName(ContactModel m);
ContactModel parseContactModel(std::string_view n, std::string_view field);
/// "none", "cap" or "force"; parseClip throws naming `field` and the value.
const char* clipName(NormalClip c);
NormalClip parseClip(std::string_view n, std::string_view field);

/// "fp32" (false) or "fp64" (true); throws naming `field` and the value.
bool parsePrecision(std::string_view n, std::string_view field);
/// "full" (true: each contact keeps its slip) or "none" (false); else an Error naming `field`.
bool parseFrictionHistory(std::string_view n, std::string_view field);

}  // namespace dem
