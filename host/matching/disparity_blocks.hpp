// A pixel's run of disparities in whole blocks of a compile-time length, for element-wise loops
// whose outputs depend only on their own index (costs, window means, sums).
//
// Why: at 101 disparities a loop of run-time length vectorises into one 64-lane pass, a 32-lane
// epilogue and a scalar tail of 5, and the tail took most of the time (measured in the pre-match
// and the support window at 1280x1024 x 101). With blocks of 32 the vectoriser emits one straight
// block, and the last block overlaps the one before it: it recomputes a few elements and writes
// the same values again, which is why the loops must be element-wise.
#pragma once

#include <algorithm>
#include <type_traits>

namespace msstereo {

constexpr int kDisparityBlock = 32;
using DisparityBlock = std::integral_constant<int, kDisparityBlock>;

/// Calls f(first, count) over [0, n): for n >= kDisparityBlock, blocks [first, first + 32) with
/// count a DisparityBlock (the last one ending at n, overlapping the one before); for a shorter
/// run once with (0, n) as an int.
template <typename F>
inline void inDisparityBlocks(int n, F&& f) {
  if (n < kDisparityBlock) {
    if (n > 0) f(0, n);
    return;
  }
  for (int d = 0;; d += kDisparityBlock) {
    const int first = std::min(d, n - kDisparityBlock);
    f(first, DisparityBlock{});
    if (first + kDisparityBlock == n) return;
  }
}

}  // namespace msstereo
