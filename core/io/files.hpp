#pragma once
/// Whole files: read at once (scenes, meshes), and written under a temporary name and renamed
/// into place, so an interrupted write never leaves a half-written file under the real name.
#include <string>
#include <string_view>

namespace dem {

/// Writes `text` to path + ".tmp" and renames it to `path`; throws dem::Error naming the file
/// and the system's reason.
void writeFileAtomically(const std::string& path, const std::string& text);

/// The bytes of the file at `path`; throws dem::Error naming it and `what` it was to be ("scene
/// file", "mesh file") when it cannot be opened or read, or is a folder or a device (/dev/zero
/// would read without end). A pipe is read to its end.
std::string readFile(const std::string& path, std::string_view what);

}  // namespace dem
