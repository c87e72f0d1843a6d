#pragma once
// Velocity Verlet for translation and rotation of solid spheres (I = 0.4 m r^2), in the operation
// order of LAMMPS `fix nve/sphere` so that both codes round alike.
#include "kdem/particles.hpp"
#include "kdem/vec3.hpp"

namespace kdem {

constexpr double kSphereInertia = 0.4;

// A half kick of one particle: v and omega by half a step of the current force and torque. A
// functor so both half steps, and the second one fused with the walls (integrate_walls.hpp), kick
// alike.
template <bool Rotation>
struct HalfKick {
  Vec3View v, f, omega, torque;
  ScalarView radius, mass;
  double dtf, dtfrotate;

  HalfKick(const Particles& p, double dt)
      : v(p.v), f(p.f), omega(p.omega), torque(p.torque), radius(p.radius), mass(p.mass), dtf(0.5 * dt),
        dtfrotate(0.5 * dt / kSphereInertia) {}

  KOKKOS_INLINE_FUNCTION void operator()(int i) const {
    const double dtfm = dtf / mass(i);
    for (int a = 0; a < 3; ++a) v(i, a) += dtfm * f(i, a);
    if (Rotation) {
      const double dtirotate = dtfrotate / (radius(i) * radius(i) * mass(i));
      for (int a = 0; a < 3; ++a) omega(i, a) += dtirotate * torque(i, a);
    }
  }
};

// First half kick and drift. Returns the largest squared displacement since x_ref (the positions
// at the last neighbour build), fused in so the rebuild check costs no extra pass over memory.
// With ResetForces, each particle's force then restarts at m g (and, with Rotation, its torque at
// zero), which is where the colored pair sweep starts adding contacts: this saves that sweep its
// own reset pass. The values are those of reset_forces_to_gravity, bit for bit.
template <bool Rotation, bool ResetForces = false>
double initial_integrate(const Particles& p, double dt, const Vec3View& x_ref, const Vec3& gravity = {0.0, 0.0, 0.0}) {
  const HalfKick<Rotation> kick(p, dt);  // kick, then drift: the bits of doing them axis by axis
  auto x = p.x;
  auto v = p.v;
  auto f = p.f;
  auto torque = p.torque;
  auto mass = p.mass;
  const Vec3 g = gravity;
  double max_disp_sq = 0.0;
  Kokkos::parallel_reduce(
      ResetForces ? "kdem::initial_integrate+reset_forces" : "kdem::initial_integrate",
      Kokkos::RangePolicy<ExecSpace>(0, p.n),
      KOKKOS_LAMBDA(int i, double& local_max) {
        kick(i);
        double d2 = 0.0;
        for (int a = 0; a < 3; ++a) {
          x(i, a) += dt * v(i, a);
          const double d = x(i, a) - x_ref(i, a);
          d2 += d * d;
        }
        if (ResetForces) {
          store3(f, i, mass(i) * g);
          if (Rotation) store3(torque, i, {0.0, 0.0, 0.0});
        }
        if (d2 > local_max) local_max = d2;
      },
      Kokkos::Max<double>(max_disp_sq));
  return max_disp_sq;
}

// Second half kick, with the forces at the new positions.
template <bool Rotation>
void final_integrate(const Particles& p, double dt) {
  Kokkos::parallel_for("kdem::final_integrate", Kokkos::RangePolicy<ExecSpace>(0, p.n), HalfKick<Rotation>(p, dt));
}

}  // namespace kdem
