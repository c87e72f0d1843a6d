#pragma once
// Contiguous shares of a row of items (the slabs of the colored sweep, the chunks of the seam of two
// steps) over host threads, cut so that the shares' costs are about equal. The costs are the
// caller's estimates, from what it measured in the last steps; a share moves only where that lowers
// the largest share's cost by more than a margin, because every move also moves its items' cache
// lines from one core to the other (about 200 ns a line on the development VM,
// docs/performance.md), and measurement noise would otherwise move the bounds back and forth.
// Host code.
#include <algorithm>
#include <vector>

namespace kdem {

struct ContiguousShares {
  std::vector<int> bounds;  // thread t holds items [bounds[t], bounds[t + 1])

  int threads() const { return bounds.empty() ? 0 : static_cast<int>(bounds.size()) - 1; }
  int items() const { return bounds.empty() ? 0 : bounds.back(); }
  int begin(int t) const { return bounds[t]; }
  int end(int t) const { return bounds[t + 1]; }

  // The bounds that cut the prefix sums of cost[0, items) into `threads` parts nearest equal: bound t
  // is the item boundary whose prefix sum lies nearest t/threads of the total (ties: the lower).
  static std::vector<int> balanced(const double* cost, int items, int threads) {
    std::vector<double> prefix(items + 1, 0.0);
    for (int i = 0; i < items; ++i) prefix[i + 1] = prefix[i] + cost[i];
    std::vector<int> b(threads + 1, items);
    b[0] = 0;
    // i only grows (the targets do, and so the bounds never decrease).
    size_t i = 0;
    const size_t n = static_cast<size_t>(items);
    for (int t = 1; t < threads; ++t) {
      const double target = prefix[n] * t / threads;
      while (i < n && prefix[i + 1] < target) ++i;  // prefix[i] < target <= prefix[i + 1], or i = n
      if (i < n && prefix[i + 1] - target < target - prefix[i]) ++i;
      b[t] = static_cast<int>(i);
    }
    return b;
  }

  // The largest share's cost under bounds b.
  static double largest(const std::vector<int>& b, const double* cost) {
    double most = 0.0;
    for (size_t t = 0; t + 1 < b.size(); ++t) {
      double sum = 0.0;
      for (int i = b[t]; i < b[t + 1]; ++i) sum += cost[i];
      most = std::max(most, sum);
    }
    return most;
  }

  // Cut afresh, with no margin: the first cut, or the row or the thread count changed.
  void cut(const double* cost, int items, int threads) { bounds = balanced(cost, items, threads); }

  // Moves to the balanced bounds where they lower the largest share's cost by more than `margin` of
  // the mean share's; returns whether the bounds moved. The row and the thread count must be those
  // of the last cut.
  bool rebalance(const double* cost, double margin) {
    const int n = items(), threads_ = threads();
    std::vector<int> b = balanced(cost, n, threads_);
    if (b == bounds) return false;
    double total = 0.0;
    for (int i = 0; i < n; ++i) total += cost[i];
    if (!(largest(bounds, cost) - largest(b, cost) > margin * total / threads_)) return false;
    bounds = std::move(b);
    return true;
  }
};

}  // namespace kdem
