#pragma once
// Counts every heap allocation of the test executable that includes this header (include it in
// exactly one file per executable). malloc itself is interposed (glibc allows it), so C++'s
// operator new and the C allocations of Box2D's b2Alloc are all counted.
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}

namespace rapidadapt::test {
inline long heap_allocations = 0;
}

extern "C" {
void* malloc(std::size_t n) {
  ++rapidadapt::test::heap_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  ++rapidadapt::test::heap_allocations;
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  ++rapidadapt::test::heap_allocations;
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
