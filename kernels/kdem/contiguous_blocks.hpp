#pragma once
// A static schedule for CPU passes whose items differ in cost: items 0 .. n-1 (chunks of particles
// in the wall-and-kick passes, the slabs of one color in the pair sweep) cut into one contiguous
// block per host thread, of about equal estimated cost. Each thread's share of memory stays in one
// piece, and on the same part of the domain from pass to pass (the cell order puts the particles of
// low slabs at low indices). An equal count of items per thread leaves the threads unbalanced, and
// Kokkos's dynamic schedule balances them by letting a thread that is done steal items from the end
// of another's share, away from its own. Which thread runs which item never changes a result here.
//
// On a GPU, or with more host threads than kMaxBlocks, each block is one item.
#include <type_traits>

#include "kdem/types.hpp"

namespace kdem {

struct ContiguousBlocks {
  static constexpr int kMaxBlocks = 256;
  int count = 0;                   // blocks: iterations of the policy
  bool one_item_each = true;       // on a GPU, or with more threads than kMaxBlocks
  int first[kMaxBlocks + 1] = {};  // block b holds items [first[b], first[b + 1])

  KOKKOS_INLINE_FUNCTION int begin(int b) const { return one_item_each ? b : first[b]; }
  KOKKOS_INLINE_FUNCTION int end(int b) const { return one_item_each ? b + 1 : first[b + 1]; }
};

// The threads a block schedule is cut for: the host backend's, or 0 where blocks are one item each.
inline int block_schedule_threads() {
  if (!std::is_same<ExecSpace::memory_space, Kokkos::HostSpace>::value) return 0;
  const int threads = static_cast<int>(ExecSpace().concurrency());
  return threads >= 1 && threads <= ContiguousBlocks::kMaxBlocks ? threads : 0;
}

// cost_before(k): the estimated cost of items [0, k), non-decreasing in k = 0 .. n (called on the
// host only, and only where blocks are cut). Boundary b is put where cost_before is nearest to
// b / threads of the total (the earlier item on a tie), so each block's cost is within one item's
// of the mean.
template <class CostBefore>
ContiguousBlocks cut_into_blocks(int n, const CostBefore& cost_before) {
  ContiguousBlocks blocks;
  const int threads = block_schedule_threads();
  if (threads == 0) {
    blocks.count = n;
    return blocks;
  }
  blocks.one_item_each = false;
  blocks.count = threads;
  blocks.first[0] = 0;
  const double total = static_cast<double>(cost_before(n));
  for (int b = 1; b < threads; ++b) {
    const double target = total * b / threads;
    int lo = blocks.first[b - 1], hi = n;  // the first k with cost_before(k) >= target
    while (lo < hi) {
      const int mid = lo + (hi - lo) / 2;
      if (static_cast<double>(cost_before(mid)) < target)
        lo = mid + 1;
      else
        hi = mid;
    }
    if (lo > blocks.first[b - 1] &&
        target - static_cast<double>(cost_before(lo - 1)) <= static_cast<double>(cost_before(lo)) - target)
      --lo;  // the boundary before item lo - 1 is nearer the target
    blocks.first[b] = lo;
  }
  blocks.first[threads] = n;
  return blocks;
}

}  // namespace kdem
