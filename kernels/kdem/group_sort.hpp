#pragma once
// Sorting one group of indices in place inside a kernel (one thread per group): the per-cell and
// per-bin groups a counting sort leaves in atomic (arbitrary) order are put in a fixed order, so
// that what follows runs in that order whatever the thread count. The keys within a group must be
// distinct (particle indices, particle ids): then the sorted order is unique, and which algorithm
// produced it cannot change a result. Short groups (a cell's few particles) use insertion sort;
// long ones (a coarse field bin can hold thousands) use heapsort, O(k log k) at worst, where
// insertion sort would be quadratic.
#include "kdem/types.hpp"

namespace kdem {

// Orders entries by their own value.
struct ByValue {
  KOKKOS_INLINE_FUNCTION bool operator()(int a, int b) const { return a < b; }
};

// Orders entries (e.g. particle indices) by key(entry) (e.g. their ids).
struct ByKey {
  IntView key;
  KOKKOS_INLINE_FUNCTION bool operator()(int a, int b) const { return key(a) < key(b); }
};

// Groups up to this size are insertion-sorted (fewer operations than heapsort when short).
constexpr int kInsertionSortMax = 32;

template <class Less>
KOKKOS_INLINE_FUNCTION void insertion_sort(const IntView& v, int first, int last, const Less& less) {
  for (int a = first + 1; a < last; ++a) {
    const int entry = v(a);
    int k = a - 1;
    while (k >= first && less(entry, v(k))) {
      v(k + 1) = v(k);
      --k;
    }
    v(k + 1) = entry;
  }
}

// Restores the max-heap below `root` in the heap v[first, first + size).
template <class Less>
KOKKOS_INLINE_FUNCTION void sift_down(const IntView& v, int first, int root, int size, const Less& less) {
  const int entry = v(first + root);
  for (;;) {
    int child = 2 * root + 1;
    if (child >= size) break;
    if (child + 1 < size && less(v(first + child), v(first + child + 1))) ++child;
    if (!less(entry, v(first + child))) break;
    v(first + root) = v(first + child);
    root = child;
  }
  v(first + root) = entry;
}

template <class Less>
KOKKOS_INLINE_FUNCTION void heap_sort(const IntView& v, int first, int last, const Less& less) {
  const int size = last - first;
  for (int root = size / 2 - 1; root >= 0; --root) sift_down(v, first, root, size, less);
  for (int end = size - 1; end > 0; --end) {
    const int top = v(first);
    v(first) = v(first + end);
    v(first + end) = top;
    sift_down(v, first, 0, end, less);
  }
}

// Sorts v[first, last) ascending under `less`.
template <class Less>
KOKKOS_INLINE_FUNCTION void sort_group(const IntView& v, int first, int last, const Less& less) {
  if (last - first <= kInsertionSortMax)
    insertion_sort(v, first, last, less);
  else
    heap_sort(v, first, last, less);
}

}  // namespace kdem
