#include "kdem/hopper_fields.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace kdem {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

std::vector<std::pair<std::string, const std::vector<double>*>> HopperFields::named() const {
  return {{"phi", &phi},           {"v_r", &v_r},         {"v_theta", &v_theta},   {"sigma_rr", &s_rr},
          {"sigma_tt", &s_tt},     {"sigma_rt", &s_rt},   {"sigma_kin_rr", &s_kin_rr}, {"sigma_kin_tt", &s_kin_tt},
          {"sigma_kin_rt", &s_kin_rt}, {"D_rr", &D_rr},   {"D_tt", &D_tt},         {"D_rt", &D_rt},
          {"gammadot", &gammadot}, {"inertial_number", &inertial}, {"internal_friction", &friction},
          {"gamma", &gamma},       {"gamma_D", &gamma_D}, {"a_r", &a_r},           {"mass_per_sample", &mass_samples}};
}

FieldSums fold_about_centreline(const FieldSums& sums, const PolarGrid& grid, PolarGrid& folded) {
  const int nt = grid.spec.ntheta;
  if (nt % 2 != 0 || std::fabs(grid.spec.theta_min + grid.theta_max) > 1e-12 ||
      std::fabs(nt * grid.spec.dtheta - 2.0 * grid.theta_max) > 1e-9)
    throw std::invalid_argument("fold: the grid must be symmetric about the centreline with an even bin count");
  folded = grid;
  folded.spec.ntheta = nt / 2;
  folded.spec.theta_min = 0.0;
  folded.volume.assign(static_cast<size_t>(grid.spec.nr) * (nt / 2), 0.0);
  FieldSums out;
  out.samples = sums.samples;
  out.duration = sums.duration;
  out.sums.assign(folded.volume.size() * kFieldQuantities, 0.0);
  const bool odd[kFieldQuantities] = {false, false, false, true, false, false, true,
                                      false, false, true,  false, false, true, false};
  for (int ir = 0; ir < grid.spec.nr; ++ir)
    for (int j = 0; j < nt / 2; ++j) {
      const int right = ir * nt + nt / 2 + j, left = ir * nt + nt / 2 - 1 - j, dst = ir * (nt / 2) + j;
      folded.volume[dst] = grid.volume[right] + grid.volume[left];
      for (int q = 0; q < kFieldQuantities; ++q) {
        const double a = sums.sums[static_cast<size_t>(right) * kFieldQuantities + q];
        const double b = sums.sums[static_cast<size_t>(left) * kFieldQuantities + q];
        out.sums[static_cast<size_t>(dst) * kFieldQuantities + q] = a + (odd[q] ? -b : b);
      }
    }
  return out;
}

HopperFields fields_from_sums(const FieldSums& sums, const PolarGrid& grid, double d_p, double rho_p) {
  HopperFields F;
  F.nr = grid.spec.nr;
  F.ntheta = grid.spec.ntheta;
  const int nb = F.nr * F.ntheta;
  for (int ir = 0; ir < F.nr; ++ir) F.r.push_back(grid.r_center(ir));
  for (int j = 0; j < F.ntheta; ++j) F.theta.push_back(grid.theta_center(j));
  for (auto* v : {&F.phi, &F.v_r, &F.v_theta, &F.s_rr, &F.s_tt, &F.s_rt, &F.s_kin_rr, &F.s_kin_tt, &F.s_kin_rt,
                  &F.D_rr, &F.D_tt, &F.D_rt, &F.gammadot, &F.inertial, &F.friction, &F.gamma, &F.gamma_D, &F.a_r,
                  &F.mass_samples})
    v->assign(nb, kNaN);
  const double n = static_cast<double>(sums.samples);
  if (n <= 0) return F;
  for (int b = 0; b < nb; ++b) {
    const double* s = &sums.sums[static_cast<size_t>(b) * kFieldQuantities];
    const double V = grid.volume[b];
    if (!(V > 0.0)) continue;
    F.phi[b] = s[kQVolume] / (n * V);
    const double M = s[kQMass];
    F.mass_samples[b] = M / n;
    if (!(M > 0.0)) continue;
    F.v_r[b] = s[kQMomR] / M;
    F.v_theta[b] = s[kQMomT] / M;
    F.s_kin_rr[b] = (s[kQMomRR] - s[kQMomR] * s[kQMomR] / M) / (n * V);
    F.s_kin_tt[b] = (s[kQMomTT] - s[kQMomT] * s[kQMomT] / M) / (n * V);
    F.s_kin_rt[b] = (s[kQMomRT] - s[kQMomR] * s[kQMomT] / M) / (n * V);
    F.s_rr[b] = F.s_kin_rr[b] + s[kQVirRR] / (n * V);
    F.s_tt[b] = F.s_kin_tt[b] + s[kQVirTT] / (n * V);
    F.s_rt[b] = F.s_kin_rt[b] + s[kQVirRT] / (n * V);
    F.a_r[b] = s[kQForceR] / M;
    const double sigma = 0.5 * (F.s_rr[b] + F.s_tt[b]);
    const double tau = 0.5 * std::sqrt(std::pow(F.s_tt[b] - F.s_rr[b], 2) + 4.0 * F.s_rt[b] * F.s_rt[b]);
    F.friction[b] = sigma > 0.0 ? tau / sigma : kNaN;
    F.gamma[b] = 0.5 * std::atan2(2.0 * F.s_rt[b], F.s_rr[b] - F.s_tt[b]);
  }
  // Strain rate from the binned velocities: central differences where both neighbours have data,
  // else one-sided, else none.
  auto at = [&](const std::vector<double>& f, int ir, int j) {
    return ir >= 0 && ir < F.nr && j >= 0 && j < F.ntheta ? f[ir * F.ntheta + j] : kNaN;
  };
  auto derivative = [&](const std::vector<double>& f, int ir, int j, bool along_r) {
    const int di = along_r ? 1 : 0, dj = along_r ? 0 : 1;
    const double h = along_r ? grid.spec.dr : grid.spec.dtheta;
    const double fp = at(f, ir + di, j + dj), fm = at(f, ir - di, j - dj), f0 = at(f, ir, j);
    if (std::isfinite(fp) && std::isfinite(fm)) return (fp - fm) / (2.0 * h);
    if (std::isfinite(fp) && std::isfinite(f0)) return (fp - f0) / h;
    if (std::isfinite(fm) && std::isfinite(f0)) return (f0 - fm) / h;
    return kNaN;
  };
  for (int ir = 0; ir < F.nr; ++ir)
    for (int j = 0; j < F.ntheta; ++j) {
      const int b = ir * F.ntheta + j;
      if (!std::isfinite(F.v_r[b])) continue;
      const double r = F.r[ir];
      const double dvr_dr = derivative(F.v_r, ir, j, true), dvt_dr = derivative(F.v_theta, ir, j, true);
      const double dvr_dt = derivative(F.v_r, ir, j, false), dvt_dt = derivative(F.v_theta, ir, j, false);
      F.D_rr[b] = dvr_dr;
      F.D_tt[b] = dvt_dt / r + F.v_r[b] / r;
      F.D_rt[b] = 0.5 * (dvt_dr - F.v_theta[b] / r + dvr_dt / r);
      F.gammadot[b] = std::sqrt(std::pow(F.D_rr[b] - F.D_tt[b], 2) + 4.0 * F.D_rt[b] * F.D_rt[b]);
      F.gamma_D[b] = 0.5 * std::atan2(2.0 * F.D_rt[b], F.D_rr[b] - F.D_tt[b]);
      const double sigma = 0.5 * (F.s_rr[b] + F.s_tt[b]);
      F.inertial[b] = sigma > 0.0 ? F.gammadot[b] * d_p * std::sqrt(rho_p / sigma) : kNaN;
    }
  return F;
}

}  // namespace kdem
