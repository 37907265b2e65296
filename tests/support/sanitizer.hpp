#pragma once
// True in an AddressSanitizer build (GCC: __SANITIZE_ADDRESS__, Clang: __has_feature), where
// everything runs ~8x slower: heavy tests shorten themselves with it.

namespace fssim::test {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

}  // namespace fssim::test
