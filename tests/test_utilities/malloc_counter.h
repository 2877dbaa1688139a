#pragma once

#include <cstdint>

namespace brake_hil::test {

/// Counts heap allocations (malloc, calloc, realloc, aligned_alloc, operator new) made by this
/// thread while a MallocCounter is alive. Linking test_utilities replaces the global allocation
/// functions (forwarding to glibc's __libc_* entry points), in the spirit of Drake's
/// LimitMalloc; under AddressSanitizer it counts through ASan's allocation hook instead.
class MallocCounter {
 public:
  MallocCounter();
  ~MallocCounter();
  MallocCounter(const MallocCounter&) = delete;
  MallocCounter& operator=(const MallocCounter&) = delete;
  std::int64_t count() const;
};

}  // namespace brake_hil::test
