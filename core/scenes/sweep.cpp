#include "core/scenes/sweep.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include <fmt/format.h>

#include "core/error.hpp"

namespace dem {

namespace {

std::string trimmed(const std::string& s) {
  std::size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

}  // namespace

std::vector<std::string> splitTopLevel(const std::string& list) {
  std::vector<std::string> out;
  std::string item;
  int depth = 0;
  char quote = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const char c = list[k];
    if (quote) {
      // Inside "..." a backslash escapes the next character; '...' is literal (TOML).
      if (quote == '"' && c == '\\' && k + 1 < list.size()) {
        item += c;
        item += list[++k];
        continue;
      }
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    } else if (c == ',' && depth == 0) {
      out.push_back(trimmed(item));
      item.clear();
      continue;
    }
    item += c;
  }
  out.push_back(trimmed(item));
  return out;
}

SweepAxis parseSweepAxis(const std::string& arg) {
  // The key is checked as a --set KEY=VALUE's; an empty list gets its own message.
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos) throw Error(fmt::format("--set {}: expected KEY=V1,V2,...", arg));
  if (eq + 1 == arg.size()) throw Error(fmt::format("--set {}: no values after '='", arg));
  SweepAxis axis;
  axis.key = parseFieldOverride(arg).key;
  axis.column = axis.key;
  axis.values = splitTopLevel(arg.substr(eq + 1));
  for (std::size_t k = 0; k < axis.values.size(); ++k) {
    const std::string& v = axis.values[k];
    if (v.empty()) throw Error(fmt::format("--set {}: value {} of {} is empty", arg, k + 1, axis.values.size()));
    if (v.find_first_of("\t\r\n") != std::string::npos)
      throw Error(fmt::format("--set {}: value {} holds a tab or a line break", arg, k + 1));
    if (std::find(axis.values.begin(), axis.values.begin() + static_cast<std::ptrdiff_t>(k), v) !=
        axis.values.begin() + static_cast<std::ptrdiff_t>(k))
      throw Error(fmt::format("--set {}: the value '{}' is given twice", arg, v));
  }
  return axis;
}

SweepAxis seedAxis(int count) {
  SweepAxis axis{"simulation.seed", "seed", {}};
  for (int k = 0; k < count; ++k) axis.values.push_back(std::to_string(k));
  return axis;
}

SweepPlan::SweepPlan(std::vector<SweepAxis> axes) : axes_(std::move(axes)) {
  for (std::size_t a = 0; a < axes_.size(); ++a) {
    for (std::size_t b = 0; b < a; ++b)
      if (axes_[a].key == axes_[b].key) throw Error(fmt::format("--set {}: the field is swept twice", axes_[a].key));
    const std::size_t n = axes_[a].values.size();
    if (n == 0) throw Error(fmt::format("--set {}: no values", axes_[a].key));
    if (size_ > kMaxPoints / n)
      throw Error(fmt::format("--set {}: the sweep would have more than {} points", axes_[a].key, kMaxPoints));
    size_ *= n;
  }
}

std::vector<std::string> SweepPlan::values(std::size_t index) const {
  std::vector<std::string> out(axes_.size());
  for (std::size_t a = axes_.size(); a-- > 0;) {
    const std::size_t n = axes_[a].values.size();
    out[a] = axes_[a].values[index % n];
    index /= n;
  }
  return out;
}

std::vector<FieldOverride> SweepPlan::overrides(std::size_t index) const {
  std::vector<FieldOverride> out;
  const std::vector<std::string> v = values(index);
  for (std::size_t a = 0; a < axes_.size(); ++a) out.push_back({axes_[a].key, v[a]});
  return out;
}

std::string SweepPlan::label(std::size_t index) const {
  std::string out;
  const std::vector<std::string> v = values(index);
  for (std::size_t a = 0; a < axes_.size(); ++a) out += fmt::format("{}{}={}", a ? " " : "", axes_[a].column, v[a]);
  return out;
}

std::vector<std::string> SweepPlan::columns() const {
  std::vector<std::string> out;
  for (const SweepAxis& a : axes_) out.push_back(a.column);
  out.emplace_back("status");
  for (const char* m : kSweepMeasures) out.emplace_back(m);
  out.emplace_back("wall_s");
  return out;
}

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csvRow(const std::vector<std::string>& cells) {
  std::string out;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (k) out += ',';
    out += csvCell(cells[k]);
  }
  return out;
}

std::vector<std::string> csvSplit(const std::string& line) {
  std::string text = line;
  if (!text.empty() && text.back() == '\r') text.pop_back();
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (quoted) {
      if (c == '"' && k + 1 < text.size() && text[k + 1] == '"')
        out.back() += c, ++k;
      else if (c == '"')
        quoted = false;
      else
        out.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

namespace {

// A scanner over one flat JSON object: what flatJsonNumbers needs and no more.
class FlatJson {
 public:
  FlatJson(const std::string& text, const std::string& origin) : s_(text), origin_(origin) {}

  std::map<std::string, std::string> numbers() {
    std::map<std::string, std::string> out;
    expect('{');
    if (peek() == '}') {
      ++k_;
      return out;
    }
    while (true) {
      if (peek() != '"') fail("a key");
      std::string key = string();
      expect(':');
      const char c = peek();
      if (c == '"')
        string();
      else if (c == '{' || c == '[')
        nested();
      else if (std::string v = token(); v == "null")
        out[key] = "";
      else if (v == "true" || v == "false")
        out[key] = std::string(1, v == "true" ? '1' : '0');
      else
        out[key] = number(v);
      if (peek() == ',') {
        ++k_;
        continue;
      }
      expect('}');
      return out;
    }
  }

 private:
  [[noreturn]] void fail(const char* wanted) const {
    throw Error(fmt::format("{}: not a flat JSON object: expected {} at byte {}", origin_, wanted, k_));
  }
  char peek() {
    while (k_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[k_]))) ++k_;
    return k_ < s_.size() ? s_[k_] : '\0';
  }
  void expect(char c) {
    if (peek() != c) fail(c == '{' ? "'{'" : c == '}' ? "'}' or ','" : "':'");
    ++k_;
  }
  // A string's characters; escapes are kept as written (keys we know have none).
  std::string string() {
    std::string out;
    for (++k_; k_ < s_.size() && s_[k_] != '"'; ++k_) {
      if (s_[k_] == '\\' && k_ + 1 < s_.size()) out += s_[k_++];
      out += s_[k_];
    }
    if (k_ >= s_.size()) fail("a closing quote");
    ++k_;
    return out;
  }
  // Skips a nested object or array, strings inside included.
  void nested() {
    int depth = 0;
    do {
      const char c = s_[k_];
      if (c == '"') {
        string();
        continue;
      }
      if (c == '{' || c == '[') ++depth;
      if (c == '}' || c == ']') --depth;
      ++k_;
    } while (depth > 0 && k_ < s_.size());
    if (depth > 0) fail("the end of a nested value");
  }
  std::string token() {
    const std::size_t start = k_;
    while (k_ < s_.size() && s_[k_] != ',' && s_[k_] != '}' && !std::isspace(static_cast<unsigned char>(s_[k_]))) ++k_;
    return s_.substr(start, k_ - start);
  }
  std::string number(const std::string& v) {
    char* end = nullptr;
    if (v.empty()) fail("a value");
    std::strtod(v.c_str(), &end);
    if (end != v.c_str() + v.size()) fail("a number");
    return v;
  }

  const std::string& s_;
  const std::string& origin_;
  std::size_t k_ = 0;
};

}  // namespace

std::map<std::string, std::string> flatJsonNumbers(const std::string& text, const std::string& origin) {
  return FlatJson(text, origin).numbers();
}

}  // namespace dem
