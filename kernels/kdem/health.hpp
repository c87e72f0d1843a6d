#pragma once
// Signs that a run has gone unstable, found on the device so that checking costs one pass over the
// particles and their neighbour rows: a non-finite position, velocity, spin, force or torque; a
// particle outside the box on a non-periodic axis; and the largest overlap, as a fraction of the
// smaller radius, between two particles or between a particle and an active wall. Each comes with
// the lowest particle index where it occurs, so the host can name it.
#include "kdem/box.hpp"
#include "kdem/neighbor_list.hpp"
#include "kdem/walls.hpp"

namespace kdem {

struct HealthScan {
  int nonfinite = -1;      // lowest index with a non-finite value, -1 if none
  int outside = -1;        // lowest index outside the box on a non-periodic axis, -1 if none
  double pair_overlap = 0.0;  // largest (r_i + r_j - distance) / min(r_i, r_j) over listed pairs
  double wall_overlap = 0.0;  // largest (r_i - distance to the wall) / r_i over wall candidates
};

KOKKOS_INLINE_FUNCTION bool finite3(const Vec3& v) {
  // x - x is 0 for finite x and NaN for inf and NaN: one test for both.
  return (v.x - v.x) == 0.0 && (v.y - v.y) == 0.0 && (v.z - v.z) == 0.0;
}

inline HealthScan scan_health(const Particles& p, const Box& box, const NeighborList& list, const WallView& walls,
                              int nwalls, const WallCandidates& candidates) {
  HealthScan h;
  const int n = p.n;
  auto x = p.x;
  auto v = p.v;
  auto omega = p.omega;
  auto f = p.f;
  auto torque = p.torque;
  auto radius = p.radius;
  const Box b = box;
  int nonfinite = n, outside = n;
  Kokkos::parallel_reduce(
      "kdem::health::finite", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(int i, int& first_bad) {
        const bool ok = finite3(load3(x, i)) && finite3(load3(v, i)) && finite3(load3(omega, i)) &&
                        finite3(load3(f, i)) && finite3(load3(torque, i));
        if (!ok && i < first_bad) first_bad = i;
      },
      Kokkos::Min<int>(nonfinite));
  Kokkos::parallel_reduce(
      "kdem::health::inside", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(int i, int& first_out) {
        const Vec3 xi = load3(x, i);
        const double c[3] = {xi.x, xi.y, xi.z};
        bool out = false;
        for (int a = 0; a < 3; ++a) out = out || (!b.periodic[a] && (c[a] < b.lo[a] || c[a] > b.hi[a]));
        if (out && i < first_out) first_out = i;
      },
      Kokkos::Min<int>(outside));
  h.nonfinite = nonfinite < n ? nonfinite : -1;
  h.outside = outside < n ? outside : -1;

  if (list.neighbors.extent(0) == static_cast<size_t>(n) && n > 0) {
    auto nb = list.neighbors;
    auto count = list.count;
    auto images = list.images;
    double worst = 0.0;
    Kokkos::parallel_reduce(
        "kdem::health::pair_overlap", Kokkos::RangePolicy<ExecSpace>(0, n),
        KOKKOS_LAMBDA(int i, double& m) {
          const Vec3 xi = load3(x, i);
          const double ri = radius(i);
          for (int k = 0; k < count(i); ++k) {
            const int j = nb(i, k);
            const Vec3 d = b.apply_image(xi - load3(x, j), images(i, k));
            const double rj = radius(j);
            const double overlap = (ri + rj - sqrt(dot(d, d))) / (ri < rj ? ri : rj);
            if (overlap > m) m = overlap;
          }
        },
        Kokkos::Max<double>(worst));
    h.pair_overlap = worst;
  }

  if (nwalls > 0 && candidates.count > 0) {
    auto cand = candidates.particles;
    auto wl = walls;
    double worst = 0.0;
    Kokkos::parallel_reduce(
        "kdem::health::wall_overlap", Kokkos::RangePolicy<ExecSpace>(0, candidates.count),
        KOKKOS_LAMBDA(int c, double& m) {
          const int i = cand(c);
          const Vec3 xi = load3(x, i);
          for (int w = 0; w < nwalls; ++w) {
            if (!wl(w).active) continue;
            Vec3 del;
            if (!wall_branch(wl(w), xi, del)) continue;
            const double overlap = (radius(i) - sqrt(dot(del, del))) / radius(i);
            if (overlap > m) m = overlap;
          }
        },
        Kokkos::Max<double>(worst));
    h.wall_overlap = worst;
  }
  return h;
}

}  // namespace kdem
