#pragma once

// Counts heap allocations made by a test executable while counting is on: replaces malloc
// (glibc forwards to __libc_malloc), which catches Eigen's allocations and, through the default
// operator new, std ones. Include in exactly one translation unit of a test executable.
//
// Under AddressSanitizer, which owns malloc, the counter is off (kMallocCounterEnabled is false):
// count_mallocs() then relies on Eigen's own check (EIGEN_RUNTIME_NO_MALLOC, active with
// assertions on in the sanitizer build) and returns 0; the Release build counts every allocation.

#include <atomic>
#include <cstddef>
#include <cstdio>

#if defined(__SANITIZE_ADDRESS__)
#define TANDEM_MALLOC_COUNTER_ENABLED 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TANDEM_MALLOC_COUNTER_ENABLED 0
#endif
#endif
#ifndef TANDEM_MALLOC_COUNTER_ENABLED
#define TANDEM_MALLOC_COUNTER_ENABLED 1
#endif

#if TANDEM_MALLOC_COUNTER_ENABLED
extern "C" void* __libc_malloc(std::size_t size);
#endif

namespace tandem::test {
inline constexpr bool kMallocCounterEnabled = TANDEM_MALLOC_COUNTER_ENABLED != 0;
inline std::atomic<bool> g_count_mallocs{false};
inline std::atomic<long> g_mallocs{0};

/// Counts allocations from construction to destruction; with EIGEN_RUNTIME_NO_MALLOC defined
/// in the including file, Eigen's own check is on for the same span.
class MallocCounter {
 public:
  MallocCounter() {
    g_mallocs.store(0, std::memory_order_relaxed);
    g_count_mallocs.store(true, std::memory_order_relaxed);
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(false);
#endif
  }
  ~MallocCounter() {
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(true);
#endif
    g_count_mallocs.store(false, std::memory_order_relaxed);
  }
  MallocCounter(const MallocCounter&) = delete;
  MallocCounter& operator=(const MallocCounter&) = delete;

  /// Allocations so far in this span.
  long count() const { return g_mallocs.load(std::memory_order_relaxed); }
};

/// Runs `body` with the counter (and Eigen's check) on; returns the number of heap allocations.
template <typename Body>
long count_mallocs(Body&& body) {
  long mallocs = 0;
  {
    MallocCounter counter;
    body();
    mallocs = counter.count();
  }
  if (!kMallocCounterEnabled) {
    std::fprintf(stderr, "malloc counter off under AddressSanitizer: Eigen's check only\n");
  }
  return mallocs;
}
}  // namespace tandem::test

#if TANDEM_MALLOC_COUNTER_ENABLED
extern "C" void* malloc(std::size_t size) noexcept {
  if (tandem::test::g_count_mallocs.load(std::memory_order_relaxed)) {
    tandem::test::g_mallocs.fetch_add(1, std::memory_order_relaxed);
  }
  return __libc_malloc(size);
}
#endif
