#pragma once
/// @file error.hpp
/// @brief fssim's one error type: what went wrong (a kind), where (file, line, key) and why
/// (the message). Code that must tell errors apart reads the kind and the fields, never the
/// message text.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace fssim {

/// A key as messages show it: whole up to kShownKeyMax bytes, else its first kShownKeyHead bytes
/// (cut on a UTF-8 character boundary) and "... (N bytes)". Error::key() keeps it whole.
inline constexpr std::size_t kShownKeyMax = 80;
inline constexpr std::size_t kShownKeyHead = 60;
std::string shownKey(const std::string& key);

/// What kind of failure an Error reports.
enum class ErrorKind {
  Input,         ///< bad user input: a value, a flag, a file's content (CLI exit code 2)
  UnknownKey,    ///< bad user input: a key the reader does not know (exit code 2)
  Io,            ///< bad user input: a file that cannot be opened or read (exit code 2)
  Diverged,      ///< a run's state stopped being finite, or MuJoCo warned (the run ends)
  Undetermined,  ///< a calibration's data cannot determine its parameters
};

/// "input", "unknown key", "io", "diverged", "undetermined".
const char* toString(ErrorKind k);

/// An error with its kind and location. what() reads "FILE:LINE: key 'KEY': MESSAGE" (KEY as
/// shownKey() gives it; ":LINE"
/// when the line is known, "key ..." when a key is named); the message alone when no file is
/// named (kinds other than the input ones).
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string file, int line, std::string key, const std::string& message);

  ErrorKind kind() const { return kind_; }
  /// True for the kinds that are bad user input (Input, UnknownKey, Io).
  bool isInput() const;
  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 when unknown
  const std::string& key() const { return key_; }
  /// The message without the file, line and key.
  const std::string& message() const { return message_; }

 protected:
  /// `what` given as it stands (InputError's "FILE:LINE: ..." even without a file).
  Error(ErrorKind kind, std::string file, int line, std::string key, const std::string& message,
        const std::string& what);

 private:
  ErrorKind kind_;
  std::string file_;
  int line_;
  std::string key_;
  std::string message_;
};

/// Bad user input (ErrorKind Input, UnknownKey or Io): what() always reads
/// "FILE:LINE: key 'KEY': MESSAGE". CLI exit code 2; nothing is written.
class InputError : public Error {
 public:
  InputError(std::string file, int line, std::string key, const std::string& message,
             ErrorKind kind = ErrorKind::Input);
};

}  // namespace fssim
