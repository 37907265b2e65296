#include "fssim/model/names.hpp"

#include <fmt/format.h>

namespace fssim {

namespace {
bool isFirstChar(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool isNameChar(char c) { return isFirstChar(c) || (c >= '0' && c <= '9') || c == '.' || c == '-'; }
}  // namespace

const std::vector<std::string>& reservedNames() {
  static const std::vector<std::string> names = {"world",  "base",     "table",    "base_x",
                                                 "base_y", "base_yaw", "base_free"};
  return names;
}

std::string nameProblem(std::string_view name) {
  if (name.empty()) return "a name must not be empty";
  if (name.size() > kMaxNameLength)
    return fmt::format("a name has at most {} characters (this one has {})", kMaxNameLength,
                       name.size());
  const char* rule = "names use letters, digits, '_', '.' and '-', and start with a letter or '_'";
  for (const char c : name) {
    if (!isNameChar(c)) {
      const std::string shown = (c >= 0x20 && c < 0x7f)
                                    ? fmt::format("'{}'", c)
                                    : fmt::format("byte 0x{:02x}", static_cast<unsigned char>(c));
      return fmt::format("{} is not allowed in a name ({})", shown, rule);
    }
  }
  if (!isFirstChar(name.front()))
    return fmt::format("a name may not start with '{}' ({})", name.front(), rule);
  return {};
}

std::string xmlEscape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default: {
        const auto u = static_cast<unsigned char>(c);
        out += (u < 0x20 && c != '\t' && c != '\n' && c != '\r') ? '?' : c;
      }
    }
  }
  return out;
}

std::string xmlCommentText(std::string_view s) {
  std::string out = xmlEscape(s);
  // "--" may not appear inside a comment, nor may it end with '-'.
  for (std::size_t i = out.find("--"); i != std::string::npos; i = out.find("--", i))
    out.replace(i, 2, "- -");
  if (!out.empty() && out.back() == '-') out += ' ';
  return out;
}

}  // namespace fssim
