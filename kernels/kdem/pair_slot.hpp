#pragma once
// One slot of a particle's neighbour row, evaluated: the part both pair kernels share. It loads the
// partner, applies the pair's stored image and, in contact, runs the contact law with the pair's
// shear history, which the kernel loads and stores (each kernel keeps it its own way).
#include "kdem/box.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/particles.hpp"

namespace kdem {

// The evaluating particle's own data, loaded once per row.
struct RowOwner {
  Vec3 x, v, w;  // w = r omega (zero without friction)
  double r, m;
};

struct PairSlotEvaluator {
  Vec3View x, v, omega;
  ScalarView radius, mass;
  Box box;
  HookeParams contact;
  double dt;
  bool update_history;

  PairSlotEvaluator(const Particles& p, const Box& b, const HookeParams& c, double step, bool update)
      : x(p.x), v(p.v), omega(p.omega), radius(p.radius), mass(p.mass), box(b), contact(c), dt(step),
        update_history(update) {}

  template <bool Friction>
  KOKKOS_INLINE_FUNCTION RowOwner owner(int i) const {
    const double r = radius(i);
    return {load3(x, i), load3(v, i), Friction ? r * load3(omega, i) : Vec3{0.0, 0.0, 0.0}, r, mass(i)};
  }

  // The pair of i (data in o) and j, with the stored periodic image, and the pair's shear in i's
  // orientation (advanced in place
  // when update_history). Returns false for an open contact, whose history the caller deletes;
  // otherwise fills the force on i and the torque lever (torque = -r lever on both members).
  template <bool Friction>
  KOKKOS_INLINE_FUNCTION bool evaluate(const RowOwner& o, int j, int image, Vec3& shear, ContactForce& out) const {
    const Vec3 del = box.apply_image(o.x - load3(x, j), image);
    const double rsq = dot(del, del);
    const double rj = radius(j);
    const double radsum = o.r + rj;
    if (rsq >= radsum * radsum) return false;
    const double mj = mass(j);
    const double meff = o.m * mj / (o.m + mj);
    const Vec3 w_sum = Friction ? o.w + rj * load3(omega, j) : Vec3{0.0, 0.0, 0.0};
    out = hooke_history_contact<Friction>(contact, del, rsq, radsum, o.v - load3(v, j), w_sum, meff, dt,
                                          update_history, shear);
    return true;
  }

  static KOKKOS_INLINE_FUNCTION bool nonzero(const Vec3& a) { return a.x != 0.0 || a.y != 0.0 || a.z != 0.0; }
};

}  // namespace kdem
