#pragma once
// Pair forces for CPU backends: each pair evaluated once (by its lower-id member, which holds the
// history) and its reaction written straight to the partner, like a serial code, without atomics.
// Races are excluded by geometry: particles are grouped in slabs (layers of cells, as binned at the
// last neighbour build, so every partner lies in the same or an adjacent slab), slabs are colored so
// that slabs of one color are at least three apart, and the slabs of one color run in parallel, each
// one serially in its fixed particle order. The schedule depends on the geometry only, never on the
// thread count, so results are bitwise identical across thread counts; they differ from the full-list
// kernel (and across rebuild timings or particle orders) by round-off in the order of summation.
#include <vector>

#include "kdem/box.hpp"
#include "kdem/cell_list.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/neighbor_list.hpp"
#include "kdem/pair_slot.hpp"

namespace kdem {

// Slabs grouped by color; color c holds slabs[offsets[c] .. offsets[c+1]).
struct SlabColoring {
  std::vector<int> offsets;
  IntView slabs;
  int colors() const { return static_cast<int>(offsets.size()) - 1; }
};

// Colors s % 3; on a periodic slab axis whose slab count is not a multiple of three, the last one
// or two slabs (which wrap next to the first ones) get a color of their own.
inline SlabColoring color_slabs(int nslabs, bool periodic) {
  const int regular = periodic ? nslabs - nslabs % 3 : nslabs;
  std::vector<std::vector<int>> groups(3);
  for (int s = 0; s < regular; ++s) groups[s % 3].push_back(s);
  for (int s = regular; s < nslabs; ++s) groups.push_back({s});
  SlabColoring c;
  std::vector<int> host_slabs;
  c.offsets.push_back(0);
  for (const auto& g : groups) {
    if (g.empty()) continue;
    host_slabs.insert(host_slabs.end(), g.begin(), g.end());
    c.offsets.push_back(static_cast<int>(host_slabs.size()));
  }
  c.slabs = IntView("slab_colors", host_slabs.size());
  auto h = Kokkos::create_mirror_view(c.slabs);
  for (size_t k = 0; k < host_slabs.size(); ++k) h(k) = host_slabs[k];
  Kokkos::deep_copy(c.slabs, h);
  return c;
}

// Overwrites f (and, with friction, torque) with the pair contact forces plus m g.
template <bool Friction>
void compute_pair_forces_colored(const Particles& p, const Box& box, const NeighborList& list, const CellList& cells,
                                 const SlabColoring& coloring, const HookeParams& hp, const Vec3& gravity, double dt,
                                 bool update_history) {
  const PairSlotEvaluator slot(p, box, hp, dt, update_history);
  auto f = p.f;
  auto torque = p.torque;
  auto mass = p.mass;
  auto radius = p.radius;
  // The owned slots, packed by rows: this sweep reads them (and writes their history) in order.
  auto owned_offset = list.owned_offset;
  auto pairs = list.owned_pairs;
  auto history = list.history;
  auto cell_start = cells.cell_start;
  auto sorted = cells.sorted;
  auto slabs = coloring.slabs;
  const int per_slab = cells.grid.cells_per_slab();
  const Vec3 g = gravity;

  Kokkos::parallel_for(
      "kdem::pair_forces_colored::init", Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        store3(f, i, mass(i) * g);
        if (Friction) store3(torque, i, {0.0, 0.0, 0.0});
      });
  for (int color = 0; color < coloring.colors(); ++color) {
    Kokkos::parallel_for(
        Friction ? "kdem::pair_forces_colored<friction>" : "kdem::pair_forces_colored<frictionless>",
        Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>(coloring.offsets[color],
                                                                          coloring.offsets[color + 1]),
        KOKKOS_LAMBDA(int q) {
          const int slab = slabs(q);
          const int begin = cell_start(slab * per_slab), end = cell_start((slab + 1) * per_slab);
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
}

}  // namespace kdem
