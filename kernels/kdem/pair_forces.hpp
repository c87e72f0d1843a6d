#pragma once
// Particle-particle contact forces over the full Verlet list, plus gravity. One thread per particle
// writes only its own force and torque: no atomics, and the sum over partners runs in partner-id order.
#include <utility>

#include "kdem/box.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/neighbor_list.hpp"
#include "kdem/pair_slot.hpp"

namespace kdem {

// Overwrites f (and, with friction, torque) with the pair contact forces plus m g.
// update_history is false only for the set-up evaluation before the first step (as in LAMMPS).
// Both members of a pair read its history from list.history; the owner writes the new value into
// list.history_next, and the two are swapped at the end (pair_history.hpp).
template <bool Friction>
void compute_pair_forces(const Particles& p, const Box& box, NeighborList& list, const HookeParams& hp,
                         const Vec3& gravity, double dt, bool update_history) {
  const PairSlotEvaluator slot(p, box, hp, dt, update_history);
  auto f = p.f;
  auto torque = p.torque;
  auto nb = list.neighbors;
  auto images = list.images;
  auto count = list.count;
  auto first_owned = list.first_owned;
  auto history_index = list.history_index;
  // Written even without update_history: the Coulomb cap rescales a sliding contact's history, and an
  // open contact's is deleted, at the set-up evaluation too (as in LAMMPS).
  const bool write_history = Friction;
  if (write_history && list.history_next.extent(0) != list.history.extent(0))
    list.history_next = Vec3View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "shear_history_next"),
                                 list.history.extent(0));  // every entry is written by its owner below
  auto history = list.history;
  auto history_next = list.history_next;
  const Vec3 g = gravity;
  Kokkos::parallel_for(
      Friction ? "kdem::pair_forces<friction>" : "kdem::pair_forces<frictionless>",
      Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        const RowOwner o = slot.owner<Friction>(i);
        Vec3 fi = {0.0, 0.0, 0.0};
        Vec3 lever = {0.0, 0.0, 0.0};
        const int nj = count(i), k0 = first_owned(i);
        for (int k = 0; k < nj; ++k) {
          const bool own = k >= k0;
          const int entry = Friction ? history_index(i, k) : -1;
          Vec3 shear = {0.0, 0.0, 0.0};
          if (Friction && entry >= 0) shear = own ? load3(history, entry) : -load3(history, entry);
          ContactForce cf;
          const bool touching = slot.evaluate<Friction>(o, nb(i, k), images(i, k), shear, cf);
          if (write_history && own && entry >= 0)
            store3(history_next, entry, touching ? shear : Vec3{0.0, 0.0, 0.0});
          if (!touching) continue;
          fi += cf.force;
          if (Friction) lever += cf.torque_lever;
        }
        fi += o.m * g;
        store3(f, i, fi);
        if (Friction) store3(torque, i, -o.r * lever);
      });
  if (write_history) std::swap(list.history, list.history_next);
}

}  // namespace kdem
