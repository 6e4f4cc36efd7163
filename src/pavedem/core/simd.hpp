// Run-time dispatch for the hot loops written for the vectoriser: GCC builds the function twice, for AVX-512
// (x86-64-v4) and for any x86-64, and picks one when the program starts. Both perform the same IEEE operations in
// the same order on each element (no fused multiply-add: -ffp-contract=off), so results do not depend on which runs.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define PAVEDEM_CLONES __attribute__((target_clones("arch=x86-64-v4", "default")))
#else
#define PAVEDEM_CLONES
#endif

#if defined(__x86_64__) && defined(__GNUC__)
#include <cpuid.h>
#endif

namespace pavedem {

namespace detail {
/// Whether the processor has PREFETCHW (CPUID 0x80000001, ECX bit 8): every AMD64 processor, Intel since Broadwell.
inline bool has_prefetchw() {
#if defined(__x86_64__) && defined(__GNUC__)
  unsigned a = 0, b = 0, c = 0, d = 0;
  return __get_cpuid(0x80000001u, &a, &b, &c, &d) && (c & (1u << 8)) != 0;
#else
  return false;
#endif
}
inline const bool kHasPrefetchw = has_prefetchw();
}  // namespace detail

/// Fetches the cache line holding `p` with the intent to write it: where another core holds a copy, the copy is
/// invalidated now rather than when the store comes. `__builtin_prefetch(p, 1)` does not do this in the portable
/// build: without -mprfchw GCC emits a read prefetch (PREFETCHT0), which leaves a line another core shares as it is.
inline void prefetch_for_write(const void* p) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (detail::kHasPrefetchw) {
    asm volatile("prefetchw %0" : : "m"(*static_cast<const char*>(p)));
    return;
  }
#endif
  __builtin_prefetch(p, 1);
}

/// prefetch_for_write for both lines a 24-byte Vec3 may straddle.
inline void prefetch_vec3_for_write(const void* p) {
  prefetch_for_write(p);
  prefetch_for_write(static_cast<const char*>(p) + 23);
}

}  // namespace pavedem
