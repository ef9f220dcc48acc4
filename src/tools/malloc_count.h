#pragma once
// Counting heap allocations, for tests and benchmarks of real-time paths. Linking malloc_count.cpp interposes
// malloc, calloc, realloc and the aligned allocators (glibc allows it); they forward to glibc's allocator and count the calls made on a
// thread while it counts. That sees operator new, Eigen's and std::string's allocations alike.

#include <cstddef>

namespace gp::tools {

/// Starts counting on this thread (from zero).
void startCountingAllocations();
/// Stops counting and returns the allocations made on this thread since startCountingAllocations().
long stopCountingAllocations();
/// Bytes requested by those allocations (an upper bound on what they held at once).
size_t countedAllocationBytes();

/// Heap allocations made by f() on this thread.
template <typename F>
long allocationsOf(F&& f) {
  startCountingAllocations();
  f();
  return stopCountingAllocations();
}

}  // namespace gp::tools
