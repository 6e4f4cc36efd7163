// A counting sort split between threads, in the serial order: each of nt threads counts its entries per item into
// its own row of `counts` (nt rows of m), then thread_slots() (on one thread) turns every count into that thread's
// first slot for the item, items in order and, within an item, threads in order, and writes each item's first slot
// to start[0..m]. Each thread then writes its entries of an item from its slot on: the result is what one thread
// going through all entries in order writes, whatever nt is.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pavedem {

/// Returns the number of entries (= start[m]).
inline std::uint32_t thread_slots(std::uint32_t* counts, std::size_t nt, std::size_t m, std::uint32_t* start) {
  std::uint32_t run = 0;
  for (std::size_t c = 0; c < m; ++c) {
    start[c] = run;
    for (std::size_t u = 0; u < nt; ++u) {
      const std::uint32_t v = counts[u * m + c];
      counts[u * m + c] = run;
      run += v;
    }
  }
  start[m] = run;
  return run;
}

/// One thread's list in an array of per-thread lists, on a cache line of its own. Plain std::vector objects side by
/// side share a line, and every push_back writes the object: threads filling their own lists in place then sent
/// that line from core to core at every entry (the cell search ran at 1.4 x on two far-apart cores, 2.0 x without).
template <class T>
struct alignas(64) ThreadList : std::vector<T> {};

}  // namespace pavedem
