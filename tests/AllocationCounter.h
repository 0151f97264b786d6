// Counts heap allocations made while an AllocationScope is alive, so that a unit test can check
// the CONVENTIONS.md claim that nothing allocates in the control cycle after construction.
//
// How: this header defines malloc, calloc, realloc, aligned_alloc and posix_memalign. An
// executable's own definitions take the place of glibc's for every library it loads, so each
// heap allocation passes through them: Eigen's (std::malloc / std::realloc, with or without its
// alignment padding) and operator new's (libstdc++ implements every operator new, aligned or
// not, with these functions). operator new is therefore not replaced. Each function counts the
// call while a scope is active, then forwards to glibc's own __libc_* entry point. Frees are not
// counted: a scope answers "did anything allocate", not "does anything leak".
//
// Rules of use:
//  - Include this header in exactly ONE translation unit per executable (the test file; each
//    tests/unit/test_<concept>.cpp is its own executable). It defines the allocation functions, so
//    a second inclusion in the same executable fails at link time with "multiple definition".
//  - glibc only: the forwarding targets __libc_malloc & co. are glibc's. Elsewhere nothing is
//    interposed, AllocationScope::supported() is false and count() returns -1; a test starts with
//      if (!stairlab::testing::AllocationScope::supported()) GTEST_SKIP() << "needs glibc";
//  - Under AddressSanitizer (fuzz/sanitize.sh) ASan owns malloc and operator new: nothing is
//    interposed (the functions below would hand ASan's free() glibc's blocks); the count comes
//    from ASan's allocation hook (__sanitizer_install_malloc_and_free_hooks) instead, which sees
//    the same calls: malloc, calloc, realloc, aligned_alloc, posix_memalign and operator new.
//  - Allocations from every thread are counted while any scope is active (relaxed atomics: the
//    count is exact once the threads that allocated have been joined). Scopes may nest.
//  - Not seen: valloc, pvalloc, memalign, reallocarray and direct mmap (unused by Eigen and
//    libstdc++).
//  - To find the line that allocates, break where a counted allocation is recorded:
//      gdb --args ./test_x --gtest_filter=Suite.Test
//      (gdb) break stairlab::testing::detail::recordAllocation
//      (gdb) run
//      (gdb) bt
//
// Usage:
//   stairlab::testing::AllocationScope scope;
//   controller.update(input);
//   EXPECT_EQ(scope.count(), 0);
#pragma once

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
#define STAIRLAB_ALLOCATION_COUNTER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define STAIRLAB_ALLOCATION_COUNTER_ASAN 1
#endif
#endif

#ifdef STAIRLAB_ALLOCATION_COUNTER_ASAN
#include <sanitizer/allocator_interface.h>
#endif

namespace stairlab::testing {

namespace detail {

inline std::atomic<int> g_active_scopes{0};
inline std::atomic<long> g_allocations{0};

// Out of line, so that it is a breakpoint target that fires only for counted allocations.
[[gnu::noinline]] inline void recordAllocation() noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}

inline void noteAllocation() noexcept {
  if (g_active_scopes.load(std::memory_order_relaxed) > 0) recordAllocation();
}

#ifdef STAIRLAB_ALLOCATION_COUNTER_ASAN
inline void asanMallocHook(const volatile void*, std::size_t) { noteAllocation(); }
inline void asanFreeHook(const volatile void*) {}
// Installed before main (this header is included once per executable); nonzero when ASan took it.
inline const int g_asan_hooks_installed = __sanitizer_install_malloc_and_free_hooks(asanMallocHook, asanFreeHook);
#endif

}  // namespace detail

// Counts the heap allocations made between its construction and count().
class AllocationScope {
 public:
  // True where allocations can be counted (glibc); otherwise count() is -1.
  static bool supported() noexcept {
#ifdef STAIRLAB_ALLOCATION_COUNTER_ASAN
    return detail::g_asan_hooks_installed != 0;
#elif defined(__GLIBC__)
    return true;
#else
    return false;
#endif
  }

  AllocationScope() noexcept : start_(detail::g_allocations.load(std::memory_order_relaxed)) {
    detail::g_active_scopes.fetch_add(1, std::memory_order_relaxed);
  }
  ~AllocationScope() { detail::g_active_scopes.fetch_sub(1, std::memory_order_relaxed); }
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;

  // Allocations (malloc, calloc, realloc to a non-zero size, aligned_alloc, posix_memalign, hence
  // also operator new and Eigen) since this scope was constructed; -1 if !supported().
  long count() const noexcept {
    if (!supported()) return -1;
    return detail::g_allocations.load(std::memory_order_relaxed) - start_;
  }

 private:
  long start_;
};

}  // namespace stairlab::testing

#if defined(__GLIBC__) && !defined(STAIRLAB_ALLOCATION_COUNTER_ASAN)

extern "C" {

void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) noexcept {
  stairlab::testing::detail::noteAllocation();
  return __libc_malloc(size);
}

void* calloc(std::size_t count, std::size_t size) noexcept {
  stairlab::testing::detail::noteAllocation();
  return __libc_calloc(count, size);
}

// realloc(p, 0) frees p, which is not an allocation.
void* realloc(void* ptr, std::size_t size) noexcept {
  if (size != 0 || ptr == nullptr) stairlab::testing::detail::noteAllocation();
  return __libc_realloc(ptr, size);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  stairlab::testing::detail::noteAllocation();
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** ptr, std::size_t alignment, std::size_t size) noexcept {
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  stairlab::testing::detail::noteAllocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *ptr = p;
  return 0;
}

}  // extern "C"

#endif  // __GLIBC__ && !STAIRLAB_ALLOCATION_COUNTER_ASAN
