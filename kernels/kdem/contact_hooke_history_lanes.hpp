#pragma once
// hooke_history_contact (contact_hooke_history.hpp) on W contacts at once, for the CPU pair sweep.
// Every lane computes the scalar law's expressions in the scalar law's order, so each lane's result
// has the scalar law's bits (tests/test_pair_batched.cpp checks this over all of its branches);
// a change to one of the two laws must be made in both. Lanes whose contact is open compute
// garbage that the caller drops.
#include "kdem/contact_hooke_history.hpp"
#include "kdem/lanes.hpp"

namespace kdem::lanes {

struct ContactForces {
  V3 force;
  V3 torque_lever;
};

// As hooke_history_contact, lane by lane.
template <bool Friction>
inline ContactForces hooke_history_contact(const HookeParams& p, const V3& del, D rsq, D radsum, const V3& v_rel,
                                           const V3& w_sum, D meff, double dt, bool update_history, V3& shear) {
  const D r = lanes::sqrt(rsq);
  const D rinv = 1.0 / r;
  const D rsqinv = 1.0 / rsq;

  const D vnnr = dot(v_rel, del);
  const D damp = meff * p.gamma_n * vnnr * rsqinv;
  const D ccel = p.kn * (radsum - r) * rinv - damp;

  ContactForces out{ccel * del, {D{}, D{}, D{}}};
  if (!Friction) return out;

  const V3 vn = {del.x * vnnr * rsqinv, del.y * vnnr * rsqinv, del.z * vnnr * rsqinv};
  const V3 vt = v_rel - vn;
  const V3 wr = rinv * w_sum;
  const V3 vtr = {vt.x - (del.z * wr.y - del.y * wr.z), vt.y - (del.x * wr.z - del.z * wr.x),
                  vt.z - (del.y * wr.x - del.x * wr.y)};

  V3& s = shear;
  if (update_history) s = s + broadcast(dt) * vtr;
  const Mask had_history = not_equal(dot(s, s), D{});
  const D rsht = dot(s, del) * rsqinv;
  if (update_history) s = s - rsht * del;

  const D damp_t = meff * p.gamma_t;
  V3 fs = {-(p.kt * s.x + damp_t * vtr.x), -(p.kt * s.y + damp_t * vtr.y), -(p.kt * s.z + damp_t * vtr.z)};

  const D fs_mag = lanes::sqrt(dot(fs, fs));
  const D fn_cap = p.mu * lanes::abs(ccel * r);
  const Mask sliding = greater(fs_mag, fn_cap);
  // The cap is computed on every lane and kept where a lane slides: a branch on whether any of the W
  // lanes slides mispredicted often enough to cost 5-7 % of the frictional sweep (docs/performance.md).
  const D scale = fn_cap / fs_mag;
  const V3 damp_shift = {damp_t * vtr.x / p.kt, damp_t * vtr.y / p.kt, damp_t * vtr.z / p.kt};
  const V3 capped = {scale * (s.x + damp_shift.x) - damp_shift.x, scale * (s.y + damp_shift.y) - damp_shift.y,
                     scale * (s.z + damp_shift.z) - damp_shift.z};
  s = select(both(sliding, had_history), capped, s);
  const V3 zero = {D{}, D{}, D{}};
  fs = select(sliding, select(had_history, scale * fs, zero), fs);

  out.force = out.force + fs;
  out.torque_lever = rinv * cross(del, fs);
  return out;
}

// The law's results for lanes [k, k + W) into a batch's columns fx, fy, fz (force), and with
// friction lx, ly, lz (torque lever) and sx, sy, sz (the advanced shear).
template <bool Friction, class Batch>
inline void store_results(Batch& b, int k, const ContactForces& cf, const V3& shear) {
  store(b.fx, k, cf.force.x);
  store(b.fy, k, cf.force.y);
  store(b.fz, k, cf.force.z);
  if (Friction) {
    store(b.lx, k, cf.torque_lever.x);
    store(b.ly, k, cf.torque_lever.y);
    store(b.lz, k, cf.torque_lever.z);
    store(b.sx, k, shear.x);
    store(b.sy, k, shear.y);
    store(b.sz, k, shear.z);
  }
}

}  // namespace kdem::lanes
