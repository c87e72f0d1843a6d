#pragma once
// The seam between two velocity-Verlet steps in one pass over the particles: the end of step n (wall
// forces, second half kick) and the start of step n+1 (first half kick, drift, displacement check,
// force reset). Each particle's operations are those of add_wall_forces_and_final_integrate (or
// final_integrate) followed by initial_integrate, in that order, so the bits are the same; what is
// saved is one parallel region and one sweep of memory per step, and the kick factors' divisions,
// which both kicks share. Simulation::run uses it between the steps of a run, where nothing looks
// at the velocities of the completed step.
#include "kdem/integrate.hpp"
#include "kdem/wall_balanced_blocks.hpp"
#include "kdem/walls.hpp"

namespace kdem {

// The seam cut into blocks of particles (wall_balanced_blocks): block b's particles are taken
// through the seam by operator()(b, running_max), which returns the larger of running_max and
// their squared displacements since x_ref after the drift of step n+1. Without walls (with_walls
// false) the candidates are never read; with reset_forces, f restarts at m g and (with Rotation) the
// torque at zero, as in initial_integrate<Rotation, true>. The blocks may run in any order and on
// any thread (the pair sweep's region runs them after its last color: colored_sweep.hpp).
template <bool Rotation, bool WallFriction>
struct SeamBlocks {
  static_assert(Rotation || !WallFriction, "wall friction turns the particles: rotation is integrated");
  WallContactSum<WallFriction> wall_sum;
  HalfKick<Rotation> kick;
  DriftAndReset<Rotation> drift;
  IntView near_walls;
  int n;
  bool with_walls, reset_forces;
  ChunkBlocks blocks;

  SeamBlocks(const Particles& p, bool with_walls_, const WallView& walls, int nwalls, const WallCandidates& candidates,
             const HistoryView& wall_history, double dt, const DisplacementRefs& x_ref, bool reset_forces_,
             const Vec3& gravity)
      : wall_sum(p, walls, nwalls, wall_history, dt, true),
        kick(p, dt),
        drift(p, dt, x_ref, gravity),
        near_walls(candidates.masks),
        n(p.n),
        with_walls(with_walls_),
        reset_forces(reset_forces_),
        blocks(wall_balanced_blocks(n, KickChunk<Rotation>::kSize, with_walls_, candidates)) {}

  KOKKOS_INLINE_FUNCTION int count() const { return blocks.count; }

  KOKKOS_INLINE_FUNCTION double operator()(int b, double running_max) const {
    double block_max = running_max;  // in a local, as in initial_integrate
    for (int c = blocks.begin(b); c < blocks.end(b); ++c) {
      const KickChunk<Rotation> chunk(kick, c, n);  // factors of mass and radius only: shared by both kicks
      for (int i = chunk.begin; i < chunk.end; ++i) {
        if (with_walls) {
          const int near = near_walls(i);
          if (near != 0) wall_sum(i, near);
        }
        // The second half kick of step n, then the first of step n+1 with the same force.
        const int k = i - chunk.begin;
        const Vec3 vi = kick.kick_twice(i, chunk.dtfm[k], Rotation ? chunk.dtirotate[k] : 0.0);
        const double d2 = drift.drift(i, vi);
        if (reset_forces) drift.reset(i);
        if (d2 > block_max) block_max = d2;
      }
    }
    return block_max;
  }
};

// Returns the largest squared displacement since x_ref after the drift of step n+1, as
// initial_integrate does (SeamBlocks for the arguments).
template <bool Rotation, bool WallFriction>
double finish_step_and_start_next(const Particles& p, bool with_walls, const WallView& walls, int nwalls,
                                  const WallCandidates& candidates, const HistoryView& wall_history, double dt,
                                  const DisplacementRefs& x_ref, bool reset_forces, const Vec3& gravity) {
  const SeamBlocks<Rotation, WallFriction> seam(p, with_walls, walls, nwalls, candidates, wall_history, dt, x_ref,
                                                reset_forces, gravity);
  double max_disp_sq = 0.0;
  Kokkos::parallel_reduce(
      WallFriction ? "kdem::finish_step_and_start_next<wall friction>" : "kdem::finish_step_and_start_next",
      Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>(0, seam.count()),
      KOKKOS_LAMBDA(int b, double& local_max) { local_max = seam(b, local_max); }, Kokkos::Max<double>(max_disp_sq));
  return max_disp_sq;
}

}  // namespace kdem
