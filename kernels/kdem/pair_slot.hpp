#pragma once
// One slot of a particle's neighbour row, evaluated: the part both pair kernels share. It loads the
// partner, applies the pair's stored image, deletes the history of an open contact, and otherwise
// runs the contact law with the slot's history.
#include "kdem/box.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/neighbor_list.hpp"

namespace kdem {

// The evaluating particle's own data, loaded once per row.
struct RowOwner {
  Vec3 x, v, w;  // w = r omega (zero without friction)
  double r, m;
};

struct PairSlotEvaluator {
  Vec3View x, v, omega;
  ScalarView radius, mass;
  Int2View neighbors, images;
  HistoryView history;
  Box box;
  HookeParams contact;
  double dt;
  bool update_history;

  PairSlotEvaluator(const Particles& p, const NeighborList& list, const Box& b, const HookeParams& c, double step,
                    bool update)
      : x(p.x), v(p.v), omega(p.omega), radius(p.radius), mass(p.mass), neighbors(list.neighbors),
        images(list.images), history(list.history), box(b), contact(c), dt(step), update_history(update) {}

  template <bool Friction>
  KOKKOS_INLINE_FUNCTION RowOwner owner(int i) const {
    const double r = radius(i);
    return {load3(x, i), load3(v, i), Friction ? r * load3(omega, i) : Vec3{0.0, 0.0, 0.0}, r, mass(i)};
  }

  // Slot k of row i, whose partner is j. Returns false for an open contact (its history is then
  // zero); otherwise fills the force on i and the torque lever (torque = -r lever on both members).
  template <bool Friction>
  KOKKOS_INLINE_FUNCTION bool evaluate(const RowOwner& o, int i, int k, int j, ContactForce& out) const {
    const Vec3 del = box.apply_image(o.x - load3(x, j), images(i, k));
    const double rsq = dot(del, del);
    const double rj = radius(j);
    const double radsum = o.r + rj;
    if (rsq >= radsum * radsum) {
      // Contact open: the history is deleted (written only when there is something to delete, which
      // saves rewriting zeros every step).
      if (Friction && (history(i, k, 0) != 0.0 || history(i, k, 1) != 0.0 || history(i, k, 2) != 0.0))
        for (int a = 0; a < 3; ++a) history(i, k, a) = 0.0;
      return false;
    }
    const double mj = mass(j);
    const double meff = o.m * mj / (o.m + mj);
    Vec3 shear = {0.0, 0.0, 0.0};
    Vec3 w_sum = {0.0, 0.0, 0.0};
    if (Friction) {
      shear = {history(i, k, 0), history(i, k, 1), history(i, k, 2)};
      w_sum = o.w + rj * load3(omega, j);
    }
    out = hooke_history_contact<Friction>(contact, del, rsq, radsum, o.v - load3(v, j), w_sum, meff, dt,
                                          update_history, shear);
    if (Friction) {
      history(i, k, 0) = shear.x;
      history(i, k, 1) = shear.y;
      history(i, k, 2) = shear.z;
    }
    return true;
  }
};

}  // namespace kdem
