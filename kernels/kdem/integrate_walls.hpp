#pragma once
// The wall pass and the second half kick in one pass over the particles: each particle's wall
// forces are added (if it is a wall candidate) and then it is kicked. A wall force depends on its
// own particle only, so this adds and kicks exactly as add_wall_forces followed by final_integrate,
// bit for bit, with one parallel region and one sweep of memory instead of two. On a few thousand
// particles over two threads a region's start and join is a sizeable part of a step.
#include "kdem/integrate.hpp"
#include "kdem/wall_balanced_blocks.hpp"
#include "kdem/walls.hpp"

namespace kdem {

template <bool Rotation, bool WallFriction>
void add_wall_forces_and_final_integrate(const Particles& p, const WallView& walls, int nwalls,
                                         const WallCandidates& candidates, const HistoryView& wall_history, double dt,
                                         bool update_history) {
  static_assert(Rotation || !WallFriction, "wall friction turns the particles: rotation is integrated");
  const WallContactSum<WallFriction> wall_sum(p, walls, nwalls, wall_history, dt, update_history);
  const HalfKick<Rotation> kick(p, dt);
  auto near_walls = candidates.masks;
  const int n = p.n;
  const ChunkBlocks blocks = wall_balanced_blocks(n, KickChunk<Rotation>::kSize, true, candidates);
  Kokkos::parallel_for(
      WallFriction ? "kdem::wall_forces<friction>+final_integrate" : "kdem::wall_forces<frictionless>+final_integrate",
      Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>(0, blocks.count), KOKKOS_LAMBDA(int b) {
        for (int c = blocks.begin(b); c < blocks.end(b); ++c) {
          const KickChunk<Rotation> chunk(kick, c, n);  // factors of mass and radius only: the walls can come after
          for (int i = chunk.begin; i < chunk.end; ++i) {
            const int near = near_walls(i);
            if (near != 0) wall_sum(i, near);
            chunk.kick(kick, i);
          }
        }
      });
}

}  // namespace kdem
