#include "tests/test_utilities/malloc_counter.h"

#include <cstddef>
#include <cstdlib>
#include <new>

// Under AddressSanitizer (BRAKE_HIL_SANITIZE) the allocation functions must stay ASan's: count
// through its allocation hook instead of replacing them.
#if defined(__SANITIZE_ADDRESS__)
#define BRAKE_HIL_MALLOC_COUNTER_HOOK 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BRAKE_HIL_MALLOC_COUNTER_HOOK 1
#endif
#endif

#if !defined(BRAKE_HIL_MALLOC_COUNTER_HOOK)
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* p);
}
#endif

namespace {
thread_local bool g_armed = false;
thread_local std::int64_t g_count = 0;
inline void Note() {
  if (g_armed) ++g_count;
}
}  // namespace

#if defined(BRAKE_HIL_MALLOC_COUNTER_HOOK)
// Declared here: gcc does not ship <sanitizer/allocator_interface.h>; both runtimes define it.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
// Every malloc, calloc, realloc, aligned allocation and operator new ends in ASan's allocator,
// which calls this on the allocating thread.
void OnMalloc(const volatile void*, size_t) { Note(); }
void OnFree(const volatile void*) {}
const int g_hooks = __sanitizer_install_malloc_and_free_hooks(OnMalloc, OnFree);
}  // namespace
#else
extern "C" {
void* malloc(size_t size) {
  Note();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  Note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  Note();
  return __libc_realloc(p, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  Note();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  Note();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}

void* operator new(size_t size) {
  Note();
  void* p = __libc_malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t) noexcept { __libc_free(p); }
#endif

namespace brake_hil::test {
MallocCounter::MallocCounter() {
#if defined(BRAKE_HIL_MALLOC_COUNTER_HOOK)
  (void)g_hooks;
#endif
  g_count = 0;
  g_armed = true;
}
MallocCounter::~MallocCounter() { g_armed = false; }
std::int64_t MallocCounter::count() const { return g_count; }
}  // namespace brake_hil::test
