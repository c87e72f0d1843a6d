// The scaling fits of ../shared/docs/hopper-study.md §6; the error rule is stated in field_fits.hpp.
#include "kdem/field_fits.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iterator>

namespace kdem {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool finite_point(const FieldPoint& p) {
  return std::isfinite(p.r) && std::isfinite(p.theta_r) && std::isfinite(p.value);
}

bool known_error(double se) { return std::isfinite(se) && se > 0.0; }

// F = -c1 / c0 from the line y = c0 + c1 x, with the variance g^T Cov g, g = (c1 / c0^2, -1 / c0).
FitValue ratio_of_coefficients(double c0, double c1, double var0, double var1, double cov01) {
  FitValue out;
  if (!(c0 != 0.0) || !std::isfinite(c0) || !std::isfinite(c1)) return out;
  out.value = -c1 / c0;
  const double g0 = c1 / (c0 * c0), g1 = -1.0 / c0;
  const double var = g0 * g0 * var0 + g1 * g1 * var1 + 2.0 * g0 * g1 * cov01;
  out.se = var >= 0.0 ? std::sqrt(var) : kNaN;
  return out;
}

}  // namespace

LinearFit weighted_line(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& se,
                        bool through_origin) {
  LinearFit fit;
  if (x.size() != y.size() || (!se.empty() && se.size() != x.size())) return fit;
  std::vector<size_t> kept;
  for (size_t i = 0; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i])) kept.push_back(i);
  const int n = static_cast<int>(kept.size());
  const int k = through_origin ? 1 : 2;
  fit.points = n;
  if (n < k) return fit;
  fit.dof = n - k;
  fit.weighted = !se.empty() && std::all_of(kept.begin(), kept.end(), [&](size_t i) { return known_error(se[i]); });

  // Rows scaled by 1/se make the weighted problem an ordinary one: min |A beta - b|^2.
  Eigen::MatrixXd A(n, k);
  Eigen::VectorXd b(n);
  for (int row = 0; row < n; ++row) {
    const size_t i = kept[row];
    const double s = fit.weighted ? 1.0 / se[i] : 1.0;
    if (!through_origin) A(row, 0) = s;
    A(row, k - 1) = s * x[i];
    b(row) = s * y[i];
  }
  // Column-pivoting QR both solves stably and tells when the x values cannot separate intercept
  // and slope (all x equal, or all x zero through the origin).
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < k) return fit;
  const Eigen::VectorXd beta = qr.solve(b);
  fit.chi2 = (A * beta - b).squaredNorm();

  // (A^T A)^-1 = P R^-1 R^-T P^T from A P = Q R, without squaring the condition number.
  const Eigen::MatrixXd R = qr.matrixR().topLeftCorner(k, k).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd R_inv = R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(k, k));
  Eigen::MatrixXd cov = qr.colsPermutation() * (R_inv * R_inv.transpose()) * qr.colsPermutation().transpose();
  if (fit.weighted) {
    const double reduced = fit.dof > 0 ? fit.chi2 / fit.dof : 0.0;
    fit.error_scale = std::max(1.0, reduced);
  } else {
    fit.error_scale = fit.dof > 0 ? fit.chi2 / fit.dof : kNaN;
  }
  cov *= fit.error_scale;

  if (through_origin) {
    fit.intercept = fit.intercept_se = fit.covariance = 0.0;
    fit.slope = beta(0);
    fit.slope_se = std::sqrt(cov(0, 0));
  } else {
    fit.intercept = beta(0);
    fit.slope = beta(1);
    fit.intercept_se = std::sqrt(cov(0, 0));
    fit.slope_se = std::sqrt(cov(1, 1));
    fit.covariance = cov(0, 1);
  }
  return fit;
}

VelocityFit fit_velocity(const std::vector<FieldPoint>& v_r, double r_lo, double r_hi, int min_points_per_radius) {
  VelocityFit fit;
  fit.r_lo = r_lo;
  fit.r_hi = r_hi;
  const size_t min_points = static_cast<size_t>(std::max(2, min_points_per_radius));  // a line needs two

  std::vector<FieldPoint> points;
  std::copy_if(v_r.begin(), v_r.end(), std::back_inserter(points), finite_point);
  std::stable_sort(points.begin(), points.end(), [](const FieldPoint& p, const FieldPoint& q) { return p.r < q.r; });

  std::vector<double> inverse_r, v_r0, v_r0_se, F, F_se;
  std::vector<LinearFit> lines;  // the profile fits of the radii used
  for (size_t first = 0; first < points.size();) {
    // One radius: the run of points whose r matches the first one's to round-off.
    const double r = points[first].r;
    const double tolerance = 1e-9 * std::max(1.0, std::fabs(r));
    size_t end = first;
    while (end < points.size() && points[end].r - r <= tolerance) ++end;
    if (end - first >= min_points) {
      std::vector<double> x, y, se;
      for (size_t i = first; i < end; ++i) {
        x.push_back(points[i].theta_r * points[i].theta_r);
        y.push_back(points[i].value);
        se.push_back(points[i].se);
      }
      const LinearFit line = weighted_line(x, y, se, false);
      RadiusVelocityFit at;
      at.r = r;
      at.points = static_cast<int>(end - first);
      at.v_r0 = {-line.intercept, line.intercept_se};
      at.F = ratio_of_coefficients(line.intercept, line.slope, line.intercept_se * line.intercept_se,
                                   line.slope_se * line.slope_se, line.covariance);
      at.in_range = r >= r_lo && r <= r_hi && std::isfinite(at.v_r0.value) && std::isfinite(at.F.value);
      if (at.in_range) {
        inverse_r.push_back(1.0 / r);
        v_r0.push_back(at.v_r0.value);
        v_r0_se.push_back(at.v_r0.se);
        F.push_back(at.F.value);
        F_se.push_back(at.F.se);
        lines.push_back(line);
        ++fit.radii_used;
        fit.points_used += at.points;
      }
      fit.per_radius.push_back(at);
    }
    first = end;
  }

  // v_r0 = a / r: a line through the origin in 1/r.
  const LinearFit a_line = weighted_line(inverse_r, v_r0, v_r0_se, true);
  fit.a = {a_line.slope, a_line.slope_se};

  // F(r) ~ const: a weighted mean, i.e. the same fit against x = 1. The error of F(r) depends on
  // the radius's own F(r) and v_r0(r), so weights 1/se^2 taken from it move with the noise in F(r)
  // and bias the mean (by about 0.1 se on synthetic fields). The weights are therefore the radii's
  // errors propagated at the pooled constants (intercept -a/r, slope a F / r, with F from a first
  // pass), which depend only on each radius's covariance.
  const std::vector<double> ones(F.size(), 1.0);
  const LinearFit first_pass = weighted_line(ones, F, F_se, true);
  std::vector<double> F_se_pooled;
  for (size_t i = 0; i < F.size(); ++i) {
    const LinearFit& line = lines[i];
    const double c0 = -fit.a.value * inverse_r[i], c1 = fit.a.value * first_pass.slope * inverse_r[i];
    F_se_pooled.push_back(ratio_of_coefficients(c0, c1, line.intercept_se * line.intercept_se,
                                                line.slope_se * line.slope_se, line.covariance)
                              .se);
  }
  const LinearFit F_line = weighted_line(ones, F, F_se_pooled, true);
  fit.F = {F_line.slope, F_line.slope_se};
  return fit;
}

StressRatioFit fit_stress_ratios(const std::vector<FieldPoint>& rt_over_tt, const std::vector<FieldPoint>& tt_over_rr,
                                 double r_lo, double r_hi) {
  StressRatioFit fit;
  fit.r_lo = r_lo;
  fit.r_hi = r_hi;
  auto columns = [&](const std::vector<FieldPoint>& points, bool squared, std::vector<double>& x,
                     std::vector<double>& y, std::vector<double>& se) {
    for (const FieldPoint& p : points) {
      if (!finite_point(p) || p.r < r_lo || p.r > r_hi) continue;
      x.push_back(squared ? p.theta_r * p.theta_r : p.theta_r);
      y.push_back(p.value);
      se.push_back(p.se);
    }
  };

  std::vector<double> x, y, se;
  columns(rt_over_tt, false, x, y, se);
  fit.shear_points = static_cast<int>(x.size());
  fit.shear_line = weighted_line(x, y, se, true);
  fit.mu_e = {-fit.shear_line.slope, fit.shear_line.slope_se};

  x.clear(), y.clear(), se.clear();
  columns(tt_over_rr, true, x, y, se);
  fit.normal_points = static_cast<int>(x.size());
  const LinearFit& line = fit.normal_line = weighted_line(x, y, se, false);
  fit.K = {line.intercept, line.intercept_se};
  // alpha = -slope / K is the same ratio as F = -slope / intercept.
  fit.alpha = ratio_of_coefficients(line.intercept, line.slope, line.intercept_se * line.intercept_se,
                                    line.slope_se * line.slope_se, line.covariance);
  return fit;
}

}  // namespace kdem
