// Throughput of the AVX-512 divider: 512-bit double divisions and square roots, each in eight independent chains so
// that their latency is hidden and only the unit's issue rate counts. The Hertz family's kernel
// (src/pavedem/contact/hertz_avx512.cpp) takes 4 square roots and 2 divisions per block of eight contacts, 5 and
// 4 where a lane has epsd rolling resistance: this gives the floor those alone put under a contact
// (docs/benchmarks.md, "Gyratory compaction"). Run by bench/large/divider.sh on an otherwise idle core.
#include <immintrin.h>

#include <chrono>
#include <cstdio>

namespace {

template <bool kSqrt>
__attribute__((target("avx512f"))) double ns_per_op(long n) {
  __m512d a[8];
  for (int k = 0; k < 8; ++k) a[k] = _mm512_set1_pd(1.0 + k * 1e-3);
  const __m512d b = _mm512_set1_pd(1.0000001);
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < 8; ++k) a[k] = kSqrt ? _mm512_sqrt_pd(a[k]) : _mm512_div_pd(a[k], b);
  const auto t1 = std::chrono::steady_clock::now();
  double sum = 0.0;
  for (int k = 0; k < 8; ++k) sum += _mm512_reduce_add_pd(a[k]);
  if (sum != sum) std::puts("");  // keeps the chains alive
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / (8.0 * n);
}

}  // namespace

int main() {
  if (!__builtin_cpu_supports("avx512f")) {
    std::puts("no AVX-512 on this processor");
    return 0;
  }
  double div = 1e30, sqrt = 1e30;
  for (int round = 0; round < 5; ++round) {  // best of five, against the VM's interruptions
    const double d = ns_per_op<false>(20000000), s = ns_per_op<true>(20000000);
    div = d < div ? d : div;
    sqrt = s < sqrt ? s : sqrt;
  }
  std::printf("512-bit double: division %.3f ns, square root %.3f ns per instruction (8 lanes)\n", div, sqrt);
  std::printf("per contact: %.2f ns for 4 square roots and 2 divisions, %.2f ns for 5 and 4 (epsd)\n",
              (4 * sqrt + 2 * div) / 8, (5 * sqrt + 4 * div) / 8);
}
