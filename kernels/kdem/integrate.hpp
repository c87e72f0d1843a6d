#pragma once
// Velocity Verlet for translation and rotation of solid spheres (I = 0.4 m r^2), in the operation
// order of LAMMPS `fix nve/sphere` so that both codes round alike.
#include "kdem/particles.hpp"

namespace kdem {

constexpr double kSphereInertia = 0.4;

// First half kick and drift. Returns the largest squared displacement since x_ref (the positions
// at the last neighbour build), fused in so the rebuild check costs no extra pass over memory.
template <bool Rotation>
double initial_integrate(const Particles& p, double dt, const Vec3View& x_ref) {
  auto x = p.x;
  auto v = p.v;
  auto f = p.f;
  auto omega = p.omega;
  auto torque = p.torque;
  auto radius = p.radius;
  auto mass = p.mass;
  const double dtf = 0.5 * dt;
  const double dtfrotate = dtf / kSphereInertia;
  double max_disp_sq = 0.0;
  Kokkos::parallel_reduce(
      "kdem::initial_integrate", Kokkos::RangePolicy<ExecSpace>(0, p.n),
      KOKKOS_LAMBDA(int i, double& local_max) {
        const double dtfm = dtf / mass(i);
        double d2 = 0.0;
        for (int a = 0; a < 3; ++a) {
          v(i, a) += dtfm * f(i, a);
          x(i, a) += dt * v(i, a);
          const double d = x(i, a) - x_ref(i, a);
          d2 += d * d;
        }
        if (Rotation) {
          const double dtirotate = dtfrotate / (radius(i) * radius(i) * mass(i));
          for (int a = 0; a < 3; ++a) omega(i, a) += dtirotate * torque(i, a);
        }
        if (d2 > local_max) local_max = d2;
      },
      Kokkos::Max<double>(max_disp_sq));
  return max_disp_sq;
}

// Second half kick, with the forces at the new positions.
template <bool Rotation>
void final_integrate(const Particles& p, double dt) {
  auto v = p.v;
  auto f = p.f;
  auto omega = p.omega;
  auto torque = p.torque;
  auto radius = p.radius;
  auto mass = p.mass;
  const double dtf = 0.5 * dt;
  const double dtfrotate = dtf / kSphereInertia;
  Kokkos::parallel_for(
      "kdem::final_integrate", Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        const double dtfm = dtf / mass(i);
        for (int a = 0; a < 3; ++a) v(i, a) += dtfm * f(i, a);
        if (Rotation) {
          const double dtirotate = dtfrotate / (radius(i) * radius(i) * mass(i));
          for (int a = 0; a < 3; ++a) omega(i, a) += dtirotate * torque(i, a);
        }
      });
}

}  // namespace kdem
