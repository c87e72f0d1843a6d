#pragma once
// Particle-particle contact forces over the full Verlet list, plus gravity, in two passes:
// 1. each pair is evaluated once, by its lower-id member, into the owner's slot (force on the owner
//    and the torque lever, which is the same for both members);
// 2. each particle sums its row in partner-id order, negating the force of slots its partner owns.
// Every write goes to the thread's own particle or slot: no atomics, a fixed summation order, and the
// same bits as evaluating both directions (the contact law is exactly antisymmetric under i <-> j).
#include "kdem/box.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/neighbor_list.hpp"

namespace kdem {

// Per-slot pair results, sized with the neighbour list.
struct PairBuffers {
  HistoryView force;  // on the owner
  HistoryView lever;  // torque_i = -r_i * lever (friction only)
  void fit(const NeighborList& list, bool friction) {
    const size_t n = list.neighbors.extent(0), cap = list.neighbors.extent(1);
    if (force.extent(0) != n || force.extent(1) != cap)
      force = HistoryView(Kokkos::view_alloc(Kokkos::WithoutInitializing, "pair_force"), n, cap);
    if (friction && (lever.extent(0) != n || lever.extent(1) != cap))
      lever = HistoryView(Kokkos::view_alloc(Kokkos::WithoutInitializing, "pair_lever"), n, cap);
  }
};

// Overwrites f (and, with friction, torque) with the pair contact forces plus m g.
// update_history is false only for the set-up evaluation before the first step (as in LAMMPS).
template <bool Friction>
void compute_pair_forces(const Particles& p, const Box& box, const NeighborList& list, PairBuffers& buf,
                         const HookeParams& hp, const Vec3& gravity, double dt, bool update_history) {
  buf.fit(list, Friction);
  auto x = p.x;
  auto v = p.v;
  auto omega = p.omega;
  auto f = p.f;
  auto torque = p.torque;
  auto radius = p.radius;
  auto mass = p.mass;
  auto id = p.id;
  auto nb = list.neighbors;
  auto count = list.count;
  auto rev = list.reverse_slot;
  auto hist = list.history;
  auto pf = buf.force;
  auto pl = buf.lever;
  const Box b = box;
  const HookeParams c = hp;
  const Vec3 g = gravity;
  Kokkos::parallel_for(
      Friction ? "kdem::pair_forces<friction>" : "kdem::pair_forces<frictionless>",
      Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        const int own = id(i);
        const Vec3 xi = load3(x, i);
        const Vec3 vi = load3(v, i);
        const double ri = radius(i);
        const double mi = mass(i);
        Vec3 wi = {0.0, 0.0, 0.0};
        if (Friction) wi = ri * load3(omega, i);
        const int nj = count(i);
        for (int k = 0; k < nj; ++k) {
          const int j = nb(i, k);
          if (id(j) < own) continue;  // the partner owns this pair
          const Vec3 del = b.minimum_image(xi - load3(x, j));
          const double rsq = dot(del, del);
          const double rj = radius(j);
          const double radsum = ri + rj;
          if (rsq >= radsum * radsum) {
            for (int a = 0; a < 3; ++a) {
              pf(i, k, a) = 0.0;
              if (Friction) {
                pl(i, k, a) = 0.0;
                hist(i, k, a) = 0.0;  // contact open: history is deleted
              }
            }
            continue;
          }
          const double mj = mass(j);
          const double meff = mi * mj / (mi + mj);
          Vec3 shear = {0.0, 0.0, 0.0};
          Vec3 w_sum = {0.0, 0.0, 0.0};
          if (Friction) {
            shear = {hist(i, k, 0), hist(i, k, 1), hist(i, k, 2)};
            w_sum = wi + rj * load3(omega, j);
          }
          const ContactForce cf =
              hooke_history_contact<Friction>(c, del, rsq, radsum, vi - load3(v, j), w_sum, meff, dt, update_history, shear);
          pf(i, k, 0) = cf.force.x;
          pf(i, k, 1) = cf.force.y;
          pf(i, k, 2) = cf.force.z;
          if (Friction) {
            pl(i, k, 0) = cf.torque_lever.x;
            pl(i, k, 1) = cf.torque_lever.y;
            pl(i, k, 2) = cf.torque_lever.z;
            hist(i, k, 0) = shear.x;
            hist(i, k, 1) = shear.y;
            hist(i, k, 2) = shear.z;
          }
        }
      });
  Kokkos::parallel_for(
      "kdem::pair_gather", Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        const int own = id(i);
        Vec3 fi = {0.0, 0.0, 0.0};
        Vec3 lever = {0.0, 0.0, 0.0};
        const int nj = count(i);
        for (int k = 0; k < nj; ++k) {
          const int j = nb(i, k);
          if (id(j) > own) {
            fi += Vec3{pf(i, k, 0), pf(i, k, 1), pf(i, k, 2)};
            if (Friction) lever += Vec3{pl(i, k, 0), pl(i, k, 1), pl(i, k, 2)};
          } else {
            const int s = rev(i, k);
            fi -= Vec3{pf(j, s, 0), pf(j, s, 1), pf(j, s, 2)};
            if (Friction) lever += Vec3{pl(j, s, 0), pl(j, s, 1), pl(j, s, 2)};
          }
        }
        fi += mass(i) * g;
        store3(f, i, fi);
        if (Friction) store3(torque, i, -radius(i) * lever);
      });
}

}  // namespace kdem
