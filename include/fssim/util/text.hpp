#pragma once
/// @file text.hpp
/// @brief Text checks and number formatting shared by the loaders and the console output.

#include <string>
#include <string_view>

namespace fssim {

/// True when `s` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, at most
/// U+10FFFF). JSON outputs can hold only such text.
bool isValidUtf8(std::string_view s);
/// Offset of the first byte of `s` that does not start a well-formed UTF-8 character (as
/// isValidUtf8 reads it), std::string_view::npos when `s` is valid.
std::size_t invalidUtf8At(std::string_view s);
/// "" when `line` (one line of a text file) is UTF-8, else what a message says about it ("byte
/// 0xFF at column 17 is not UTF-8 text"), without echoing the bad bytes.
std::string utf8Problem(std::string_view line);

/// True when `s` holds an ASCII control byte (0x00-0x1F or 0x7F).
bool hasControlBytes(std::string_view s);

/// `x` for a console line without float noise: at most `digits` significant digits, trailing
/// zeros dropped (19.900000000000002 -> "19.9", 0.001 -> "0.001", 1e-09 -> "1e-09").
std::string shortNumber(double x, int digits = 6);

}  // namespace fssim
