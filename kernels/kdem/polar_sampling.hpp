#pragma once
// Per-particle contributions to coarse-grained fields on a cylindrical (r, theta) grid about the
// hopper apex (../shared/docs/hopper-study.md §5), computed on the device on sampling steps only.
// theta is measured from the vertical centreline towards +x; e_r = (sin theta, cos theta) and
// e_theta = (cos theta, -sin theta) in the x-y plane. Each particle counts in the bin of its centre.
// accumulate_bins then sums the rows per bin on the device in particle-index order, which keeps the
// fields bitwise independent of the thread count (a scatter would need floating-point atomics, whose
// order is arbitrary).
#include "kdem/contact_virial.hpp"
#include "kdem/group_sort.hpp"
#include "kdem/particles.hpp"

namespace kdem {

struct PolarGridSpec {
  double dr = 0.2;           // [cm]
  double dtheta = 0.0;       // [rad]
  double theta_min = 0.0;    // [rad], the left wall: -theta_w
  int nr = 0, ntheta = 0;    // bins r in [i dr, (i+1) dr), theta in [theta_min + j dtheta, ...)
  double y_min = 0.0;        // only particles above this plane (the exit) count
};

// The quantities summed per bin and sample.
enum FieldQuantity : int {
  kQVolume = 0,   // particle volume
  kQMass,         // m
  kQMomR,         // m v_r
  kQMomT,         // m v_theta
  kQMomRR,        // m v_r v_r
  kQMomTT,        // m v_theta v_theta
  kQMomRT,        // m v_r v_theta
  kQVirRR,        // W_rr (contact virial, compressive positive)
  kQVirTT,        // W_thetatheta
  kQVirRT,        // (W_rtheta + W_thetar) / 2
  kQVirZZ,        // W_zz
  kQForceR,       // m a_r = F_r (total force, gravity included)
  kQForceT,       // m a_theta
  kQCount,        // number of particles
  kFieldQuantities
};

using FieldRowView = Kokkos::View<double* [kFieldQuantities], MemSpace>;

// bin(i) = ir * ntheta + jt, or -1 for a particle outside the grid or below y_min.
inline void polar_contributions(const Particles& p, const VirialView& W, const PolarGridSpec& grid,
                                const IntView& bin, const FieldRowView& rows) {
  auto x = p.x;
  auto v = p.v;
  auto f = p.f;
  auto radius = p.radius;
  auto mass = p.mass;
  const PolarGridSpec g = grid;
  const bool has_virial = W.extent(0) == static_cast<size_t>(p.n);
  Kokkos::parallel_for(
      "kdem::polar_contributions", Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        const double px = x(i, 0), py = x(i, 1);
        const double r = sqrt(px * px + py * py);
        const double th = atan2(px, py);
        const int ir = static_cast<int>(floor(r / g.dr));
        const int jt = static_cast<int>(floor((th - g.theta_min) / g.dtheta));
        const bool inside = py > g.y_min && ir >= 0 && ir < g.nr && jt >= 0 && jt < g.ntheta;
        bin(i) = inside ? ir * g.ntheta + jt : -1;
        const double s = r > 0.0 ? px / r : 0.0, c = r > 0.0 ? py / r : 1.0;
        const double vr = v(i, 0) * s + v(i, 1) * c, vt = v(i, 0) * c - v(i, 1) * s;
        const double m = mass(i);
        const double ri = radius(i);
        rows(i, kQVolume) = 4.0 / 3.0 * M_PI * ri * ri * ri;
        rows(i, kQMass) = m;
        rows(i, kQMomR) = m * vr;
        rows(i, kQMomT) = m * vt;
        rows(i, kQMomRR) = m * vr * vr;
        rows(i, kQMomTT) = m * vt * vt;
        rows(i, kQMomRT) = m * vr * vt;
        double wrr = 0, wtt = 0, wrt = 0, wzz = 0;
        if (has_virial) {
          // Rotate W (xx, xy, yx, yy) into the polar frame at the particle: e_r = (s, c), e_t = (c, -s).
          const double xx = W(i, 0), xy = W(i, 1), yx = W(i, 2), yy = W(i, 3);
          wrr = s * s * xx + s * c * (xy + yx) + c * c * yy;
          wtt = c * c * xx - s * c * (xy + yx) + s * s * yy;
          const double w_rt = s * c * xx - s * s * xy + c * c * yx - s * c * yy;  // e_r . W . e_t
          const double w_tr = s * c * xx + c * c * xy - s * s * yx - s * c * yy;  // e_t . W . e_r
          wrt = 0.5 * (w_rt + w_tr);
          wzz = W(i, 4);
        }
        rows(i, kQVirRR) = wrr;
        rows(i, kQVirTT) = wtt;
        rows(i, kQVirRT) = wrt;
        rows(i, kQVirZZ) = wzz;
        rows(i, kQForceR) = f(i, 0) * s + f(i, 1) * c;
        rows(i, kQForceT) = f(i, 0) * c - f(i, 1) * s;
        rows(i, kQCount) = 1.0;
      });
}

}  // namespace kdem

namespace kdem {

using BinSumView = Kokkos::View<double* [kFieldQuantities], MemSpace>;

// Scratch for sorting particles by bin (reused between samples).
struct BinSortScratch {
  IntView start, cursor, sorted;
};

// Adds one sample's rows into acc (bins x quantities) on the device without floating-point
// atomics: particles are grouped by bin with a counting sort (integer atomics only), each bin's
// members are put in the order of `order_key` (the particle ids), and each bin sums its own members
// in that order. The result is therefore bitwise independent of the thread count, of the backend's
// scheduling and of the particles' order in memory.
inline void accumulate_bins(const IntView& bin, const FieldRowView& rows, int nbins, BinSortScratch& s,
                            const BinSumView& acc, const IntView& order_key) {
  const int n = static_cast<int>(bin.extent(0));
  if (static_cast<int>(s.start.extent(0)) != nbins + 1) {
    s.start = IntView("bin_start", nbins + 1);
    s.cursor = IntView("bin_cursor", nbins);
  }
  if (static_cast<int>(s.sorted.extent(0)) < n) s.sorted = IntView("bin_sorted", n);
  Kokkos::deep_copy(s.cursor, 0);
  auto start = s.start;
  auto cursor = s.cursor;
  auto sorted = s.sorted;
  Kokkos::parallel_for(
      "kdem::fields::count", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
        if (bin(i) >= 0) Kokkos::atomic_add(&cursor(bin(i)), 1);
      });
  Kokkos::parallel_scan(
      "kdem::fields::scan", Kokkos::RangePolicy<ExecSpace>(0, nbins + 1),
      KOKKOS_LAMBDA(int b, int& running, bool final) {
        const int c = b < nbins ? cursor(b) : 0;
        if (final) start(b) = running;
        running += c;
      });
  Kokkos::deep_copy(s.cursor, 0);
  Kokkos::parallel_for(
      "kdem::fields::fill", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
        const int b = bin(i);
        if (b < 0) return;
        sorted(start(b) + Kokkos::atomic_fetch_add(&cursor(b), 1)) = i;
      });
  Kokkos::parallel_for(
      "kdem::fields::sum", Kokkos::RangePolicy<ExecSpace>(0, nbins), KOKKOS_LAMBDA(int b) {
        const int first = start(b), last = start(b + 1);
        sort_group(sorted, first, last, ByKey{order_key});
        for (int q = 0; q < kFieldQuantities; ++q) {
          double sum = 0.0;
          for (int a = first; a < last; ++a) sum += rows(sorted(a), q);
          acc(b, q) += sum;
        }
      });
}

}  // namespace kdem
