// How long one cache line takes to go from one core to the other and back: two threads pinned to cpus A and B
// (default 0 and 1) hand a counter back and forth through one atomic; prints the mean round trip in ns. On bare
// metal, two cores of one Zen 4 CCX take about 50 ns, two CCDs about 150-200 ns; a VM's two virtual cores may be
// anywhere. A threaded step exchanges its neighbours' data across the thread boundary and meets at barriers, so this
// latency bounds what a second thread can give, while independent processes never pay it (two_cores.sh).
//
//   g++ -O2 -pthread core_latency.cpp -o core_latency && ./core_latency [A B [ROUND_TRIPS]]   (core_latency.sh)
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace {
alignas(64) std::atomic<long> flag{0};

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}
}  // namespace

int main(int argc, char** argv) {
  const int a = argc > 2 ? std::atoi(argv[1]) : 0, b = argc > 2 ? std::atoi(argv[2]) : 1;
  const long n = argc > 3 ? std::atol(argv[3]) : 2000000;
  if (a == b || n <= 0) {
    std::fprintf(stderr, "core_latency: needs two different cpus and a positive count\n");
    return 2;
  }
  bool pinned_b = false;  // written by the other thread before the hand-offs, read after join()
  std::thread other([&] {
    pinned_b = pin(b);
    for (long k = 0; k < n; ++k) {
      while (flag.load(std::memory_order_acquire) != 2 * k + 1) {
      }
      flag.store(2 * k + 2, std::memory_order_release);
    }
  });
  const bool pinned_a = pin(a);
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < n; ++k) {
    flag.store(2 * k + 1, std::memory_order_release);
    while (flag.load(std::memory_order_acquire) != 2 * k + 2) {
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  other.join();
  if (!pinned_a || !pinned_b) {
    std::fprintf(stderr, "core_latency: could not pin to cpus %d and %d\n", a, b);
    return 1;
  }
  std::printf("cpus %d and %d: round trip of one cache line %.1f ns (mean of %ld)\n", a, b,
              std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(n), n);
}
