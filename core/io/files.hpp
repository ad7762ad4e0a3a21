#pragma once
/// Whole-file output: written under a temporary name and renamed into place, so an interrupted
/// write never leaves a half-written file under the real name.
#include <string>

namespace dem {

/// Writes `text` to path + ".tmp" and renames it to `path`; throws dem::Error naming the file
/// and the system's reason.
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace dem
