#pragma once
// Counts heap allocations process-wide, for the no-allocation tests of the hot paths (the
// library's own translation units are compiled without EIGEN_RUNTIME_NO_MALLOC, so Eigen's
// guard alone cannot see them). glibc lets a program define malloc; operator new goes through it.
//
// Include this header in exactly ONE translation unit of a test executable (it defines malloc).

#include <atomic>
#include <cstdlib>

extern "C" void* __libc_malloc(std::size_t);

namespace fssim::test::detail {
inline std::atomic<long> g_mallocs{0};
inline std::atomic<bool> g_counting{false};
}  // namespace fssim::test::detail

extern "C" void* malloc(std::size_t n) {
  if (fssim::test::detail::g_counting.load(std::memory_order_relaxed))
    fssim::test::detail::g_mallocs.fetch_add(1);
  return __libc_malloc(n);
}

namespace fssim::test {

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
