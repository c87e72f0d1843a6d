#pragma once
// Pair forces for CPU backends: each pair evaluated once (by its lower-id member, which holds the
// history) and its reaction written straight to the partner, like a serial code, without atomics.
// Races are excluded by geometry: particles are grouped in slabs (layers of cells, as binned at the
// last neighbour build, so every partner lies in the same or an adjacent slab), slabs are colored so
// that slabs of one color are at least three apart, and the slabs of one color run in parallel, each
// one serially in its fixed particle order. The schedule depends on the geometry only, never on the
// thread count, so results are bitwise identical across thread counts; they differ from the full-list
// kernel (and across rebuild timings or particle orders) by round-off in the order of summation.
#include "kdem/batch_gather.hpp"
#include "kdem/box.hpp"
#include "kdem/cell_list.hpp"
#include "kdem/colored_sweep.hpp"
#include "kdem/force_reset.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/contact_list.hpp"
#include "kdem/neighbor_list.hpp"
#include "kdem/pair_forces_batched.hpp"
#include "kdem/pair_slot.hpp"
#include "kdem/slab_coloring.hpp"

namespace kdem {

// Overwrites f (and, with friction, torque) with the pair contact forces plus m g; with
// ForceStart::already_reset the caller has written m g and zero torque, and the sweep only adds the
// contacts. Pair by pair: the sweep of builds without SIMD lanes, and the reference the lanes sweep
// is tested against.
template <bool Friction>
void compute_pair_forces_colored_scalar(const Particles& p, const Box& box, const NeighborList& list,
                                        const CellList& cells, const SlabColoring& coloring, const HookeParams& hp,
                                        const Vec3& gravity, double dt, bool update_history,
                                        ForceStart start = ForceStart::reset) {
  const PairSlotEvaluator slot(p, box, hp, dt, update_history);
  auto f = p.f;
  auto torque = p.torque;
  auto radius = p.radius;
  // The owned slots, packed by rows: this sweep reads them (and writes their history) in order.
  auto owned_offset = list.owned_offset;
  auto pairs = list.owned_pairs;
  auto history = list.history;
  auto sorted = cells.sorted;

  if (start == ForceStart::reset) reset_forces_to_gravity<Friction>(p, gravity);
  for_each_slab_by_color(
      Friction ? "kdem::pair_forces_colored<friction>" : "kdem::pair_forces_colored<frictionless>", cells, coloring,
      KOKKOS_LAMBDA(int begin, int end) {
        for (int s = begin; s < end; ++s) {
          const int i = sorted(s);
          const RowOwner o = slot.owner<Friction>(i);
          Vec3 fi = {0.0, 0.0, 0.0};
          Vec3 lever_i = {0.0, 0.0, 0.0};
          const int e_end = owned_offset(i + 1);
          for (int e = owned_offset(i); e < e_end; ++e) {  // the pairs i owns
            const int j = pairs(e, 0);
            Vec3 shear = Friction ? load3(history, e) : Vec3{0.0, 0.0, 0.0};
            ContactForce cf;
            if (!slot.evaluate<Friction>(o, j, pairs(e, 1), shear, cf)) {
              // Contact open: the history is deleted (written only when there is something to
              // delete, which saves rewriting zeros every step).
              if (Friction && PairSlotEvaluator::nonzero(shear)) store3(history, e, {0.0, 0.0, 0.0});
              continue;
            }
            if (Friction) store3(history, e, shear);
            fi += cf.force;
            store3(f, j, load3(f, j) - cf.force);  // the reaction, written by the owner alone
            if (Friction) {
              lever_i += cf.torque_lever;
              store3(torque, j, load3(torque, j) - radius(j) * cf.torque_lever);
            }
          }
          store3(f, i, load3(f, i) + fi);
          if (Friction) store3(torque, i, load3(torque, i) - o.r * lever_i);
        }
      });
}

// The colored sweep: contacts on SIMD lanes where the build has them (same bits; the batches gathered
// as `gather` picks), else pair by pair.
template <bool Friction>
void compute_pair_forces_colored(const Particles& p, const Box& box, const NeighborList& list, const CellList& cells,
                                 const SlabColoring& coloring, const HookeParams& hp, const Vec3& gravity, double dt,
                                 bool update_history, ForceStart start = ForceStart::reset,
                                 GatherChoice* gather = nullptr, const ContactList* contacts = nullptr) {
#if KDEM_CPU_LANES
  compute_pair_forces_colored_batched<Friction>(p, box, list, cells, coloring, hp, gravity, dt, update_history, start,
                                                gather, contacts);
#else
  (void)gather, (void)contacts;  // pair by pair over the whole Verlet list: the same pairs that touch
  compute_pair_forces_colored_scalar<Friction>(p, box, list, cells, coloring, hp, gravity, dt, update_history, start);
#endif
}

}  // namespace kdem
