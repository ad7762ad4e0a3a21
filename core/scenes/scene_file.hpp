#pragma once
/// Scene files: TOML, SI units. Every field is validated; an unknown field, a wrong type or
/// a bad value throws dem::Error naming the file, the field and the value.
#include <string>

#include "core/scenes/scene.hpp"

namespace dem {

/// Parses scene text; `origin` names it in messages (a path or "<checkpoint>").
SceneSpec parseScene(const std::string& text, const std::string& origin);
/// Reads and parses a scene file.
SceneSpec loadScene(const std::string& path);

}  // namespace dem
