// push() allocates nothing (issue 5 §1). Two counters: the replaced global operator new
// (tests/support allocation_counter) and the C allocator, replaced here for the whole process
// (ELF interposition: also FFTW's own malloc/memalign calls inside libfftw3 reach these), each
// shown to count by a positive control, so that a zero is a measurement.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "allocation_counter.hpp"
#include "drivecal/chatter/chatter_detector.hpp"

namespace {
std::atomic<bool> g_count_c{false};
std::atomic<long> g_c_allocations{0};
void count_c() {
  if (g_count_c.load(std::memory_order_relaxed)) g_c_allocations.fetch_add(1);
}
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t n);
void* __libc_calloc(std::size_t count, std::size_t n);
void* __libc_realloc(void* p, std::size_t n);
void* __libc_memalign(std::size_t alignment, std::size_t n);
void __libc_free(void* p);

void* malloc(std::size_t n) {
  count_c();
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) {
  count_c();
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) {
  count_c();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  count_c();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count_c();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** p, std::size_t alignment, std::size_t n) {
  count_c();
  *p = __libc_memalign(alignment, n);
  return *p ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}

namespace drivecal::chatter {
namespace {

struct Counting {
  Counting() {
    test::g_allocations = 0;
    g_c_allocations = 0;
    test::g_count_allocations = true;
    g_count_c = true;
  }
  ~Counting() {
    test::g_count_allocations = false;
    g_count_c = false;
  }
};

ChatterDetectorOptions three_channels() {
  ChatterDetectorOptions o;
  o.channels = 3;
  o.window_samples = 4096;
  o.hop_samples = 100;
  o.mode_bands = {{600.0, 900.0}};
  return o;
}

TEST(ChatterAllocation, TheCountersCountTheConstructorsAllocations) {
  long cxx = 0, c = 0;
  {
    Counting counting;
    ChatterDetector det(three_channels());
    cxx = test::g_allocations;
    c = g_c_allocations;
  }
  EXPECT_GT(cxx, 0);  // std::vector, std::unique_ptr
  EXPECT_GT(c, cxx);  // operator new's mallocs plus FFTW's fftw_malloc and plan
}

TEST(ChatterAllocation, PushAllocatesNothingOverManyEvaluationsAndEvents) {
  ChatterDetector det(three_channels());
  ChatterSample s;
  s.spindle_speed_rad_per_s = 1000.0 * 2.0 * 3.14159265358979 / 60.0;
  s.flutes = 2;
  long evaluations = 0;
  int events = 0;
  std::uint64_t state = 88172645463325252ull;  // xorshift64: white noise without allocating
  auto noise = [&state] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
  };
  {
    Counting counting;
    for (long i = 0; i < 100000; ++i) {
      s.t_s = i * 1e-4;
      const double growing = i > 40000 && i < 70000 ? 5.0 : 0.0;
      for (int c = 0; c < 3; ++c) {
        s.value[c] = 10.0 * std::cos(2.0 * 3.14159265358979 * 33.333 * s.t_s + c) +
                     growing * std::sin(2.0 * 3.14159265358979 * 760.0 * s.t_s) + 0.1 * noise();
      }
      evaluations += det.push(s);
      events += det.event_started();
    }
    EXPECT_EQ(test::g_allocations.load(), 0);
    EXPECT_EQ(g_c_allocations.load(), 0);
  }
  EXPECT_GT(evaluations, 900);
  EXPECT_EQ(events, 1);  // the path that starts and ends events ran too
  EXPECT_FALSE(det.in_chatter());
}

}  // namespace
}  // namespace drivecal::chatter
