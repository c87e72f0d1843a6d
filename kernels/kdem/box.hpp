#pragma once
// The simulation box: bounds, periodic axes and the minimum-image convention.
#include "kdem/vec3.hpp"

namespace kdem {

struct Box {
  double lo[3];
  double hi[3];
  bool periodic[3];

  KOKKOS_INLINE_FUNCTION double length(int d) const { return hi[d] - lo[d]; }

  // Nearest periodic image of a separation vector. Valid while every periodic length exceeds twice
  // the neighbour cutoff, which the host checks when it sets up the neighbour list.
  KOKKOS_INLINE_FUNCTION Vec3 minimum_image(Vec3 d) const {
    double* c[3] = {&d.x, &d.y, &d.z};
    for (int a = 0; a < 3; ++a) {
      if (periodic[a]) {
        const double L = hi[a] - lo[a];
        *c[a] -= L * floor(*c[a] / L + 0.5);
      }
    }
    return d;
  }

  // A coordinate mapped into [lo, hi) on a periodic axis (unchanged on the others).
  KOKKOS_INLINE_FUNCTION double wrap(double x, int a) const {
    if (!periodic[a]) return x;
    const double L = hi[a] - lo[a];
    double c = x - lo[a];
    c -= L * floor(c / L);
    if (c >= L) c -= L;  // floor rounding at the upper edge
    return lo[a] + c;
  }
};

}  // namespace kdem
