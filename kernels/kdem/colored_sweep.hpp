#pragma once
// The schedule of the colored pair sweeps (pair_forces_colored.hpp, pair_forces_batched.hpp):
// color after color, the slabs of one color in parallel, handed out dynamically (slabs differ in
// work), and each slab's particles serially in the cell order of the last neighbour build. Which
// slab runs on which thread never changes a result: slabs of one color share no particle.
#include <algorithm>
#include <type_traits>
#include <utility>
#include <vector>

#include "kdem/cell_list.hpp"
#include "kdem/slab_coloring.hpp"

namespace kdem {

// Puts each color's slabs in the order that the dynamic schedule should hand them out: largest
// first, dealt in turn to the threads' starting shares. Kokkos's dynamic schedule starts each thread
// at the front of its own contiguous share and lets a thread that runs out take from the back of
// another's, so every share then runs from its largest slab to its smallest, and what is left to
// take at the end of a color is small: the longest-first rule for scheduling jobs. In a hopper the
// slabs range from empty (below the exit) to a thousand pair entries (the wide top); in the order
// of the slab axis, a large slab often came last and one thread finished it alone (docs/performance.md,
// "Whole rounds of colors, and wall passes cut by cost"). A slab's estimated work is its particles
// plus their owned pair entries (owned_offset, size n + 1). The slabs of a color share no particle,
// so their order never changes a result. Host backends only: elsewhere the order stays as colored.
inline void order_slabs_by_work(SlabColoring& coloring, const CellList& cells, const IntView& owned_offset) {
  if (!std::is_same<ExecSpace::memory_space, Kokkos::HostSpace>::value) return;
  const int threads = std::max(1, static_cast<int>(ExecSpace().concurrency()));
  const int per_slab = cells.grid.cells_per_slab();
  std::vector<std::pair<long, int>> by_work;  // (-work, slab): ascending is largest first, ties by slab
  std::vector<std::vector<int>> shares(threads);
  for (int color = 0; color < coloring.colors(); ++color) {
    by_work.clear();
    for (int q = coloring.offsets[color]; q < coloring.offsets[color + 1]; ++q) {
      const int slab = coloring.slabs(q);
      long work = 0;
      for (int s = cells.cell_start(slab * per_slab); s < cells.cell_start((slab + 1) * per_slab); ++s) {
        const int i = cells.sorted(s);
        work += 1 + owned_offset(i + 1) - owned_offset(i);
      }
      by_work.emplace_back(-work, slab);
    }
    std::sort(by_work.begin(), by_work.end());
    for (auto& share : shares) share.clear();
    for (size_t k = 0; k < by_work.size(); ++k) shares[k % threads].push_back(by_work[k].second);
    int q = coloring.offsets[color];
    for (const auto& share : shares)
      for (int slab : share) coloring.slabs(q++) = slab;
  }
}

// Calls sweep(begin, end) once for every slab, where [begin, end) are the slab's positions in
// cells.sorted (its particles are cells.sorted(s) for s in that range, in that order).
template <class SlabSweep>
void for_each_slab_by_color(const char* label, const CellList& cells, const SlabColoring& coloring,
                            const SlabSweep& sweep) {
  auto cell_start = cells.cell_start;
  auto slabs = coloring.slabs;
  const int per_slab = cells.grid.cells_per_slab();
  for (int color = 0; color < coloring.colors(); ++color) {
    Kokkos::parallel_for(
        label,
        Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>(coloring.offsets[color],
                                                                          coloring.offsets[color + 1]),
        KOKKOS_LAMBDA(int q) {
          const int slab = slabs(q);
          sweep(cell_start(slab * per_slab), cell_start((slab + 1) * per_slab));
        });
  }
}

}  // namespace kdem
