// Replaces the global operator new so that tests can count heap allocations in a code section
// (the real-time path must not allocate). In its own file so the compiler cannot inline the
// replaced operators into their callers.

#include "allocation_counter.hpp"

#include <cstdlib>
#include <new>

namespace drivecal::test {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace drivecal::test

void* operator new(std::size_t size) {
  if (drivecal::test::g_count_allocations.load()) ++drivecal::test::g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
