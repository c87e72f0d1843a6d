#pragma once
// The schedule of the colored pair sweeps (pair_forces_colored.hpp, pair_forces_batched.hpp):
// color after color, the slabs of one color in parallel, handed out dynamically (slabs differ in
// work), and each slab's particles serially in the cell order of the last neighbour build. Which
// slab runs on which thread never changes a result: slabs of one color share no particle.
#include "kdem/cell_list.hpp"
#include "kdem/slab_coloring.hpp"

namespace kdem {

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
