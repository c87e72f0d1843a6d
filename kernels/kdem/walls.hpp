#pragma once
// Plane walls: half-spaces of any orientation, optionally bounded to a strip so that a hopper side
// wall ends at the orifice. Contacts use the particle contact law with the wall as a partner of
// infinite mass (m_eff = m_i), with per-particle, per-wall history.
#include "kdem/contact_hooke_history.hpp"
#include "kdem/particles.hpp"

namespace kdem {

struct PlaneWall {
  Vec3 point;      // a point on the plane
  Vec3 normal;     // unit normal, pointing into the region where particles live
  int bounded;     // 1: the wall is the strip point + s * along with s in [s_lo, s_hi]
  Vec3 along;      // unit in-plane direction of the bound (perpendicular to normal)
  double s_lo, s_hi;
  HookeParams contact;  // same spring-dashpot as particles, with the wall's own friction
  int active;      // a closed gate is active, an open one is not
};

// Branch vector from the nearest wall point to x, and whether x can touch the wall. The face is
// one-sided: behind it there is no contact (as a LAMMPS plane region). A bounded strip is a plate
// of zero thickness, so past either end the nearest point is the edge line, reachable from both
// sides (a particle passing just under a hopper wall's lower edge still meets the edge).
KOKKOS_INLINE_FUNCTION bool wall_branch(const PlaneWall& w, const Vec3& x, Vec3& del) {
  const Vec3 rel = x - w.point;
  const double h = dot(rel, w.normal);
  double beyond = 0.0;
  if (w.bounded) {
    const double s = dot(rel, w.along);
    beyond = s < w.s_lo ? s - w.s_lo : (s > w.s_hi ? s - w.s_hi : 0.0);
  }
  if (h <= 0.0 && beyond == 0.0) return false;
  del = h * w.normal;
  if (beyond != 0.0) del += beyond * w.along;
  return true;
}

using WallView = Kokkos::View<PlaneWall*, MemSpace>;

// The particles that may touch an active wall before the next neighbour build: within radius + skin
// of it (either side) now, since nothing moves more than half a skin between builds. `masks` holds,
// by particle index, a bit per wall within reach (at most 32 walls), 0 for everyone else: they have
// no wall contact and zero wall history.
struct WallCandidates {
  IntView particles;  // the candidates' indices, ascending
  IntView masks;      // per particle, not per candidate: passes over all particles read it directly
  int count = 0;
};

inline void find_wall_candidates(const Particles& p, const WallView& walls, int nwalls, double skin,
                                 WallCandidates& out) {
  auto x = p.x;
  auto radius = p.radius;
  auto wl = walls;
  IntView mask("wall_mask", p.n);
  Kokkos::parallel_for(
      "kdem::wall_candidates::mask", Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        const Vec3 xi = load3(x, i);
        const double reach = radius(i) + skin;
        int m = 0;
        for (int w = 0; w < nwalls; ++w) {
          const PlaneWall& wall = wl(w);
          if (!wall.active) continue;
          PlaneWall front = wall;  // distance from either side of the wall
          if (dot(xi - wall.point, wall.normal) < 0.0) front.normal = -wall.normal;
          Vec3 del;
          if (wall_branch(front, xi, del) ? dot(del, del) < reach * reach : true) m |= 1 << w;
        }
        mask(i) = m;
      });
  int count = 0;
  Kokkos::parallel_reduce(
      "kdem::wall_candidates::count", Kokkos::RangePolicy<ExecSpace>(0, p.n),
      KOKKOS_LAMBDA(int i, int& c) { c += mask(i) != 0 ? 1 : 0; }, count);
  out.count = count;
  out.masks = mask;
  out.particles = IntView("wall_candidates", count);
  auto cand = out.particles;
  Kokkos::parallel_scan(
      "kdem::wall_candidates::fill", Kokkos::RangePolicy<ExecSpace>(0, p.n),
      KOKKOS_LAMBDA(int i, int& running, bool final) {
        if (mask(i) != 0) {
          if (final) cand(running) = i;
          running += 1;
        }
      });
}

// The wall forces and torques on one particle, added to its f and torque, from the walls in its
// candidate mask; wall_history is (n, nwalls, 3), empty when no wall has friction. A functor so the
// wall pass and the second half step fused with it (integrate_walls.hpp) share one contact loop.
template <bool Friction>
struct WallContactSum {
  Vec3View x, v, omega, f, torque;
  ScalarView radius, mass;
  HistoryView hist;
  WallView walls;
  int nwalls;
  double dt;
  bool update_history;

  WallContactSum(const Particles& p, const WallView& w, int nw, const HistoryView& wall_history, double step,
                 bool update)
      : x(p.x), v(p.v), omega(p.omega), f(p.f), torque(p.torque), radius(p.radius), mass(p.mass),
        hist(wall_history), walls(w), nwalls(nw), dt(step), update_history(update) {}

  KOKKOS_INLINE_FUNCTION void operator()(int i, int near) const {
    const Vec3 xi = load3(x, i);
    const double ri = radius(i);
    Vec3 fi = {0.0, 0.0, 0.0};
    Vec3 lever = {0.0, 0.0, 0.0};
    bool touched = false;
    for (int w = 0; w < nwalls; ++w) {
      if (!(near & (1 << w))) continue;  // out of reach: no contact, no history
      const PlaneWall& wall = walls(w);
      Vec3 del;
      const bool in_front = wall.active && wall_branch(wall, xi, del);
      const double rsq = in_front ? dot(del, del) : 0.0;
      if (!in_front || rsq >= ri * ri) {
        if (Friction)
          for (int a = 0; a < 3; ++a) hist(i, w, a) = 0.0;
        continue;
      }
      Vec3 shear = {0.0, 0.0, 0.0};
      Vec3 w_sum = {0.0, 0.0, 0.0};
      if (Friction) {
        shear = {hist(i, w, 0), hist(i, w, 1), hist(i, w, 2)};
        w_sum = ri * load3(omega, i);
      }
      const ContactForce cf = hooke_history_contact<Friction>(wall.contact, del, rsq, ri, load3(v, i), w_sum, mass(i),
                                                              dt, update_history, shear);
      fi += cf.force;
      touched = true;
      if (Friction) {
        lever += cf.torque_lever;
        hist(i, w, 0) = shear.x;
        hist(i, w, 1) = shear.y;
        hist(i, w, 2) = shear.z;
      }
    }
    if (touched) {
      store3(f, i, load3(f, i) + fi);
      if (Friction) store3(torque, i, load3(torque, i) - ri * lever);
    }
  }
};

// Adds wall forces and torques for the candidates.
template <bool Friction>
void add_wall_forces(const Particles& p, const WallView& walls, int nwalls, const WallCandidates& candidates,
                     const HistoryView& wall_history, double dt, bool update_history) {
  const WallContactSum<Friction> sum(p, walls, nwalls, wall_history, dt, update_history);
  auto cand = candidates.particles;
  auto near_walls = candidates.masks;
  Kokkos::parallel_for(
      Friction ? "kdem::wall_forces<friction>" : "kdem::wall_forces<frictionless>",
      Kokkos::RangePolicy<ExecSpace>(0, candidates.count), KOKKOS_LAMBDA(int c) {
        const int i = cand(c);
        sum(i, near_walls(i));
      });
}

}  // namespace kdem
