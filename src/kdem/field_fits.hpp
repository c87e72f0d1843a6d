#pragma once
// The scaling fits of ../shared/docs/hopper-study.md §6 on binned fields: the velocity profile
// v_r = -v_r0 (1 - F theta_r^2) with v_r0 = a / r, and the stress ratios
// sigma_rtheta / sigma_thetatheta = -mu_e theta_r and sigma_thetatheta / sigma_rr = K (1 - alpha theta_r^2).
// Dimensionless units (§1); theta_r = theta / theta_w.
//
// Error rule, shared by every fit here (weighted_line):
//  - Known errors: if every point's se is finite and > 0, points get weights 1/se^2 and the
//    covariance is (X^T W X)^-1, multiplied by the reduced chi^2 = chi^2 / dof when that exceeds 1
//    (scatter larger than the stated errors is not hidden; smaller scatter does not shrink them).
//  - Unknown errors: if any se is <= 0 or NaN (or the se list is empty) the fit is unweighted and
//    the covariance is s^2 (X^T X)^-1 with s^2 = RSS / dof from the residual scatter; it needs
//    dof >= 1 for errors (with dof = 0 the values come back and the errors are NaN).
// Too few points, or x values that cannot separate the parameters, give NaN values, not a throw.
// Points with a non-finite r, theta_r or value are dropped before fitting.
#include <limits>
#include <vector>

namespace kdem {

// One bin of a field: its radius, reduced angle, mean value and the standard error of the mean
// (se <= 0 or NaN: unknown).
struct FieldPoint {
  double r, theta_r, value, se;
};

struct FitValue {
  double value = std::numeric_limits<double>::quiet_NaN();
  double se = std::numeric_limits<double>::quiet_NaN();
};

// y = intercept + slope x by weighted least squares (error rule above). through_origin fixes the
// intercept at 0 (then intercept = intercept_se = covariance = 0). covariance is cov(intercept, slope);
// chi2 is sum w residual^2 (weighted) or the residual sum of squares (unweighted); dof = points - parameters.
struct LinearFit {
  double intercept = std::numeric_limits<double>::quiet_NaN();
  double slope = std::numeric_limits<double>::quiet_NaN();
  double intercept_se = std::numeric_limits<double>::quiet_NaN();
  double slope_se = std::numeric_limits<double>::quiet_NaN();
  double covariance = std::numeric_limits<double>::quiet_NaN();
  double chi2 = std::numeric_limits<double>::quiet_NaN();
  int dof = 0;
  int points = 0;
  bool weighted = false;
  double error_scale = 1.0;  // factor applied to the covariance: reduced chi^2 (> 1) or 1
};
// x, y, se of equal length (se may also be empty: unknown errors). Non-finite (x, y) pairs are dropped.
LinearFit weighted_line(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& se,
                        bool through_origin);

// The profile fit at one radius: v_r = -v_r0 (1 - F theta_r^2).
struct RadiusVelocityFit {
  double r = std::numeric_limits<double>::quiet_NaN();
  FitValue v_r0, F;
  int points = 0;
  bool in_range = false;  // r in [r_lo, r_hi] and the fit succeeded: used for a and F
};

struct VelocityFit {
  FitValue a;  // from v_r0(r) = a / r over the radii in range
  FitValue F;  // weighted mean of F(r) over the radii in range
  std::vector<RadiusVelocityFit> per_radius;  // every radius with >= min_points_per_radius points, by increasing r
  double r_lo = std::numeric_limits<double>::quiet_NaN();
  double r_hi = std::numeric_limits<double>::quiet_NaN();
  int radii_used = 0;
  int points_used = 0;  // bins behind the radii used
};
// Points are grouped by r (equal to a relative 1e-9, as bins of one grid are); at each radius with at
// least min_points_per_radius points (at least 2) v_r is fitted linearly in theta_r^2: intercept -v_r0,
// slope v_r0 F, F = -slope / intercept with its error from the covariance. Over the radii in
// [r_lo, r_hi]: a by a fit of v_r0 against 1/r through the origin, weighted by the errors of v_r0(r),
// and F as the weighted mean of F(r) (both under the error rule above). The weights of the F mean are
// the radii's errors of F propagated at the pooled a and F rather than at their own estimates, which
// would correlate the weights with the noise in F(r) and bias the mean; per_radius reports each
// radius's own error. The caller leaves out bins near the walls and the top of the bed.
VelocityFit fit_velocity(const std::vector<FieldPoint>& v_r, double r_lo, double r_hi, int min_points_per_radius = 3);

struct StressRatioFit {
  FitValue mu_e;   // sigma_rtheta / sigma_thetatheta = -mu_e theta_r
  FitValue K;      // sigma_thetatheta / sigma_rr = K (1 - alpha theta_r^2)
  FitValue alpha;  // alpha = -slope / K, error propagated with the slope-intercept covariance
  LinearFit shear_line;   // rt_over_tt against theta_r, through the origin (slope -mu_e)
  LinearFit normal_line;  // tt_over_rr against theta_r^2 (intercept K, slope -K alpha)
  double r_lo = std::numeric_limits<double>::quiet_NaN();
  double r_hi = std::numeric_limits<double>::quiet_NaN();
  int shear_points = 0;
  int normal_points = 0;
};
// Uses the points whose r lies in [r_lo, r_hi]. For the spec's bulk (r - r0) in (20, 80), pass
// r_lo = r0 + 20, r_hi = r0 + 80 with r the radius from the apex.
StressRatioFit fit_stress_ratios(const std::vector<FieldPoint>& rt_over_tt, const std::vector<FieldPoint>& tt_over_rr,
                                 double r_lo, double r_hi);

}  // namespace kdem
