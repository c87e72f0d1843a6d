#pragma once
// Reductions over where the particles are and how large they are, and the periodic re-centring
// that acts on their result. Named kernels (not lambdas inside class members) so that the same code
// runs on every backend: CUDA's extended lambdas may not live in private member functions.
#include "kdem/box.hpp"
#include "kdem/particles.hpp"

namespace kdem {

// Largest radius (0 for no particles).
inline double max_radius(const Particles& p) {
  double rmax = 0.0;
  auto radius = p.radius;
  Kokkos::parallel_reduce(
      "kdem::max_radius", Kokkos::RangePolicy<ExecSpace>(0, p.n),
      KOKKOS_LAMBDA(int i, double& m) { m = radius(i) > m ? radius(i) : m; }, Kokkos::Max<double>(rmax));
  // Over no particles the reduction gives Max's identity, the lowest double: an empty scene has
  // radius 0 (its cells are then sized by the skin alone).
  return p.n > 0 ? rmax : 0.0;
}

// How far the farthest particle is from the box origin along any periodic axis, in box lengths.
inline double max_periodic_drift(const Vec3View& x, int n, const Box& b) {
  double far = 0.0;
  Kokkos::parallel_reduce(
      "kdem::periodic_drift", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(int i, double& m) {
        for (int a = 0; a < 3; ++a)
          if (b.periodic[a]) {
            const double k = fabs((x(i, a) - b.lo[a]) / (b.hi[a] - b.lo[a]));
            m = k > m ? k : m;
          }
      },
      Kokkos::Max<double>(far));
  return far;
}

// Brings every position into the box along its periodic axes (whole box lengths: exact physics).
inline void wrap_periodic(const Vec3View& x, int n, const Box& b) {
  Kokkos::parallel_for(
      "kdem::recenter", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
        for (int a = 0; a < 3; ++a) x(i, a) = b.wrap(x(i, a), a);
      });
}

// Particles with x(i, axis) < level.
inline int count_below(const Vec3View& x, int n, int axis, double level) {
  int below = 0;
  Kokkos::parallel_reduce(
      "kdem::count_below", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(int i, int& s) { s += x(i, axis) < level ? 1 : 0; }, below);
  return below;
}

// Outside the box in x, above it in y, or with a non-finite y: everywhere a particle can leave a
// box that is open only at the bottom (where falling particles are discharged).
KOKKOS_INLINE_FUNCTION bool outside_except_bottom(double x, double y, const Box& b) {
  return x < b.lo[0] || x > b.hi[0] || y > b.hi[1] || !(y == y);
}

// How many particles are outside_except_bottom.
inline int count_outside_except_bottom(const Vec3View& x, int n, const Box& b) {
  int outside = 0;
  Kokkos::parallel_reduce(
      "kdem::count_outside", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(int i, int& s) { s += outside_except_bottom(x(i, 0), x(i, 1), b) ? 1 : 0; }, outside);
  return outside;
}

}  // namespace kdem
