#pragma once
// Heap allocation counter for tests (allocation_counter.cpp replaces operator new).

#include <atomic>

namespace drivecal::test {
extern std::atomic<bool> g_count_allocations;  // count while true
extern std::atomic<long> g_allocations;        // allocations counted
}  // namespace drivecal::test
