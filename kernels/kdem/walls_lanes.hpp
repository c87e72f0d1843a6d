#pragma once
// The wall contacts of one chunk of particles with the contact law on SIMD lanes, for the seam on
// CPU backends (SeamBlocks::seam_flat, integrate_joined.hpp). WallContactSum (walls.hpp) evaluates
// the law particle by particle; on the untiled 60k bed (one frictional floor) that law and its loop
// took 5.6 % of a 1000-step run's timer samples (docs/performance.md).
// Here the chunk's touching contacts with each wall are gathered into a batch and the law runs on
// lanes::W of them at a time. Each particle's sums over its walls are made in the order of the walls
// and committed after the last, as WallContactSum does, and the law on lanes gives the scalar law's
// bits, so the forces, torques and wall histories are WallContactSum's
// (tests/test_engine_features.cpp: run() against the kernels one by one, four walls, one bounded
// and one frictionless).
#include "kdem/types.hpp"

#if KDEM_CPU_LANES

#include "kdem/contact_hooke_history_lanes.hpp"
#include "kdem/walls.hpp"

namespace kdem {

// Below these counts the batch costs more than it saves. A chunk with fewer particles within reach
// of a wall takes them through WallContactSum one by one, and a wall with fewer touching contacts in
// the chunk gets the scalar law. Measured (alternating binaries): every chunk batched and every
// batch on lanes, the untiled 60k bed ran 3-4 % faster than with WallContactSum, but a CPU hopper
// replica (4 walls, a few contacts with each per chunk) 1-2 % slower; with these two, the bed
// 1000-step runs 3.48-3.50e7 against 3.33-3.36e7 particle-steps/s (3 rounds) and the hopper
// replica 35.2-35.3 against 35.3-35.5 s (2 rounds, m unchanged). A chunk threshold of 8 lost the
// bed's gain: its chunks hold a column's few floor particles.
constexpr int kWallBatchMinCandidates = 4;
constexpr int kWallLanesMinContacts = 3;

namespace wall_lanes_detail {

// Touching contacts of one wall with some of a chunk's particles: the law's inputs, then (in place
// for the shear) its outputs; `candidate` is the contact's particle's place in the chunk's list.
template <int kCapacity>
struct WallBatch {
  alignas(64) double dx[kCapacity], dy[kCapacity], dz[kCapacity], rsq[kCapacity], radius[kCapacity];
  alignas(64) double vx[kCapacity], vy[kCapacity], vz[kCapacity];  // the particle's velocity
  alignas(64) double wx[kCapacity], wy[kCapacity], wz[kCapacity];  // radius times spin
  alignas(64) double mass[kCapacity];
  alignas(64) double sx[kCapacity], sy[kCapacity], sz[kCapacity];  // shear in, shear out
  alignas(64) double fx[kCapacity], fy[kCapacity], fz[kCapacity];
  alignas(64) double lx[kCapacity], ly[kCapacity], lz[kCapacity];  // torque lever
  int candidate[kCapacity];
  int contacts = 0;
};


// The law for every contact in the batch, padded to whole lanes with copies of the last contact.
template <bool Friction, int kCapacity>
inline void evaluate(WallBatch<kCapacity>& b, const HookeParams& hp, double dt, bool update_history) {
  using namespace lanes;
  const int n = b.contacts;
  const int padded = (n + W - 1) / W * W;
  for (int k = n; k < padded; ++k) {
    double* cols[] = {b.dx, b.dy, b.dz, b.rsq, b.radius, b.vx, b.vy, b.vz,
                      b.wx, b.wy, b.wz, b.mass, b.sx, b.sy, b.sz};
    for (double* c : cols) c[k] = c[n - 1];
  }
  for (int k = 0; k < padded; k += W) {
    const V3 del = {load(b.dx, k), load(b.dy, k), load(b.dz, k)};
    const V3 v = {load(b.vx, k), load(b.vy, k), load(b.vz, k)};
    V3 w_sum = {D{}, D{}, D{}}, shear = {D{}, D{}, D{}};
    if (Friction) {
      w_sum = {load(b.wx, k), load(b.wy, k), load(b.wz, k)};
      shear = {load(b.sx, k), load(b.sy, k), load(b.sz, k)};
    }
    // As WallContactSum: the wall is a partner at rest of infinite mass (m_eff = m_i).
    const ContactForces cf = lanes::hooke_history_contact<Friction>(hp, del, load(b.rsq, k), load(b.radius, k), v,
                                                                    w_sum, load(b.mass, k), dt, update_history, shear);
    lanes::store_results<Friction>(b, k, cf, shear);
  }
}

}  // namespace wall_lanes_detail

// The wall forces and torques of particles [first, end) (at most kChunk of them), added to their f
// and torque, and their wall histories advanced: what sum(i, near_walls(i)) does for each of them
// whose mask is not zero, with the same bits (the scalar law and the law on lanes agree bit for bit,
// tests/test_pair_batched.cpp, so which of them a batch gets changes nothing).
template <bool Friction, int kChunk>
void add_chunk_wall_forces_on_lanes(const WallContactSum<Friction>& sum, const IntView& near_walls, int first,
                                    int end) {
  using namespace wall_lanes_detail;
  constexpr int kCapacity = (kChunk + lanes::W - 1) / lanes::W * lanes::W;
  int candidate[kChunk];  // the chunk's particles within reach of a wall
  int count = 0;
  for (int i = first; i < end; ++i) {
    candidate[count] = i;
    count += near_walls(i) != 0 ? 1 : 0;
  }
  if (count == 0) return;
  if (count < kWallBatchMinCandidates) {
    for (int c = 0; c < count; ++c) sum(candidate[c], near_walls(candidate[c]));
    return;
  }
  Vec3 force[kChunk], lever[kChunk];
  bool touched[kChunk];
  for (int c = 0; c < count; ++c) {
    force[c] = lever[c] = {0.0, 0.0, 0.0};
    touched[c] = false;
  }
  WallBatch<kCapacity> b;
  for (int w = 0; w < sum.nwalls; ++w) {
    const PlaneWall& wall = sum.walls(w);
    b.contacts = 0;
    for (int c = 0; c < count; ++c) {
      const int i = candidate[c];
      if (!(near_walls(i) & (1 << w))) continue;  // out of reach: no contact, no history
      const Vec3 xi = load3(sum.x, i);
      const double ri = sum.radius(i);
      Vec3 del;
      const bool in_front = wall.active && wall_branch(wall, xi, del);
      const double rsq = in_front ? dot(del, del) : 0.0;
      if (!in_front || rsq >= ri * ri) {
        if (Friction)
          for (int a = 0; a < 3; ++a) sum.hist(i, w, a) = 0.0;
        continue;
      }
      const int k = b.contacts++;
      b.candidate[k] = c;
      b.dx[k] = del.x;
      b.dy[k] = del.y;
      b.dz[k] = del.z;
      b.rsq[k] = rsq;
      b.radius[k] = ri;
      const Vec3 vi = load3(sum.v, i);
      b.vx[k] = vi.x;
      b.vy[k] = vi.y;
      b.vz[k] = vi.z;
      b.mass[k] = sum.mass(i);
      if (Friction) {
        const Vec3 w_sum = ri * load3(sum.omega, i);
        b.wx[k] = w_sum.x;
        b.wy[k] = w_sum.y;
        b.wz[k] = w_sum.z;
        b.sx[k] = sum.hist(i, w, 0);
        b.sy[k] = sum.hist(i, w, 1);
        b.sz[k] = sum.hist(i, w, 2);
      }
    }
    if (b.contacts == 0) continue;
    if (b.contacts >= kWallLanesMinContacts) {
      evaluate<Friction>(b, wall.contact, sum.dt, sum.update_history);
    } else {
      for (int k = 0; k < b.contacts; ++k) {
        Vec3 shear = Friction ? Vec3{b.sx[k], b.sy[k], b.sz[k]} : Vec3{0.0, 0.0, 0.0};
        const ContactForce cf = hooke_history_contact<Friction>(
            wall.contact, {b.dx[k], b.dy[k], b.dz[k]}, b.rsq[k], b.radius[k], {b.vx[k], b.vy[k], b.vz[k]},
            Friction ? Vec3{b.wx[k], b.wy[k], b.wz[k]} : Vec3{0.0, 0.0, 0.0}, b.mass[k], sum.dt, sum.update_history,
            shear);
        b.fx[k] = cf.force.x;
        b.fy[k] = cf.force.y;
        b.fz[k] = cf.force.z;
        b.lx[k] = cf.torque_lever.x;
        b.ly[k] = cf.torque_lever.y;
        b.lz[k] = cf.torque_lever.z;
        b.sx[k] = shear.x;
        b.sy[k] = shear.y;
        b.sz[k] = shear.z;
      }
    }
    for (int k = 0; k < b.contacts; ++k) {
      const int c = b.candidate[k];
      force[c] += Vec3{b.fx[k], b.fy[k], b.fz[k]};
      touched[c] = true;
      if (Friction) {
        lever[c] += Vec3{b.lx[k], b.ly[k], b.lz[k]};
        const int i = candidate[c];
        sum.hist(i, w, 0) = b.sx[k];
        sum.hist(i, w, 1) = b.sy[k];
        sum.hist(i, w, 2) = b.sz[k];
      }
    }
  }
  for (int c = 0; c < count; ++c) {
    if (!touched[c]) continue;
    const int i = candidate[c];
    store3(sum.f, i, load3(sum.f, i) + force[c]);
    if (Friction) store3(sum.torque, i, load3(sum.torque, i) - sum.radius(i) * lever[c]);
  }
}

}  // namespace kdem
#endif
