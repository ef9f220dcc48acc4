#include "malloc_count.h"

#include <cstddef>

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);

namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
thread_local size_t g_bytes = 0;

// A place for a debugger's breakpoint: "break mallocSeen" shows where a counted allocation comes from.
__attribute__((noinline)) void mallocSeen() { asm volatile(""); }

void count(size_t bytes) {
  if (!g_counting) return;
  ++g_allocations;
  g_bytes += bytes;
  mallocSeen();
}
}  // namespace

extern "C" void* malloc(size_t n) {
  count(n);
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t n, size_t size) {
  count(n * size);
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, size_t n) {
  count(n);
  return __libc_realloc(p, n);
}
// LibTorch and Eigen's aligned allocations.
extern "C" int posix_memalign(void** p, size_t alignment, size_t n) {
  count(n);
  *p = __libc_memalign(alignment, n);
  return *p ? 0 : 12;  // ENOMEM
}
extern "C" void* aligned_alloc(size_t alignment, size_t n) {
  count(n);
  return __libc_memalign(alignment, n);
}

namespace gp::tools {

void startCountingAllocations() {
  g_allocations = 0;
  g_bytes = 0;
  g_counting = true;
}

size_t countedAllocationBytes() { return g_bytes; }

long stopCountingAllocations() {
  g_counting = false;
  return g_allocations;
}

}  // namespace gp::tools
