#pragma once
// Allocation guard: counts heap allocations made by the calling thread, so a
// test can assert that a block of flight code allocated nothing.
//
// How it counts (alloc_guard.cpp):
//  - the malloc family (malloc, calloc, realloc, aligned_alloc, memalign,
//    posix_memalign, valloc, pvalloc) is interposed by defining it in the test
//    executable and forwarding to the next definition (libc, or the sanitizer
//    runtime), so calls from shared libraries are caught too;
//  - operator new / new[] (all variants) are wrapped at link time
//    (-Wl,--wrap), so a direct `new` is caught even where an allocator other
//    than malloc backs it. A `new` that reaches malloc counts once, not twice.
// Counts are per thread (thread_local), so another thread's work never leaks
// into a test's figure.
#include <cstddef>

namespace aarvis::test {

struct AllocCounts {
  std::size_t allocations = 0;  // successful or attempted heap requests
  std::size_t frees = 0;        // free/delete of non-null pointers
  std::size_t bytes = 0;        // bytes requested
};

// Counts of the calling thread since it started.
AllocCounts thread_alloc_counts() noexcept;

// RAII scope: counts the allocations the calling thread makes while it lives.
class AllocGuard {
 public:
  AllocGuard() noexcept;
  std::size_t allocations() const noexcept;
  std::size_t bytes() const noexcept;
  std::size_t frees() const noexcept;

 private:
  AllocCounts start_;
};

}  // namespace aarvis::test
