#pragma once
/// JSON text for the files and summaries dem writes (no JSON library: flat objects only).
#include <cmath>
#include <string>

#include <fmt/format.h>

namespace dem {

/// `s` as a JSON string: quoted, with quotes, backslashes and control characters escaped.
inline std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      out += '\\', out += c;
    else if (static_cast<unsigned char>(c) < 0x20)
      out += fmt::format("\\u{:04x}", static_cast<int>(c));
    else
      out += c;
  }
  return out + "\"";
}

/// A number for JSON (6 significant digits, or `digits`), or null where it is not finite (JSON
/// has no NaN or infinity; an unset limit is infinite).
inline std::string jsonNumber(double v, int digits = 6) {
  return std::isfinite(v) ? fmt::format("{:.{}g}", v, digits) : "null";
}

}  // namespace dem
