#pragma once
// The seam between two velocity-Verlet steps in one pass over the particles: the end of step n (wall
// forces, second half kick) and the start of step n+1 (first half kick, drift, displacement check,
// force reset). Each particle's operations are those of add_wall_forces_and_final_integrate (or
// final_integrate) followed by initial_integrate, in that order, so the bits are the same; what is
// saved is one parallel region and one sweep of memory per step, and the kick factors' divisions,
// which both kicks share. Simulation::run uses it between the steps of a run, where nothing looks
// at the velocities of the completed step.
#include "kdem/integrate.hpp"
#include "kdem/walls.hpp"
#include "kdem/walls_lanes.hpp"

namespace kdem {

// The seam in blocks of one chunk of particles (KickChunk: 32 on a CPU, one on a GPU): block b's
// particles are taken through the seam by operator()(b, running_max), which returns the larger of
// running_max and their squared displacements since x_ref after the drift of step n+1. Without walls
// (with_walls false) the candidates are never read; with reset_forces, f restarts at m g and (with
// Rotation) the torque at zero, as in initial_integrate<Rotation, true>. The blocks may run in any
// order and on any thread: the pair sweep's region runs them after its last color, each thread a run
// of consecutive blocks cut by measured time (colored_sweep.hpp, sweep_schedule.hpp).
template <bool Rotation, bool WallFriction>
struct SeamBlocks {
  static_assert(Rotation || !WallFriction, "wall friction turns the particles: rotation is integrated");
  WallContactSum<WallFriction> wall_sum;
  HalfKick<Rotation> kick;
  DriftAndReset<Rotation> drift;
  IntView near_walls;
  int n;
  bool with_walls, reset_forces;
  int chunks;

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
        chunks(KickChunk<Rotation>::count(p.n)) {}

  KOKKOS_INLINE_FUNCTION int count() const { return chunks; }

  KOKKOS_INLINE_FUNCTION double operator()(int b, double running_max) const {
    double block_max = running_max;  // in a local, as in initial_integrate
    const KickChunk<Rotation> chunk(kick, b, n);  // factors of mass and radius only: shared by both kicks
#if KDEM_CPU_LANES
    block_max = seam_flat(chunk, block_max);
#else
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
#endif
    return block_max;
  }

#if KDEM_CPU_LANES
  // The seam of one chunk on the CPU, component by component: a particle's x, v, omega, f and torque
  // are 3 consecutive doubles (LayoutRight), so each kick, the drift and the reset are one loop over
  // the chunk's 3 m doubles, which the compiler turns into vector instructions. Particle by particle
  // (the loop above, which a GPU runs) GCC reloaded every view's data pointer and stride after each
  // store, as any store might change them for all it knows, and kept the arithmetic scalar. Each
  // double gets the same operations in the same order as there, and each particle's wall contacts
  // still come before its kicks (they touch only its own force, torque and wall history), so the
  // bits are the same (tests/test_engine_features.cpp: run() against the kernels one by one). 10
  // steps in one run of the untiled 60k bed ran 3-5 % faster, of the 3k bed 2.5 %, and a CPU hopper
  // replica 2.5 % (docs/performance.md).
  static_assert(std::is_same<Vec3View::array_layout, Kokkos::LayoutRight>::value,
                "seam_flat indexes a Vec3View as 3 consecutive doubles per particle");
  double seam_flat(const KickChunk<Rotation>& chunk, double running_max) const {
    const int first = chunk.begin, m = chunk.end - chunk.begin, m3 = 3 * m;
    constexpr int kMax3 = 3 * KickChunk<Rotation>::kSize;
    // The chunk's wall contacts with the law on lanes (walls_lanes.hpp), the same bits as wall_sum.
    if (with_walls)
      add_chunk_wall_forces_on_lanes<WallFriction, KickChunk<Rotation>::kSize>(wall_sum, near_walls, first, chunk.end);
    double dtfm3[kMax3], dtirotate3[kMax3];  // each particle's factor for each of its components
    for (int k = 0; k < m; ++k) dtfm3[3 * k] = dtfm3[3 * k + 1] = dtfm3[3 * k + 2] = chunk.dtfm[k];
    if (Rotation)
      for (int k = 0; k < m; ++k) dtirotate3[3 * k] = dtirotate3[3 * k + 1] = dtirotate3[3 * k + 2] = chunk.dtirotate[k];
    double* __restrict v = kick.v.data() + 3 * first;
    double* __restrict f = kick.f.data() + 3 * first;
    double* __restrict x = drift.x.data() + 3 * first;
    for (int k = 0; k < m3; ++k) v[k] = (v[k] + dtfm3[k] * f[k]) + dtfm3[k] * f[k];  // HalfKick::kick_twice
    if (Rotation) {
      double* __restrict omega = kick.omega.data() + 3 * first;
      const double* __restrict torque = kick.torque.data() + 3 * first;
      for (int k = 0; k < m3; ++k) omega[k] = (omega[k] + dtirotate3[k] * torque[k]) + dtirotate3[k] * torque[k];
    }
    // DriftAndReset::drift: the move, then the squares of the displacement's components.
    const double dt = drift.dt;
    for (int k = 0; k < m3; ++k) x[k] = x[k] + dt * v[k];
    double sq[kMax3], sq_contacts[kMax3];
    const double* __restrict x_ref = drift.x_ref.data() + 3 * first;
    for (int k = 0; k < m3; ++k) {
      const double d = x[k] - x_ref[k];
      sq[k] = d * d;
    }
    const double scale = drift.contact_scale;
    if (scale > 0.0) {
      const double* __restrict contact_ref = drift.contact_ref.data() + 3 * first;
      for (int k = 0; k < m3; ++k) {
        const double d = x[k] - contact_ref[k];
        sq_contacts[k] = d * d;
      }
    }
    double chunk_max = running_max;
    for (int k = 0; k < m; ++k) {
      double measure = sq[3 * k] + sq[3 * k + 1] + sq[3 * k + 2];
      if (scale > 0.0) {
        const double scaled = scale * (sq_contacts[3 * k] + sq_contacts[3 * k + 1] + sq_contacts[3 * k + 2]);
        measure = scaled > measure ? scaled : measure;
      }
      if (measure > chunk_max) chunk_max = measure;
    }
    if (reset_forces) {  // DriftAndReset::reset
      const double* __restrict mass = drift.mass.data() + first;
      const Vec3 g = drift.g;
      for (int k = 0; k < m; ++k) {
        f[3 * k] = mass[k] * g.x;
        f[3 * k + 1] = mass[k] * g.y;
        f[3 * k + 2] = mass[k] * g.z;
      }
      if (Rotation) {
        double* __restrict torque = kick.torque.data() + 3 * first;
        for (int k = 0; k < m3; ++k) torque[k] = 0.0;
      }
    }
    return chunk_max;
  }
#endif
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
