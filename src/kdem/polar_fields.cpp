#include "kdem/polar_fields.hpp"

#include <cmath>
#include <stdexcept>

#include "kdem/simulation.hpp"

namespace kdem {

PolarGrid PolarGrid::for_hopper(const HopperGeometry& g, double dr, double dtheta) {
  if (!(dr > 0.0) || !(dtheta > 0.0)) throw std::invalid_argument("polar grid: dr and dtheta must be > 0");
  PolarGrid grid;
  grid.thickness = g.thickness;
  grid.theta_max = g.theta_w;
  PolarGridSpec& s = grid.spec;
  s.dr = dr;
  s.dtheta = dtheta;
  s.theta_min = -g.theta_w;
  s.nr = static_cast<int>(std::ceil(g.r_top / dr - 1e-9));
  s.ntheta = static_cast<int>(std::ceil(2.0 * g.theta_w / dtheta - 1e-9));
  s.y_min = g.y_exit;
  // Bin area inside the hopper: per sub-angle, the radial span above the exit plane
  // (r cos theta > y_exit) within the bin; midpoint rule over 256 sub-angles per bin.
  grid.volume.assign(grid.bins(), 0.0);
  const int sub = 256;
  for (int jt = 0; jt < s.ntheta; ++jt) {
    const double t0 = s.theta_min + jt * dtheta, t1 = std::min(t0 + dtheta, g.theta_w);
    const double h = (t1 - t0) / sub;
    for (int ir = 0; ir < s.nr; ++ir) {
      const double r_lo = ir * dr, r_hi = (ir + 1) * dr;
      double area = 0.0;
      for (int k = 0; k < sub; ++k) {
        const double th = t0 + (k + 0.5) * h;
        const double r_start = std::max(r_lo, g.y_exit / std::cos(th));
        if (r_hi > r_start) area += 0.5 * (r_hi * r_hi - r_start * r_start) * h;
      }
      grid.volume[ir * s.ntheta + jt] = area * g.thickness;
    }
  }
  return grid;
}

double PolarGrid::theta_center(int jt) const {
  const double t0 = spec.theta_min + jt * spec.dtheta;
  return 0.5 * (t0 + std::min(t0 + spec.dtheta, theta_max));
}

FieldAccumulator::FieldAccumulator(const PolarGrid& grid) : grid_(grid), acc_("field_sums", grid.bins()) {}

const FieldSums& FieldAccumulator::sums() {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), acc_);
  sums_.sums.assign(static_cast<size_t>(grid_.bins()) * kFieldQuantities, 0.0);
  for (int b = 0; b < grid_.bins(); ++b)
    for (int q = 0; q < kFieldQuantities; ++q) sums_.sums[static_cast<size_t>(b) * kFieldQuantities + q] = h(b, q);
  sums_.samples = samples_;
  return sums_;
}

void FieldAccumulator::restore(const FieldSums& saved) {
  const size_t expected = static_cast<size_t>(grid_.bins()) * kFieldQuantities;
  if (saved.sums.size() != expected)
    throw std::invalid_argument("field sums to restore hold " + std::to_string(saved.sums.size()) + " values, " +
                                std::to_string(expected) + " expected for this grid");
  auto h = Kokkos::create_mirror_view(acc_);
  for (int b = 0; b < grid_.bins(); ++b)
    for (int q = 0; q < kFieldQuantities; ++q) h(b, q) = saved.sums[static_cast<size_t>(b) * kFieldQuantities + q];
  Kokkos::deep_copy(acc_, h);
  samples_ = saved.samples;
}

void FieldAccumulator::sample(Simulation& sim) {
  const int n = sim.particles().n;
  if (static_cast<int>(W_.extent(0)) != n) W_ = VirialView("field_virial", n);
  sim.contact_virial(W_);
  sample(sim.particles(), W_);
}

void FieldAccumulator::sample(const Particles& p, const VirialView& W) {
  if (static_cast<int>(bin_.extent(0)) != p.n) {
    bin_ = IntView("field_bin", p.n);
    rows_ = FieldRowView("field_rows", p.n);
  }
  polar_contributions(p, W, grid_.spec, bin_, rows_);
  accumulate_bins(bin_, rows_, grid_.bins(), scratch_, acc_, p.id);
  ++samples_;
}

}  // namespace kdem
