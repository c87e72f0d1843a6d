#pragma once
// Execution and memory spaces, and the View types every kernel shares.
#include <Kokkos_Core.hpp>

namespace kdem {

using ExecSpace = Kokkos::DefaultExecutionSpace;
using MemSpace = ExecSpace::memory_space;

// Struct-of-arrays in the backend's default layout (coalesced on a GPU, rows on a CPU).
using Vec3View = Kokkos::View<double* [3], MemSpace>;
using ScalarView = Kokkos::View<double*, MemSpace>;
using IntView = Kokkos::View<int*, MemSpace>;
using Int2View = Kokkos::View<int**, MemSpace>;

// Sorts v[first, last) ascending in place: insertion sort, for the short per-cell and per-bin
// groups a counting sort leaves in atomic (arbitrary) order, so that what follows runs in index
// order whatever the thread count.
KOKKOS_INLINE_FUNCTION void sort_ascending(const IntView& v, int first, int last) {
  for (int a = first + 1; a < last; ++a) {
    const int key = v(a);
    int k = a - 1;
    while (k >= first && v(k) > key) {
      v(k + 1) = v(k);
      --k;
    }
    v(k + 1) = key;
  }
}
// The same, ordering the entries by key(entry) (e.g. particle indices by their ids).
KOKKOS_INLINE_FUNCTION void sort_ascending_by(const IntView& v, const IntView& key, int first, int last) {
  for (int a = first + 1; a < last; ++a) {
    const int entry = v(a), k_entry = key(entry);
    int k = a - 1;
    while (k >= first && key(v(k)) > k_entry) {
      v(k + 1) = v(k);
      --k;
    }
    v(k + 1) = entry;
  }
}
// Contact history: (particle, neighbour slot or wall, component).
using HistoryView = Kokkos::View<double** [3], MemSpace>;

}  // namespace kdem
