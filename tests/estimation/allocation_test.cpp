// The per-sample path allocates nothing (issue 5 §1): a malloc guard counts every heap allocation
// made while the estimator runs 100 000 samples of three axes and the spindle.
//
// The guard has two parts: the replaceable global operator new / delete (every C++ allocation of
// the program, also from the shared libstdc++), and the C allocator — Eigen's dynamic matrices
// allocate with std::malloc — intercepted by the linker (`-Wl,--wrap=malloc` etc. in
// CMakeLists.txt: every call from the code linked into this binary, which is where the estimator
// and its inlined Eigen code live, goes to __wrap_malloc). Both parts are shown to count (positive
// controls), so a zero is a measurement.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "drivecal/estimation/force_estimator.hpp"
#include "estimation/estimation_fixture.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_new_calls{0};
std::atomic<long> g_malloc_calls{0};

void* counted_new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_new_calls.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace

extern "C" {
void* __real_malloc(std::size_t n);
void* __real_calloc(std::size_t count, std::size_t n);
void* __real_realloc(void* p, std::size_t n);
int __real_posix_memalign(void** p, std::size_t alignment, std::size_t n);
void* __real_aligned_alloc(std::size_t alignment, std::size_t n);

void* __wrap_malloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_malloc_calls.fetch_add(1);
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t count, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_malloc_calls.fetch_add(1);
  return __real_calloc(count, n);
}
void* __wrap_realloc(void* p, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_malloc_calls.fetch_add(1);
  return __real_realloc(p, n);
}
int __wrap_posix_memalign(void** p, std::size_t alignment, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_malloc_calls.fetch_add(1);
  return __real_posix_memalign(p, alignment, n);
}
void* __wrap_aligned_alloc(std::size_t alignment, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_malloc_calls.fetch_add(1);
  return __real_aligned_alloc(alignment, n);
}
}

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_new(n);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace drivecal::estimation {
namespace {

namespace fx = drivecal::estimation::testing;

struct Counts {
  long new_calls = 0, malloc_calls = 0;
};

template <class F>
Counts count_allocations(F&& f) {
  g_new_calls = 0;
  g_malloc_calls = 0;
  g_counting = true;
  f();
  g_counting = false;
  return {g_new_calls.load(), g_malloc_calls.load()};
}

TEST(AllocationGuard, CountsOperatorNewAndMalloc) {
  volatile int* leak_check = nullptr;
  const Counts a = count_allocations([&] {
    leak_check = new int(3);
    delete leak_check;
  });
  EXPECT_GE(a.new_calls, 1);
  const Counts b = count_allocations([] {
    Eigen::VectorXd v = Eigen::VectorXd::Constant(64, 1.0);  // Eigen allocates with malloc
    EXPECT_EQ(v.sum(), 64.0);
  });
  EXPECT_GE(b.malloc_calls, 1);
}

TEST(ForceEstimatorAllocation, StepAllocatesNothingOverOneHundredThousandSamples) {
  const profile::Profile p = fx::three_axis_profile(10000.0);
  ForceEstimatorOptions o;
  SpindleParameters spindle;
  spindle.torque_constant_Nm_per_A = 0.9;
  spindle.inertia_kgm2 = 0.012;
  spindle.friction = physics::LuGreParameters{};
  o.spindle = spindle;
  ForceEstimator estimator(p, o);
  ASSERT_EQ(estimator.axis(0).compensator().state_count(), 11);
  ScopeSample s;
  double checksum = 0.0;
  const Counts c = count_allocations([&] {
    for (int k = 0; k < 100000; ++k) {
      const double t = k * 1e-4;
      for (int a = 0; a < 3; ++a) {
        s.axes[a].current_A = 0.5 + 0.3 * std::sin(900.0 * t + a);
        s.axes[a].velocity_rad_per_s = 20.0 * std::sin(3.0 * t + a);  // reversals included
        s.axes[a].nominal_acceleration_rad_per_s2.reset();
        if (k % 2 == 0) s.axes[a].nominal_acceleration_rad_per_s2 = 60.0 * std::cos(3.0 * t + a);
      }
      s.spindle = {8.0 + std::sin(200.0 * t), 209.0, std::nullopt};
      const ForceEstimate& e = estimator.step(s);
      checksum += e.tool_tip_force_N.sum() + e.spindle.load_torque_Nm;
    }
  });
  EXPECT_TRUE(std::isfinite(checksum));
  EXPECT_EQ(c.new_calls, 0);
  EXPECT_EQ(c.malloc_calls, 0);
}

}  // namespace
}  // namespace drivecal::estimation
