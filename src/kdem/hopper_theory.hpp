#pragma once
// The hopper theory of ../shared/docs/hopper-study.md §7 (host side): the stress and velocity
// fields of the wedge, the internal friction and principal axes they imply, the theoretical mass
// flow rate and its Beverloo form, and the relations between the fitted constants of §6.
//
// Units: everything is dimensionless as in the paper (§1): lengths in d_p, stresses in
// rho_p g d_p, velocities in sqrt(g d_p), mass flow rates in rho_p g^(1/2) d_p^(5/2). Angles are
// in radians, measured from the centreline; theta_r = theta / theta_w.
//
// Argument convention: the fields (sigma_*, radial_velocity) take the polar angle `theta` itself,
// because g' = cos theta needs it; the coefficient profiles (kappa, A, p, internal_friction,
// coaxiality_*) take the reduced angle `theta_r`.
//
// Undefined inputs: no function throws or divides by zero. Wherever a formula is undefined or
// meaningless for the inputs (theta_w outside (0, pi/2], r outside (0, R], K <= 1 in the parameter
// relations, a mean stress <= 0 in the friction, an isotropic stress in the principal angle, ...)
// the result is a quiet NaN; each function's comment says when.

namespace kdem {

// The constants of one case. K, alpha, mu_e come from the stress-ratio fits, a, F from the
// velocity fit (§6); phi is the solid fraction, theta_w the wall angle from the vertical, R the
// free-surface radius, r0 the exit radius, mu_w the wall friction coefficient.
struct TheoryParams {
  double K, alpha, mu_e, a, F, phi, theta_w, R, r0, mu_w;
};

// kappa(theta_r) = K (1 - alpha theta_r^2) = sigma_thetatheta / sigma_rr.
// NaN if theta_w is outside (0, pi/2] (common to everything below that takes TheoryParams).
double kappa(double theta_r, const TheoryParams& params);

// A(theta_r) = a (1 - F theta_r^2), so that v_r = -A / r.
double flow_amplitude(double theta_r, const TheoryParams& params);

// p(theta_r) = kappa (1 + mu_e / theta_w) - 1, the exponent of the radial stress profile.
double stress_exponent(double theta_r, const TheoryParams& params);

// sigma_rr(r, theta) = phi g' r / (p - 1) [1 - (r/R)^(p-1)] - phi A^2 / ((p + 2) r^2) [1 - (r/R)^(p+2)]
// with g' = cos theta, compressive positive. The static bed (flowing = false) has A = 0.
// Each bracket over its exponent q is evaluated as ln(R/r) (1 - exp(-q ln(R/r))) / (q ln(R/r)) with
// expm1, so p -> 1 (first term -> phi g' r ln(R/r)) and p -> -2 are smooth and exact in the limit.
// NaN for r outside (0, R] (no bed there) or R <= 0.
double sigma_rr(double r, double theta, const TheoryParams& params, bool flowing);
// sigma_thetatheta = kappa sigma_rr.
double sigma_thetatheta(double r, double theta, const TheoryParams& params, bool flowing);
// sigma_rtheta = -mu_e theta_r sigma_thetatheta (odd in theta).
double sigma_rtheta(double r, double theta, const TheoryParams& params, bool flowing);

// The three components together (one evaluation of sigma_rr).
struct PolarStress {
  double rr, tt, rt;
};
PolarStress theory_stress(double r, double theta, const TheoryParams& params, bool flowing);

// v_r = -A(theta_r) / r (flowing bed; the static bed is at rest). NaN for r <= 0.
double radial_velocity(double r, double theta, const TheoryParams& params);

// Internal friction f = tau / sigma of a polar stress (§5): tau = sqrt((s_tt - s_rr)^2 + 4 s_rt^2) / 2,
// sigma = (s_rr + s_tt) / 2. NaN if sigma <= 0 (no compressive mean stress, f meaningless).
double internal_friction_of_stress(double s_rr, double s_tt, double s_rt);

// The spec's "internal friction from the fits" (§7), f = sqrt((kappa - 1)^2 + 4 mu_e^2 kappa^2) / (kappa + 1),
// taken literally: pass kappa = K for the paper's single (centreline-kappa) value, or kappa(theta_r).
// As written it is the stress-based f with |theta_r| = 1 in the shear term; for the friction at any
// other theta_r pass mu_e theta_r as `mu_e` (then it equals internal_friction(theta_r, params)).
// NaN if kappa <= -1 (mean stress not compressive).
double internal_friction_from_fits(double mu_e, double kappa);

// f at theta_r from the theory stresses: with s_tt = kappa s_rr and s_rt = -mu_e theta_r kappa s_rr,
// f = sqrt((kappa - 1)^2 + 4 (mu_e theta_r kappa)^2) / (kappa + 1), independent of r and of the size
// of sigma_rr (taken compressive). NaN if kappa <= -1.
double internal_friction(double theta_r, const TheoryParams& params);

// Angle gamma from the r direction to the axis of the larger principal value of a symmetric 2x2
// polar tensor (stress, compressive positive: the major principal stress; or strain rate D):
// gamma = atan2(2 t_rt, t_rr - t_tt) / 2, which solves tan 2 gamma = 2 t_rt / (t_rr - t_tt) and
// picks the major axis. Range (-pi/2, pi/2] (an axis has no sign; -pi/2 is returned as pi/2).
// NaN for an isotropic tensor (t_rt = 0 and t_rr = t_tt: every direction is principal).
double principal_angle(double t_rr, double t_tt, double t_rt);

// Theoretical mass flow rate of the whole layer of thickness b: m_th = 2 phi a b theta_w (1 - F/3).
// NaN if b <= 0.
double theory_mass_flow_rate(const TheoryParams& params, double b);

// Velocity constant from the exit-stress condition: a = C ((p0 + 2)/(p0 - 1))^(1/2) r0^(3/2), with p0 = p(0)
// on the centreline. NaN if (p0 + 2)/(p0 - 1) is not positive and finite (p0 in [-2, 1]) or r0 <= 0.
double velocity_constant_from_exit_stress(double C, const TheoryParams& params);

// G = phi b theta_w (1 - F/3) / (sqrt(2) (sin theta_w)^(3/2)) ((p0 + 2)/(p0 - 1))^(1/2), so that with
// r0 = D / (2 sin theta_w) the two results above combine into m_th = C G D^(3/2).
// NaN under the same conditions as velocity_constant_from_exit_stress, or b <= 0.
double beverloo_G(const TheoryParams& params, double b);

// Beverloo form m_th = C G (D - k)^(3/2) for orifice width D (params.r0 is not used: D sets the exit).
// NaN if D < k, or where G is NaN.
double beverloo_mass_flow_rate(double C, double k, double D, const TheoryParams& params, double b);

// Parameter relations (§7), to compare with the fitted constants. The B coefficients are separate
// functions so that a caller can test another interpretation.
//   B_F = 1 - mu_w / 3. NaN if B_F <= 0.
double coefficient_B_F(double mu_w);
//   F = 2 theta_w mu_e / (B_F (K - 1)). NaN if K <= 1, B_F <= 0 or theta_w outside (0, pi/2].
double predicted_F(double theta_w, double mu_e, double K, double B_F);
//   B_alpha = 1 + mu_w / 0.6 (flowing) or 1 + mu_w / 0.9 (static). *Interpretation*: the spec's
//   "1 + mu_w/0.6 (flowing) or 0.9 (static)" is read as the divisor changing with the bed.
double coefficient_B_alpha(double mu_w, bool flowing);
//   alpha = B_alpha mu_e^2 K (K + 1) / (K - 1). NaN if K <= 1.
double predicted_alpha(double mu_e, double K, double B_alpha);
//   K(mu_p) = K_s - dK exp(-mu_p / mu_star). NaN if mu_star <= 0.
double stress_ratio_K_of_friction(double mu_p, double K_s, double dK, double mu_star);

// Coaxiality of stress and strain rate: F / (theta_w (1 - theta_r^2)) = mu_e kappa / (kappa - 1).
// Left side from the velocity fit; NaN at |theta_r| = 1.
double coaxiality_lhs(double theta_r, const TheoryParams& params);
// Right side from the stress fits; NaN if kappa(theta_r) <= 1.
double coaxiality_rhs(double theta_r, const TheoryParams& params);

}  // namespace kdem
