#pragma once
/// @file text.hpp
/// @brief Text checks and number formatting shared by the loaders and the console output.

#include <string>
#include <string_view>

namespace fssim {

/// True when `s` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, at most
/// U+10FFFF). JSON outputs can hold only such text.
bool isValidUtf8(std::string_view s);

/// True when `s` holds an ASCII control byte (0x00-0x1F or 0x7F).
bool hasControlBytes(std::string_view s);

/// `x` for a console line without float noise: at most `digits` significant digits, trailing
/// zeros dropped (19.900000000000002 -> "19.9", 0.001 -> "0.001", 1e-09 -> "1e-09").
std::string shortNumber(double x, int digits = 6);

}  // namespace fssim
