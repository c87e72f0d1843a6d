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
    return d - L * static_cast<double>(rounded(d * inv_L));
  }
  // q rounded half away from zero, by truncation. q + copysign(0.5, q) is q + 0.5 or q - 0.5 by q's
  // sign, as a branch on q >= 0 would pick (for q = -0.0 both truncate to 0), without the branch,
  // which the neighbour build's candidates, half of them on either side, mispredicted often.
  KOKKOS_INLINE_FUNCTION static long long rounded(double q) {
    return static_cast<long long>(q + copysign(0.5, q));
  }
  KOKKOS_INLINE_FUNCTION Vec3 minimum_image(Vec3 d) const { return images().minimum_image(d); }

  // Periodic image of a pair, fixed at the neighbour build: positions are never wrapped and move less
  // than half a skin between builds, so the number of box lengths separating the partners' stored
  // coordinates stays what it was at the build. Packed as three signed 10-bit counts.
  static constexpr int kImageLimit = 511;
  static constexpr int kCenterImage = kImageLimit | (kImageLimit << 10) | (kImageLimit << 20);
  KOKKOS_INLINE_FUNCTION static int image_count(double d, double inv_L) { return static_cast<int>(rounded(d * inv_L)); }
  KOKKOS_INLINE_FUNCTION int image_code(const Vec3& d) const { return images().image_code(d); }

  // The periodic lengths and their inverses, computed once for a loop over many separations (the
  // neighbour build's candidates). Where the loop stores into views, the compiler cannot tell that
  // those stores leave a captured Box alone, and it recomputed 1 / L, a division, for every
  // candidate; held in a local, they stay in registers. The same arithmetic as before, so the same
  // bits.
  struct Images {
    double L[3], inv_L[3];
    bool periodic[3];
    KOKKOS_INLINE_FUNCTION Vec3 minimum_image(Vec3 d) const {
      if (periodic[0]) d.x = nearest(d.x, L[0], inv_L[0]);
      if (periodic[1]) d.y = nearest(d.y, L[1], inv_L[1]);
      if (periodic[2]) d.z = nearest(d.z, L[2], inv_L[2]);
      return d;
    }
    KOKKOS_INLINE_FUNCTION int image_code(const Vec3& d) const {
      int code = 0;
      const double c[3] = {d.x, d.y, d.z};
      for (int a = 0; a < 3; ++a) {
        const int n = periodic[a] ? image_count(c[a], inv_L[a]) : 0;
        code |= ((n + kImageLimit) & 1023) << (10 * a);
      }
      return code;
    }
  };
  KOKKOS_INLINE_FUNCTION Images images() const {
    Images m;
    for (int a = 0; a < 3; ++a) {
      m.L[a] = hi[a] - lo[a];
      m.inv_L[a] = 1.0 / (hi[a] - lo[a]);
      m.periodic[a] = periodic[a];
    }
    return m;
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
