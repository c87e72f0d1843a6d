#pragma once
// Per-particle contact virial for coarse-grained stresses (../shared/docs/hopper-study.md §5):
// W_i = 1/2 sum_j del_ij (x) F_ij over particle contacts (del_ij = x_i - x_j, F_ij the force on i),
// plus del_iw (x) F_iw over wall contacts (del_iw from the wall's contact point to x_i). Each pair's
// branch-force product is shared equally by its two particles and a wall contact belongs to its
// particle, so sum_i W_i is the total contact virial exactly, and binning W_i by particle conserves it.
// Compressive stress is positive: sigma_contact = sum_{i in bin} W_i / V_bin.
//
// Evaluated at the current state from the stored shear history, which it never modifies: a pair's
// force comes from the slot of its lower-id member (the one every pair kernel keeps current), so
// each thread writes only its own row and the result does not depend on the thread count.
#include "kdem/box.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/neighbor_list.hpp"
#include "kdem/particles.hpp"
#include "kdem/walls.hpp"

namespace kdem {

// Components xx, xy, yx, yy, zz of W (the in-plane tensor of a planar hopper, and zz for the
// out-of-plane pressure).
using VirialView = Kokkos::View<double* [5], MemSpace>;

KOKKOS_INLINE_FUNCTION void add_outer(double w[5], const Vec3& del, const Vec3& f, double scale) {
  w[0] += scale * del.x * f.x;
  w[1] += scale * del.x * f.y;
  w[2] += scale * del.y * f.x;
  w[3] += scale * del.y * f.y;
  w[4] += scale * del.z * f.z;
}

// Overwrites W with the particle-contact part.
template <bool Friction>
void pair_contact_virial(const Particles& p, const Box& box, const NeighborList& list, const HookeParams& hp,
                         double dt, const VirialView& W) {
  auto x = p.x;
  auto v = p.v;
  auto omega = p.omega;
  auto radius = p.radius;
  auto mass = p.mass;
  auto id = p.id;
  auto nb = list.neighbors;
  auto images = list.images;
  auto count = list.count;
  auto history = list.history;
  auto owned_offset = list.owned_offset;
  auto first_owned = list.first_owned;
  const Box b = box;
  const HookeParams c = hp;
  Kokkos::parallel_for(
      "kdem::pair_contact_virial", Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        double w[5] = {0, 0, 0, 0, 0};
        for (int k = 0; k < count(i); ++k) {
          const int j = nb(i, k);
          // Evaluate from the owner's side (a = owner, s = its slot), with its stored history.
          const bool own = id(i) < id(j);
          const int a = own ? i : j, o = own ? j : i;
          const int s = own ? k : find_slot(nb, count, id, j, id(i));
          if (s < 0) continue;  // cannot happen for a symmetric list; never read out of bounds
          const Vec3 del = b.apply_image(load3(x, a) - load3(x, o), images(a, s));
          const double rsq = dot(del, del);
          const double radsum = radius(a) + radius(o);
          if (rsq >= radsum * radsum) continue;
          const double meff = mass(a) * mass(o) / (mass(a) + mass(o));
          Vec3 shear = {0.0, 0.0, 0.0}, w_sum = {0.0, 0.0, 0.0};
          if (Friction) {
            shear = load3(history, owned_entry(owned_offset, first_owned, a, s));
            w_sum = radius(a) * load3(omega, a) + radius(o) * load3(omega, o);
          }
          const ContactForce cf = hooke_history_contact<Friction>(c, del, rsq, radsum, load3(v, a) - load3(v, o),
                                                                  w_sum, meff, dt, false, shear);
          add_outer(w, del, cf.force, 0.5);  // the same product from either side
        }
        for (int q = 0; q < 5; ++q) W(i, q) = w[q];
      });
}

// Adds the wall-contact part for the wall candidates (wall_history may be empty: no wall friction).
template <bool Friction>
void add_wall_contact_virial(const Particles& p, const WallView& walls, int nwalls, const WallCandidates& candidates,
                             const HistoryView& wall_history, double dt, const VirialView& W) {
  auto x = p.x;
  auto v = p.v;
  auto omega = p.omega;
  auto radius = p.radius;
  auto mass = p.mass;
  auto hist = wall_history;
  auto wl = walls;
  auto cand = candidates.particles;
  auto near_walls = candidates.masks;
  Kokkos::parallel_for(
      "kdem::wall_contact_virial", Kokkos::RangePolicy<ExecSpace>(0, candidates.count), KOKKOS_LAMBDA(int ci) {
        const int i = cand(ci);
        const Vec3 xi = load3(x, i);
        const double ri = radius(i);
        double w[5] = {0, 0, 0, 0, 0};
        for (int k = 0; k < nwalls; ++k) {
          if (!(near_walls(i) & (1 << k))) continue;
          const PlaneWall& wall = wl(k);
          Vec3 del;
          if (!wall.active || !wall_branch(wall, xi, del)) continue;
          const double rsq = dot(del, del);
          if (rsq >= ri * ri) continue;
          Vec3 shear = {0.0, 0.0, 0.0}, w_sum = {0.0, 0.0, 0.0};
          if (Friction) {
            shear = {hist(i, k, 0), hist(i, k, 1), hist(i, k, 2)};
            w_sum = ri * load3(omega, i);
          }
          const ContactForce cf =
              hooke_history_contact<Friction>(wall.contact, del, rsq, ri, load3(v, i), w_sum, mass(i), dt, false, shear);
          add_outer(w, del, cf.force, 1.0);
        }
        for (int q = 0; q < 5; ++q) W(i, q) += w[q];
      });
}

}  // namespace kdem
