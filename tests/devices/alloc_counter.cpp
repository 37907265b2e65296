// Global operator new/delete that count allocations while asked to (used to check that the
// device layer allocates nothing per step). Kept in its own translation unit.

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocs{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace fssim::test {
void startCountingAllocations() {
  g_allocs = 0;
  g_counting = true;
}
long stopCountingAllocations() {
  g_counting = false;
  return g_allocs.load();
}
}  // namespace fssim::test
