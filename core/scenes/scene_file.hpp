#pragma once
/// Scene files: TOML, SI units. Every field is validated; an unknown field, a wrong type or
/// a bad value throws dem::Error naming the file, the field and the value.
#include <string>
#include <vector>

#include "core/scenes/scene.hpp"

namespace dem {

/// One `--set KEY=VALUE`: a dotted field name and a TOML value, as given.
///
/// KEY walks the tables: `grain.friction`, `outlet.y` (a missing table is created). In an
/// array of tables, `emitter.radius` sets the field in every [[emitter]], `emitter.1.radius`
/// in the second only (0-based) and `wall.NAME.FIELD` in the [[wall]] whose `name` is NAME.
/// VALUE is TOML (`0.3`, `2`, `"linear"`, `[0, -9.81, 0]`, `true`); a bare word that is not
/// TOML is a string (`hertz_mindlin`).
struct FieldOverride {
  std::string key;
  std::string value;
};

/// Parses scene text; `origin` names it in messages (a path or "<checkpoint>").
SceneSpec parseScene(const std::string& text, const std::string& origin);
/// overrideScene, then parseScene. An error in a field an override set names the override
/// too: "scene.toml: grain.friction: must be >= 0, got -1 (from --set grain.friction=-1)".
SceneSpec parseScene(const std::string& text, const std::string& origin, const std::vector<FieldOverride>& overrides);
/// Reads and parses a scene file, with `overrides` applied first (none: the text as read).
SceneSpec loadScene(const std::string& path, const std::vector<FieldOverride>& overrides = {});
/// Reads a scene file's text; throws dem::Error naming the path when it cannot be opened.
std::string readSceneText(const std::string& path);

/// Splits "KEY=VALUE" at the first '='; throws dem::Error ("--set ARG: expected KEY=VALUE",
/// or a key that is not dotted names of letters, digits, '_' and '-').
FieldOverride parseFieldOverride(const std::string& arg);
/// "KEY=VALUE", as given on the command line.
std::string overrideText(const FieldOverride& o);

/// The scene text with each override applied in turn (a later one wins), serialised back to
/// TOML: tables come out sorted by key and comments are dropped. No overrides: `text` as it
/// is. A key that cannot be set (no [[wall]] of that name, an index past the end, a value in
/// the way of a table) throws dem::Error "--set KEY=VALUE: cause"; the fields themselves are
/// checked by parseScene.
std::string overrideScene(const std::string& text, const std::vector<FieldOverride>& overrides,
                          const std::string& origin);

}  // namespace dem
