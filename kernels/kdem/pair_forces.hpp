#pragma once
// Particle-particle contact forces over the full Verlet list, plus gravity. One thread per particle
// writes only its own force and torque: no atomics, and the sum over partners runs in partner-id order.
#include "kdem/box.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/neighbor_list.hpp"

namespace kdem {

// Overwrites f (and, with friction, torque) with the pair contact forces plus m g.
// update_history is false only for the set-up evaluation before the first step (as in LAMMPS).
template <bool Friction>
void compute_pair_forces(const Particles& p, const Box& box, const NeighborList& list, const HookeParams& hp,
                         const Vec3& gravity, double dt, bool update_history) {
  auto x = p.x;
  auto v = p.v;
  auto omega = p.omega;
  auto f = p.f;
  auto torque = p.torque;
  auto radius = p.radius;
  auto mass = p.mass;
  auto nb = list.neighbors;
  auto images = list.images;
  auto count = list.count;
  auto hist = list.history;
  const Box b = box;
  const HookeParams c = hp;
  const Vec3 g = gravity;
  Kokkos::parallel_for(
      Friction ? "kdem::pair_forces<friction>" : "kdem::pair_forces<frictionless>",
      Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        const Vec3 xi = load3(x, i);
        const Vec3 vi = load3(v, i);
        const double ri = radius(i);
        const double mi = mass(i);
        Vec3 wi = {0.0, 0.0, 0.0};
        if (Friction) wi = ri * load3(omega, i);
        Vec3 fi = {0.0, 0.0, 0.0};
        Vec3 lever = {0.0, 0.0, 0.0};
        const int nj = count(i);
        for (int k = 0; k < nj; ++k) {
          const int j = nb(i, k);
          const Vec3 del = b.apply_image(xi - load3(x, j), images(i, k));
          const double rsq = dot(del, del);
          const double rj = radius(j);
          const double radsum = ri + rj;
          if (rsq >= radsum * radsum) {
            // Contact open: history is deleted (written only when there is something to delete,
            // which saves the memory traffic of rewriting zeros every step).
            if (Friction && (hist(i, k, 0) != 0.0 || hist(i, k, 1) != 0.0 || hist(i, k, 2) != 0.0))
              for (int a = 0; a < 3; ++a) hist(i, k, a) = 0.0;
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
          fi += cf.force;
          if (Friction) {
            lever += cf.torque_lever;
            hist(i, k, 0) = shear.x;
            hist(i, k, 1) = shear.y;
            hist(i, k, 2) = shear.z;
          }
        }
        fi += mi * g;
        store3(f, i, fi);
        if (Friction) store3(torque, i, -ri * lever);
      });
}

}  // namespace kdem
