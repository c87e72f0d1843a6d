#pragma once
// Fields of the hopper from bin sums (hopper-study.md §5), in CGS:
// - phi = sum of particle volumes / (samples x bin volume), the bin volume being its part inside
//   the hopper (centre binning: each particle counts wholly in the bin of its centre);
// - v_r, v_theta mass weighted;
// - stress, compressive positive: kinetic part from velocity fluctuations about the bin's mean over
//   the window, sum m v'v' / (samples V), plus contact part sum W / (samples V) with W the
//   per-particle contact virial (each pair's branch x force shared equally by its two particles,
//   wall contacts to their particle: conserving, see kernels/kdem/contact_virial.hpp);
// - strain rate D in polar form by central differences of the binned velocities (one-sided at the
//   edges of the data): D_rr = dv_r/dr, D_tt = (1/r) dv_t/dtheta + v_r/r,
//   D_rt = (dv_t/dr - v_t/r + (1/r) dv_r/dtheta) / 2;
// - gammadot = sqrt((D_rr - D_tt)^2 + 4 D_rt^2), the difference of the in-plane principal strain
//   rates; inertial number I = gammadot d_p sqrt(rho_p / sigma) with sigma = (s_rr + s_tt) / 2;
// - internal friction f = tau / sigma with tau = sqrt((s_tt - s_rr)^2 + 4 s_rt^2) / 2;
// - principal angles gamma = atan2(2 s_rt, s_rr - s_tt) / 2 and gamma_D likewise from D;
// - a_r: mass-weighted mean radial acceleration (total force over mass).
// Bins without particles hold NaN.
#include <string>
#include <vector>

#include "kdem/polar_fields.hpp"

namespace kdem {

struct HopperFields {
  int nr = 0, ntheta = 0;
  std::vector<double> r, theta;  // bin centres [cm], [rad]
  // One value per bin (ir * ntheta + jt).
  std::vector<double> phi, v_r, v_theta, s_rr, s_tt, s_rt, s_kin_rr, s_kin_tt, s_kin_rt, D_rr, D_tt, D_rt,
      gammadot, inertial, friction, gamma, gamma_D, a_r, mass_samples;
  // Names and pointers for writing every field in turn.
  std::vector<std::pair<std::string, const std::vector<double>*>> named() const;
};

// Folds sums about the centreline: bin j and its mirror ntheta-1-j are added, with the quantities
// odd in theta (m v_theta, m v_r v_theta, W_rtheta, F_theta) mirrored in sign. The folded grid has
// ntheta/2 bins over theta in [0, theta_w]. Requires a grid symmetric about theta = 0.
FieldSums fold_about_centreline(const FieldSums& sums, const PolarGrid& grid, PolarGrid& folded);

HopperFields fields_from_sums(const FieldSums& sums, const PolarGrid& grid, double d_p, double rho_p);

}  // namespace kdem
