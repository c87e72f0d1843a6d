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
  // the neighbour cutoff, which the host checks when it sets up the neighbour list. Positions are
  // never wrapped, so the shift can be many box lengths; rounding by truncation keeps this free of
  // libm calls in the innermost loop.
  KOKKOS_INLINE_FUNCTION static double nearest(double d, double L, double inv_L) {
    const double q = d * inv_L;
    const double shift = static_cast<double>(static_cast<long long>(q >= 0.0 ? q + 0.5 : q - 0.5));
    return d - L * shift;
  }
  // 1 / L is loop-invariant where a kernel keeps its Box in a local copy, so the compiler hoists it.
  KOKKOS_INLINE_FUNCTION Vec3 minimum_image(Vec3 d) const {
    if (periodic[0]) d.x = nearest(d.x, hi[0] - lo[0], 1.0 / (hi[0] - lo[0]));
    if (periodic[1]) d.y = nearest(d.y, hi[1] - lo[1], 1.0 / (hi[1] - lo[1]));
    if (periodic[2]) d.z = nearest(d.z, hi[2] - lo[2], 1.0 / (hi[2] - lo[2]));
    return d;
  }

  // Periodic image of a pair, fixed at the neighbour build: positions are never wrapped and move less
  // than half a skin between builds, so the number of box lengths separating the partners' stored
  // coordinates stays what it was at the build. Packed as three signed 10-bit counts.
  static constexpr int kImageLimit = 511;
  static constexpr int kCenterImage = kImageLimit | (kImageLimit << 10) | (kImageLimit << 20);
  KOKKOS_INLINE_FUNCTION static int image_count(double d, double inv_L) {
    const double q = d * inv_L;
    return static_cast<int>(static_cast<long long>(q >= 0.0 ? q + 0.5 : q - 0.5));
  }
  KOKKOS_INLINE_FUNCTION int image_code(const Vec3& d) const {
    int code = 0;
    const double c[3] = {d.x, d.y, d.z};
    for (int a = 0; a < 3; ++a) {
      const int n = periodic[a] ? image_count(c[a], 1.0 / (hi[a] - lo[a])) : 0;
      code |= ((n + kImageLimit) & 1023) << (10 * a);
    }
    return code;
  }
  // d - L n on each periodic axis: the same arithmetic, and so the same bits, as minimum_image.
  // Most pairs are in the same image, where the shift would be +0.0 on every axis: returning d as
  // it is gives the same bits, without the decode and the box's lengths (the CPU sweep 6-9 %
  // faster on the 63k bed, 2-5 % on the 3k bed, docs/performance.md).
  KOKKOS_INLINE_FUNCTION Vec3 apply_image(Vec3 d, int code) const {
    if (code == kCenterImage) return d;
    if (periodic[0]) d.x -= (hi[0] - lo[0]) * static_cast<double>((code & 1023) - kImageLimit);
    if (periodic[1]) d.y -= (hi[1] - lo[1]) * static_cast<double>(((code >> 10) & 1023) - kImageLimit);
    if (periodic[2]) d.z -= (hi[2] - lo[2]) * static_cast<double>(((code >> 20) & 1023) - kImageLimit);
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
