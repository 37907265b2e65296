#pragma once
// Base64 decoding for the viewer tests (screenshots from WebDriver, the data format's arrays).

#include <cstring>
#include <string>
#include <vector>

namespace fssim::test {

inline std::string base64Decode(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  unsigned acc = 0;
  int bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) continue;
    acc = (acc << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xff);
    }
  }
  return out;
}

/// The data format's base64 little-endian arrays.
template <class T>
std::vector<T> decodeArray(const std::string& b64) {
  const std::string bytes = base64Decode(b64);
  std::vector<T> v(bytes.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));  // data() may be null
  return v;
}

}  // namespace fssim::test
