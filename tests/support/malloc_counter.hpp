#pragma once
// Counts heap allocations process-wide, for the no-allocation tests of the hot paths (the
// library's own translation units are compiled without EIGEN_RUNTIME_NO_MALLOC, so Eigen's
// guard alone cannot see them).
// - Normal builds: glibc lets a program define malloc; operator new goes through it.
// - AddressSanitizer builds (scripts/test-sanitize.sh): ASan owns malloc, so the count comes
//   from its allocation hook (__sanitizer_install_malloc_and_free_hooks), which sees every
//   malloc, calloc, realloc and operator new.
//
// Include this header in exactly ONE translation unit of a test executable (it defines malloc,
// or installs the hook).

#include <atomic>
#include <cstdlib>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FSSIM_TEST_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define FSSIM_TEST_ASAN 1
#endif

#ifdef FSSIM_TEST_ASAN
// The sanitizer runtime's hook (compiler-rt's sanitizer/allocator_interface.h, which GCC does
// not install; libasan exports the function): returns non-zero on success.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
#else
extern "C" void* __libc_malloc(std::size_t);
#endif

namespace fssim::test::detail {
inline std::atomic<long> g_mallocs{0};
inline std::atomic<bool> g_counting{false};
inline void countAllocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1);
}
}  // namespace fssim::test::detail

#ifdef FSSIM_TEST_ASAN
namespace fssim::test::detail {
inline void mallocHook(const volatile void*, std::size_t) { countAllocation(); }
inline void freeHook(const volatile void*) {}  // the runtime wants both hooks
inline const int g_hook_installed = __sanitizer_install_malloc_and_free_hooks(mallocHook, freeHook);
}  // namespace fssim::test::detail
#else
extern "C" void* malloc(std::size_t n) {
  fssim::test::detail::countAllocation();
  return __libc_malloc(n);
}
#endif

namespace fssim::test {

/// True when allocations are being counted (always: by malloc or by the sanitizer's hook).
inline bool allocationCounterActive() {
#ifdef FSSIM_TEST_ASAN
  return detail::g_hook_installed != 0;
#else
  return true;
#endif
}
/// Starts counting allocations from zero.
inline void startCountingAllocations() {
  detail::g_mallocs = 0;
  detail::g_counting = true;
}
/// Allocations so far (counting goes on).
inline long allocationsSoFar() { return detail::g_mallocs.load(); }
/// Stops counting; returns the count.
inline long stopCountingAllocations() {
  detail::g_counting = false;
  return detail::g_mallocs.load();
}

}  // namespace fssim::test
