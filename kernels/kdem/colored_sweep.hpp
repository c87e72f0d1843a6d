#pragma once
// The schedule of the colored pair sweeps (pair_forces_colored.hpp, pair_forces_batched.hpp):
// color after color, the slabs of one color in parallel, and each slab's particles serially in the
// cell order of the last neighbour build. Which slab runs on which thread never changes a result:
// slabs of one color share no particle.
//
// On the host, each thread takes one contiguous run of a color's slabs, cut so that the runs hold
// about equal particle counts (contiguous_blocks.hpp). Kokkos's dynamic schedule gave each thread
// an equal count of slabs and let the first one done steal from the end of the other's: on the
// hopper, whose slabs hold from none to hundreds of particles, the thread with the light slabs below
// the exit finished early in every color and went on with the other's top slabs, away from its own
// part of the domain, through an atomic per slab. Cut by particles, a thread stays on one part of
// the domain in every color, and in the wall-and-kick pass after the sweep, whose blocks are cut in
// the same particle order (docs/performance.md, "Contiguous slab runs cut by particle count").
#include <vector>

#include "kdem/cell_list.hpp"
#include "kdem/contiguous_blocks.hpp"
#include "kdem/slab_coloring.hpp"

namespace kdem {

// The slabs of one color (positions offsets[color] .. offsets[color + 1] - 1 in coloring.slabs)
// in blocks of about equal particle counts. `before` is scratch.
inline ContiguousBlocks slab_blocks_of_color(const CellList& cells, const SlabColoring& coloring, int color,
                                             std::vector<long>& before) {
  const int q0 = coloring.offsets[color];
  const int m = coloring.offsets[color + 1] - q0;
  if (block_schedule_threads() == 0) return cut_into_blocks(m, [](int) { return 0L; });  // one slab each
  const int per_slab = cells.grid.cells_per_slab();
  before.assign(m + 1, 0);
  for (int k = 0; k < m; ++k) {
    const int slab = coloring.slabs(q0 + k);  // host memory here
    before[k + 1] = before[k] + cells.cell_start((slab + 1) * per_slab) - cells.cell_start(slab * per_slab);
  }
  return cut_into_blocks(m, [&](int k) { return before[k]; });
}

// Calls sweep(begin, end) once for every slab, where [begin, end) are the slab's positions in
// cells.sorted (its particles are cells.sorted(s) for s in that range, in that order).
template <class SlabSweep>
void for_each_slab_by_color(const char* label, const CellList& cells, const SlabColoring& coloring,
                            const SlabSweep& sweep) {
  auto cell_start = cells.cell_start;
  auto slabs = coloring.slabs;
  const int per_slab = cells.grid.cells_per_slab();
  std::vector<long> before;
  for (int color = 0; color < coloring.colors(); ++color) {
    const int q0 = coloring.offsets[color];
    const ContiguousBlocks blocks = slab_blocks_of_color(cells, coloring, color, before);
    Kokkos::parallel_for(
        label, Kokkos::RangePolicy<ExecSpace>(0, blocks.count), KOKKOS_LAMBDA(int b) {
          for (int k = blocks.begin(b); k < blocks.end(b); ++k) {
            const int slab = slabs(q0 + k);
            sweep(cell_start(slab * per_slab), cell_start((slab + 1) * per_slab));
          }
        });
  }
}

}  // namespace kdem
