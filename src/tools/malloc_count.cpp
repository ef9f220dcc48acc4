#include "malloc_count.h"

#include <cstddef>

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);

namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;

// A place for a debugger's breakpoint: "break mallocSeen" shows where a counted allocation comes from.
__attribute__((noinline)) void mallocSeen() { asm volatile(""); }

void count() {
  if (!g_counting) return;
  ++g_allocations;
  mallocSeen();
}
}  // namespace

extern "C" void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t n, size_t size) {
  count();
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}

namespace gp::tools {

void startCountingAllocations() {
  g_allocations = 0;
  g_counting = true;
}

long stopCountingAllocations() {
  g_counting = false;
  return g_allocations;
}

}  // namespace gp::tools
