#pragma once
// The contact law of LAMMPS `pair_style gran/hooke/history` (and of `fix wall/gran hooke/history`,
// which is the same law with the wall as the partner of infinite mass), written as one function so
// that particle-particle and particle-wall contacts cannot drift apart.
//
// The arithmetic follows the published model operation by operation (normal spring-dashpot on the
// branch vector, shear displacement accumulated and then projected into the tangent plane, Coulomb
// cap with the history rescaled so that k_t s = -(F_t + m_eff gamma_t v_t)), so that kdem agrees with
// LAMMPS to round-off. Every expression is symmetric under i <-> j (del -> -del, v_rel -> -v_rel,
// shear -> -shear), so the partner's copy of a contact is exactly the negation of ours: a full
// neighbour list then gives equal and opposite forces without atomics.
#include "kdem/vec3.hpp"

namespace kdem {

struct HookeParams {
  double kn;       // normal stiffness [dyn/cm]
  double kt;       // tangential stiffness [dyn/cm]
  double gamma_n;  // normal damping [1/s]
  double gamma_t;  // tangential damping [1/s]
  double mu;       // Coulomb friction coefficient
};

// What a contact gives back: the force on particle i and the vector T with torque_i = -r_i T
// (and torque_j = -r_j T for a particle partner).
struct ContactForce {
  Vec3 force;
  Vec3 torque_lever;
};

// del = x_i - x_partner (the contact point for a wall), rsq = |del|^2 < radsum^2 (in contact).
// v_rel = v_i - v_partner; w_sum = r_i omega_i + r_j omega_j (r_i omega_i for a wall).
// With Friction = false the tangential part is compiled out and `shear` is not touched.
template <bool Friction>
KOKKOS_INLINE_FUNCTION ContactForce hooke_history_contact(const HookeParams& p, const Vec3& del, double rsq,
                                                          double radsum, const Vec3& v_rel, const Vec3& w_sum,
                                                          double meff, double dt, bool update_history,
                                                          Vec3& shear) {
  const double r = sqrt(rsq);
  const double rinv = 1.0 / r;
  const double rsqinv = 1.0 / rsq;

  // Normal spring-dashpot: force along del with magnitude ccel * r.
  const double vnnr = dot(v_rel, del);
  const double damp = meff * p.gamma_n * vnnr * rsqinv;
  const double ccel = p.kn * (radsum - r) * rinv - damp;

  ContactForce out{ccel * del, {0.0, 0.0, 0.0}};
  if (!Friction) return out;

  // Tangential relative velocity of the contact point, rotation included.
  const Vec3 vn = {del.x * vnnr * rsqinv, del.y * vnnr * rsqinv, del.z * vnnr * rsqinv};
  const Vec3 vt = v_rel - vn;
  const Vec3 wr = rinv * w_sum;
  const Vec3 vtr = {vt.x - (del.z * wr.y - del.y * wr.z), vt.y - (del.x * wr.z - del.z * wr.x),
                    vt.z - (del.y * wr.x - del.x * wr.y)};

  // Shear displacement: accumulate, then keep it in the tangent plane as the normal turns.
  if (update_history) shear += dt * vtr;
  // Only whether the history was zero before the projection matters below (|s| != 0 iff s.s != 0),
  // so its length is never taken.
  const bool had_history = dot(shear, shear) != 0.0;
  const double rsht = dot(shear, del) * rsqinv;
  if (update_history) shear -= rsht * del;

  const double damp_t = meff * p.gamma_t;
  Vec3 fs = {-(p.kt * shear.x + damp_t * vtr.x), -(p.kt * shear.y + damp_t * vtr.y),
             -(p.kt * shear.z + damp_t * vtr.z)};

  // Coulomb cap, with the history made consistent with the capped force.
  const double fs_mag = sqrt(dot(fs, fs));
  const double fn_cap = p.mu * fabs(ccel * r);
  if (fs_mag > fn_cap) {
    if (had_history) {
      const double scale = fn_cap / fs_mag;
      const Vec3 damp_shift = {damp_t * vtr.x / p.kt, damp_t * vtr.y / p.kt, damp_t * vtr.z / p.kt};
      shear = {scale * (shear.x + damp_shift.x) - damp_shift.x, scale * (shear.y + damp_shift.y) - damp_shift.y,
               scale * (shear.z + damp_shift.z) - damp_shift.z};
      fs = scale * fs;
    } else {
      fs = {0.0, 0.0, 0.0};
    }
  }

  out.force += fs;
  out.torque_lever = rinv * cross(del, fs);
  return out;
}

}  // namespace kdem
