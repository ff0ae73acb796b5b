// The enumeration does not allocate per candidate: with a reused output buffer, a second
// call allocates nothing at all (counted by replacing the global operator new).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "capture/enumerate.h"

// AddressSanitizer replaces the allocator: there the count is not ours to take.
#if defined(__SANITIZE_ADDRESS__)
#define FOOTHOLDS_COUNT_ALLOCATIONS 0
#else
#define FOOTHOLDS_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<long> g_allocations{0};
}

#if FOOTHOLDS_COUNT_ALLOCATIONS

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#endif

namespace footholds::capture {
namespace {

TEST(NoAllocation, ReusedBufferMeansZeroAllocations) {
  if (!FOOTHOLDS_COUNT_ALLOCATIONS) GTEST_SKIP() << "AddressSanitizer owns the allocator here";
  const State s{0.0, 0.95, 1.2, 0.1};
  Terrain t{{{-1.0, 0.0}, {0.2, 0.0}, {0.2, 0.15}, {0.45, 0.15}, {0.6, 0.05}},
            {{0.65, 0.0}, {1.5, 0.02}}};
  const TerrainIndex terrain(t);
  for (Method method : {Method::kExact, Method::kShooting}) {
    CaptureOptions opt;
    opt.method = method;
    opt.limits.com_height = Range{0.5, 1.2};
    opt.limits.leg_length = Range{0.2, 1.4};
    opt.limits.leg_force_g = Range{0.0, 1.02};  // tight: takes the exact-extremes path too
    opt.limits.friction = 0.6;
    opt.limits.max_slope = 30.0;
    opt.limits.edge_margin = 0.02;
    opt.limits.clearance = 0.9;  // tight: takes the segment-by-segment path too
    std::vector<Candidate> out;
    enumerateCandidates(terrain, s, opt, out);
    ASSERT_GT(out.size(), 5u);
    const std::size_t n = out.size();
    const long before = g_allocations.load();
    enumerateCandidates(terrain, s, opt, out);
    const long after = g_allocations.load();
    EXPECT_EQ(after - before, 0) << methodName(method);
    EXPECT_EQ(out.size(), n);
  }
}

}  // namespace
}  // namespace footholds::capture
