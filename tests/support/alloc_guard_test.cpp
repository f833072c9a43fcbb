// The allocation guard must catch each way of reaching the heap; otherwise a
// "zero allocations" assertion elsewhere would prove nothing.
#include <CppUTest/TestHarness.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "alloc_guard.hpp"

namespace {
// Keeps the optimiser from removing an allocation whose result is unused.
void* volatile sink = nullptr;
}  // namespace

TEST_GROUP(AllocGuard){};

TEST(AllocGuard, NoAllocationCountsZero) {
  aarvis::test::AllocGuard guard;
  int a[16] = {};
  for (int i = 0; i < 16; ++i) a[i] = i * i;
  sink = &a[3];
  LONGS_EQUAL(0, guard.allocations());
}

TEST(AllocGuard, CatchesMalloc) {
  aarvis::test::AllocGuard guard;
  void* p = std::malloc(100);
  sink = p;
  std::free(p);
  LONGS_EQUAL(1, guard.allocations());
  LONGS_EQUAL(1, guard.frees());
  LONGS_EQUAL(100, guard.bytes());
}

TEST(AllocGuard, CatchesCallocReallocAligned) {
  aarvis::test::AllocGuard guard;
  void* p = std::calloc(4, 8);
  p = std::realloc(p, 64);
  void* q = std::aligned_alloc(64, 128);
  sink = q;
  std::free(p);
  std::free(q);
  LONGS_EQUAL(3, guard.allocations());
}

TEST(AllocGuard, CatchesOperatorNewOnce) {
  aarvis::test::AllocGuard guard;
  auto* p = new int(7);
  sink = p;
  delete p;
  auto* arr = new double[32];
  sink = arr;
  delete[] arr;
  LONGS_EQUAL(2, guard.allocations());
}

TEST(AllocGuard, CatchesStandardContainerGrowth) {
  aarvis::test::AllocGuard guard;
  std::vector<int> v;
  for (int i = 0; i < 100; ++i) v.push_back(i);
  std::string s(200, 'x');  // beyond the small-string buffer
  sink = s.data();
  CHECK(guard.allocations() >= 2);
}

TEST(AllocGuard, CountsOnlyTheCallingThread) {
  aarvis::test::AllocGuard guard;
  std::size_t other = 0;
  std::thread t([&other] {
    aarvis::test::AllocGuard inner;
    auto p = std::make_unique<int[]>(64);
    sink = p.get();
    other = inner.allocations();
  });
  const std::size_t before_join = guard.allocations();  // thread creation allocates here
  t.join();
  LONGS_EQUAL(1, other);
  // The other thread's allocation does not show up in this thread's count.
  LONGS_EQUAL(before_join, guard.allocations());
}
