#include "fssim/util/error.hpp"

#include <fmt/format.h>

namespace fssim {

std::string shownKey(const std::string& key) {
  if (key.size() <= kShownKeyMax) return key;
  std::size_t n = kShownKeyHead;  // cut on a UTF-8 character boundary
  while (n > 0 && (static_cast<unsigned char>(key[n]) & 0xC0) == 0x80) --n;
  return fmt::format("{}... ({} bytes)", key.substr(0, n), key.size());
}

namespace {

std::string located(const std::string& file, int line, const std::string& key,
                    const std::string& message) {
  return fmt::format("{}{}: {}{}", file, line > 0 ? fmt::format(":{}", line) : std::string(),
                     key.empty() ? std::string() : fmt::format("key '{}': ", shownKey(key)), message);
}

}  // namespace

const char* toString(ErrorKind k) {
  switch (k) {
    case ErrorKind::Input: return "input";
    case ErrorKind::UnknownKey: return "unknown key";
    case ErrorKind::Io: return "io";
    case ErrorKind::Diverged: return "diverged";
    case ErrorKind::Undetermined: return "undetermined";
  }
  return "?";
}

Error::Error(ErrorKind kind, std::string file, int line, std::string key,
             const std::string& message)
    : Error(kind, file, line, key, message,
            file.empty() ? message : located(file, line, key, message)) {}

Error::Error(ErrorKind kind, std::string file, int line, std::string key,
             const std::string& message, const std::string& what)
    : std::runtime_error(what),
      kind_(kind),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      message_(message) {}

bool Error::isInput() const {
  return kind_ == ErrorKind::Input || kind_ == ErrorKind::UnknownKey || kind_ == ErrorKind::Io;
}

InputError::InputError(std::string file, int line, std::string key, const std::string& message,
                       ErrorKind kind)
    : Error(kind, file, line, key, message, located(file, line, key, message)) {}

}  // namespace fssim
