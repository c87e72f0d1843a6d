// The hopper theory of ../shared/docs/hopper-study.md §7; see hopper_theory.hpp for the formulas,
// the argument conventions and when each function returns NaN.
#include "kdem/hopper_theory.hpp"

#include <cmath>
#include <limits>

namespace kdem {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool valid_wall_angle(double theta_w) { return theta_w > 0.0 && theta_w <= 0.5 * M_PI; }

// (1 - exp(-q L)) / q for L = ln(R/r) >= 0, written as L (-expm1(-x) / x) with x = q L so that
// q -> 0 tends to L without a 0/0, and stays accurate for small x where 1 - exp(-x) would cancel.
double bracket_over_exponent(double q, double log_R_over_r) {
  const double x = q * log_R_over_r;
  if (x == 0.0) return log_R_over_r;
  return log_R_over_r * (-std::expm1(-x) / x);
}

// (p + 2) / (p - 1) on the centreline, NaN unless positive and finite.
double centreline_exponent_ratio(const TheoryParams& params) {
  const double p0 = stress_exponent(0.0, params);
  if (!(p0 > 1.0 || p0 < -2.0)) return kNaN;  // also catches NaN
  return (p0 + 2.0) / (p0 - 1.0);
}

}  // namespace

double kappa(double theta_r, const TheoryParams& params) {
  if (!valid_wall_angle(params.theta_w)) return kNaN;
  return params.K * (1.0 - params.alpha * theta_r * theta_r);
}

double flow_amplitude(double theta_r, const TheoryParams& params) {
  if (!valid_wall_angle(params.theta_w)) return kNaN;
  return params.a * (1.0 - params.F * theta_r * theta_r);
}

double stress_exponent(double theta_r, const TheoryParams& params) {
  return kappa(theta_r, params) * (1.0 + params.mu_e / params.theta_w) - 1.0;
}

double sigma_rr(double r, double theta, const TheoryParams& params, bool flowing) {
  if (!valid_wall_angle(params.theta_w)) return kNaN;
  if (!(params.R > 0.0) || !(r > 0.0) || !(r <= params.R)) return kNaN;
  const double theta_r = theta / params.theta_w;
  const double p = stress_exponent(theta_r, params);
  const double A = flowing ? flow_amplitude(theta_r, params) : 0.0;
  const double L = std::log(params.R / r);
  // 1 - (r/R)^q = 1 - exp(-q L): the gravity term has q = p - 1, the inertial term q = p + 2.
  const double gravity = params.phi * std::cos(theta) * r * bracket_over_exponent(p - 1.0, L);
  const double inertia = params.phi * A * A / (r * r) * bracket_over_exponent(p + 2.0, L);
  return gravity - inertia;
}

PolarStress theory_stress(double r, double theta, const TheoryParams& params, bool flowing) {
  const double s_rr = sigma_rr(r, theta, params, flowing);
  const double theta_r = theta / params.theta_w;
  const double s_tt = kappa(theta_r, params) * s_rr;
  return {s_rr, s_tt, -params.mu_e * theta_r * s_tt};
}

double sigma_thetatheta(double r, double theta, const TheoryParams& params, bool flowing) {
  return theory_stress(r, theta, params, flowing).tt;
}

double sigma_rtheta(double r, double theta, const TheoryParams& params, bool flowing) {
  return theory_stress(r, theta, params, flowing).rt;
}

double radial_velocity(double r, double theta, const TheoryParams& params) {
  if (!(r > 0.0) || !valid_wall_angle(params.theta_w)) return kNaN;
  return -flow_amplitude(theta / params.theta_w, params) / r;
}

double internal_friction_of_stress(double s_rr, double s_tt, double s_rt) {
  const double sigma = 0.5 * (s_rr + s_tt);
  if (!(sigma > 0.0)) return kNaN;
  const double tau = 0.5 * std::hypot(s_tt - s_rr, 2.0 * s_rt);
  return tau / sigma;
}

double internal_friction_from_fits(double mu_e, double kappa_value) {
  // The stress-based f with s_rr = 1, s_tt = kappa, s_rt = -mu_e kappa.
  return internal_friction_of_stress(1.0, kappa_value, -mu_e * kappa_value);
}

double internal_friction(double theta_r, const TheoryParams& params) {
  // f is a ratio of stresses, so s_rr = 1 stands for any compressive sigma_rr.
  const double k = kappa(theta_r, params);
  return internal_friction_of_stress(1.0, k, -params.mu_e * theta_r * k);
}

double principal_angle(double t_rr, double t_tt, double t_rt) {
  const double numerator = 2.0 * t_rt, denominator = t_rr - t_tt;
  if (numerator == 0.0 && denominator == 0.0) return kNaN;
  if (std::isnan(numerator) || std::isnan(denominator)) return kNaN;
  const double gamma = 0.5 * std::atan2(numerator, denominator);
  // atan2 returns -pi for (-0, negative): the same axis as +pi/2, kept on the closed end.
  return gamma <= -0.5 * M_PI ? 0.5 * M_PI : gamma;
}

double theory_mass_flow_rate(const TheoryParams& params, double b) {
  if (!valid_wall_angle(params.theta_w) || !(b > 0.0)) return kNaN;
  return 2.0 * params.phi * params.a * b * params.theta_w * (1.0 - params.F / 3.0);
}

double velocity_constant_from_exit_stress(double C, const TheoryParams& params) {
  const double ratio = centreline_exponent_ratio(params);
  if (!(params.r0 > 0.0) || !std::isfinite(ratio)) return kNaN;
  return C * std::sqrt(ratio) * std::pow(params.r0, 1.5);
}

double beverloo_G(const TheoryParams& params, double b) {
  const double ratio = centreline_exponent_ratio(params);
  if (!std::isfinite(ratio) || !(b > 0.0)) return kNaN;
  const double sin_w = std::sin(params.theta_w);
  return params.phi * b * params.theta_w * (1.0 - params.F / 3.0) / (std::sqrt(2.0) * std::pow(sin_w, 1.5)) *
         std::sqrt(ratio);
}

double beverloo_mass_flow_rate(double C, double k, double D, const TheoryParams& params, double b) {
  if (!(D >= k)) return kNaN;
  return C * beverloo_G(params, b) * std::pow(D - k, 1.5);
}

double coefficient_B_F(double mu_w) {
  const double B = 1.0 - mu_w / 3.0;
  return B > 0.0 ? B : kNaN;
}

double predicted_F(double theta_w, double mu_e, double K, double B_F) {
  if (!valid_wall_angle(theta_w) || !(K > 1.0) || !(B_F > 0.0)) return kNaN;
  return 2.0 * theta_w * mu_e / (B_F * (K - 1.0));
}

double coefficient_B_alpha(double mu_w, bool flowing) { return 1.0 + mu_w / (flowing ? 0.6 : 0.9); }

double predicted_alpha(double mu_e, double K, double B_alpha) {
  if (!(K > 1.0)) return kNaN;
  return B_alpha * mu_e * mu_e * K * (K + 1.0) / (K - 1.0);
}

double stress_ratio_K_of_friction(double mu_p, double K_s, double dK, double mu_star) {
  if (!(mu_star > 0.0)) return kNaN;
  return K_s - dK * std::exp(-mu_p / mu_star);
}

double coaxiality_lhs(double theta_r, const TheoryParams& params) {
  if (!valid_wall_angle(params.theta_w)) return kNaN;
  const double one_minus = 1.0 - theta_r * theta_r;
  if (one_minus == 0.0) return kNaN;
  return params.F / (params.theta_w * one_minus);
}

double coaxiality_rhs(double theta_r, const TheoryParams& params) {
  const double k = kappa(theta_r, params);
  if (!(k > 1.0)) return kNaN;
  return params.mu_e * k / (k - 1.0);
}

}  // namespace kdem
