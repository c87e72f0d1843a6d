#pragma once
// Particle-particle contact forces over the full Verlet list, plus gravity. One thread per particle
// writes only its own force and torque: no atomics, and the sum over partners runs in partner-id order.
#include "kdem/box.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/neighbor_list.hpp"
#include "kdem/pair_slot.hpp"

namespace kdem {

// Overwrites f (and, with friction, torque) with the pair contact forces plus m g.
// update_history is false only for the set-up evaluation before the first step (as in LAMMPS).
template <bool Friction>
void compute_pair_forces(const Particles& p, const Box& box, const NeighborList& list, const HookeParams& hp,
                         const Vec3& gravity, double dt, bool update_history) {
  const PairSlotEvaluator slot(p, list, box, hp, dt, update_history);
  auto f = p.f;
  auto torque = p.torque;
  auto nb = list.neighbors;
  auto count = list.count;
  const Vec3 g = gravity;
  Kokkos::parallel_for(
      Friction ? "kdem::pair_forces<friction>" : "kdem::pair_forces<frictionless>",
      Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        const RowOwner o = slot.owner<Friction>(i);
        Vec3 fi = {0.0, 0.0, 0.0};
        Vec3 lever = {0.0, 0.0, 0.0};
        const int nj = count(i);
        for (int k = 0; k < nj; ++k) {
          ContactForce cf;
          if (!slot.evaluate<Friction>(o, i, k, nb(i, k), cf)) continue;
          fi += cf.force;
          if (Friction) lever += cf.torque_lever;
        }
        fi += o.m * g;
        store3(f, i, fi);
        if (Friction) store3(torque, i, -o.r * lever);
      });
}

}  // namespace kdem
