// The Hertz family's kernel written with AVX-512 intrinsics (contact/hertz_avx512.cpp), bit-identical to the
// vectoriser's loop of hertz_kernel.cpp, which calls it for all but the last few contacts of a run when the
// processor has AVX-512.
#pragma once

#include <cstddef>
#include <cstdint>

namespace pavedem {
struct PairBatch;
namespace detail {

/// Whether hand_hertz3() may run: the processor has AVX-512 F, VL, DQ and BW, and set_hand_kernels(false) was not
/// called.
bool hand_hertz_available();
/// Switches the hand-written kernels off (false) or back on, for tests and benchmarks that compare them with the
/// vectoriser's loop. Not thread-safe: call it between steps.
void set_hand_kernels(bool on);
/// Evaluates contacts [begin, begin + 8 k) of `b`, the largest multiple of eight that fits in [begin, end), with the
/// Hertz family's row `rows` (law null) or rows + kFamilyRow * law[c]. `roll` as hertz_kernel.cpp's rolling_in():
/// 0 no law has rolling resistance, 1 the constant model only, 2 epsd as well (b.stride >= 6). `skip` (with `law`):
/// some rows are all zeros, laws outside the family whose contacts it leaves as they are. Returns where it stopped:
/// the caller evaluates the rest.
std::size_t hand_hertz(const PairBatch& b, std::size_t begin, std::size_t end, const std::int16_t* law,
                       const double* rows, int roll, bool skip);

}  // namespace detail
}  // namespace pavedem
