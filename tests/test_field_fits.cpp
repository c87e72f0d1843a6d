// The scaling fits of ../shared/docs/hopper-study.md §6 (kdem/field_fits.hpp): hand-worked lines,
// exact recovery from noiseless fields, and pull statistics over many noisy synthetic fields.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "kdem/field_fits.hpp"
#include "kdem/random.hpp"

using namespace kdem;

namespace {

// Standard normal deviates by Box-Muller from the project's fixed-stream generator.
class NormalSource {
 public:
  explicit NormalSource(uint64_t seed) : rng_(seed) {}
  double next() {
    const double u1 = 1.0 - rng_.uniform();  // (0, 1]: log stays finite
    const double u2 = rng_.uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  Rng rng_;
};

struct PullSummary {
  double mean = 0, rms = 0;
};
PullSummary summarize(const std::vector<double>& pulls) {
  PullSummary s;
  for (double p : pulls) s.mean += p;
  s.mean /= pulls.size();
  for (double p : pulls) s.rms += p * p;
  s.rms = std::sqrt(s.rms / pulls.size());
  return s;
}

void check_pulls(const std::vector<double>& pulls, const char* what) {
  const PullSummary s = summarize(pulls);
  INFO(what << ": pull mean " << s.mean << ", rms " << s.rms << " over " << pulls.size() << " samples");
  CHECK(std::fabs(s.mean) < 3.0 / std::sqrt(static_cast<double>(pulls.size())));
  CHECK(std::fabs(s.rms - 1.0) < 0.15);
}

// Folded bins of 1/n degree in a 15-degree wedge, leaving out the 2 degrees by the wall:
// theta_r = (j + 1/2) / (15 n), j < 13 n.
std::vector<double> folded_theta_r(int bins_per_degree = 1) {
  std::vector<double> t;
  for (int j = 0; j < 13 * bins_per_degree; ++j) t.push_back((j + 0.5) / (15.0 * bins_per_degree));
  return t;
}

// v_r = -a/r (1 - F theta_r^2) + noise on radii 30, 32, ..., 90; se = noise when known, else 0.
std::vector<FieldPoint> velocity_field(double a, double F, double noise, bool known_se, NormalSource* normal,
                                       int bins_per_degree = 1) {
  std::vector<FieldPoint> points;
  for (int i = 0; i <= 30; ++i) {
    const double r = 30.0 + 2.0 * i;
    for (double t : folded_theta_r(bins_per_degree)) {
      const double v = -a / r * (1.0 - F * t * t) + (normal ? noise * normal->next() : 0.0);
      points.push_back({r, t, v, known_se ? noise : 0.0});
    }
  }
  return points;
}

// Signed bins across the wedge, theta_r = (j + 1/2 - 15)/15, on radii 30, 32, ..., 110; bins
// outside r in [40, 100] carry values far off the law, which the fit must not see.
struct RatioFields {
  std::vector<FieldPoint> rt_over_tt, tt_over_rr;
};
RatioFields ratio_fields(double mu_e, double K, double alpha, double noise, bool known_se, NormalSource* normal) {
  RatioFields f;
  for (int i = 0; i <= 40; ++i) {
    const double r = 30.0 + 2.0 * i;
    const bool bulk = r >= 40.0 && r <= 100.0;
    for (int j = 0; j < 30; ++j) {
      const double t = (j + 0.5 - 15.0) / 15.0;
      const double shear = bulk ? -mu_e * t : 5.0;
      const double normal_ratio = bulk ? K * (1.0 - alpha * t * t) : -3.0;
      const double se = known_se ? noise : std::nan("");
      f.rt_over_tt.push_back({r, t, shear + (normal ? noise * normal->next() : 0.0), se});
      f.tt_over_rr.push_back({r, t, normal_ratio + (normal ? noise * normal->next() : 0.0), se});
    }
  }
  return f;
}

}  // namespace

TEST_CASE("fits: a weighted line worked by hand", "[fits]") {
  // x = 0, 1, 2; y = 0, 1, 3. Centred: xbar = 1, ybar = 4/3, Sxx = 2, Sxy = 3: slope 3/2,
  // intercept -1/6; residuals 1/6, -1/3, 1/6: RSS = 1/6.
  const std::vector<double> x = {0, 1, 2}, y = {0, 1, 3};
  SECTION("unknown errors: s^2 = RSS / dof = 1/6") {
    const LinearFit f = weighted_line(x, y, {}, false);
    CHECK_FALSE(f.weighted);
    CHECK(f.slope == Approx(1.5).epsilon(1e-14));
    CHECK(f.intercept == Approx(-1.0 / 6.0).epsilon(1e-14));
    CHECK(f.chi2 == Approx(1.0 / 6.0).epsilon(1e-13));
    CHECK(f.dof == 1);
    CHECK(f.points == 3);
    CHECK(f.slope_se * f.slope_se == Approx(1.0 / 12.0).epsilon(1e-13));                 // s^2 / Sxx
    CHECK(f.intercept_se * f.intercept_se == Approx(5.0 / 36.0).epsilon(1e-13));         // s^2 (1/n + xbar^2/Sxx)
    CHECK(f.covariance == Approx(-1.0 / 12.0).epsilon(1e-13));                          // -xbar s^2 / Sxx
    // se <= 0 or NaN anywhere also means unknown.
    const LinearFit g = weighted_line(x, y, {1.0, 0.0, 1.0}, false);
    CHECK_FALSE(g.weighted);
    CHECK(g.slope_se == Approx(f.slope_se).epsilon(1e-13));
    CHECK_FALSE(weighted_line(x, y, {1.0, std::nan(""), 1.0}, false).weighted);
  }
  SECTION("known errors, scatter below them: covariance from the weights alone") {
    const LinearFit f = weighted_line(x, y, {1.0, 1.0, 1.0}, false);
    CHECK(f.weighted);
    CHECK(f.chi2 == Approx(1.0 / 6.0).epsilon(1e-13));
    CHECK(f.error_scale == 1.0);
    CHECK(f.slope_se * f.slope_se == Approx(0.5).epsilon(1e-13));  // 1 / Sxx
  }
  SECTION("known errors, scatter above them: scaled by the reduced chi^2") {
    const LinearFit f = weighted_line(x, y, {0.1, 0.1, 0.1}, false);
    CHECK(f.chi2 == Approx(100.0 / 6.0).epsilon(1e-12));
    CHECK(f.error_scale == Approx(100.0 / 6.0).epsilon(1e-12));
    CHECK(f.slope_se * f.slope_se == Approx(0.01 / 2.0 * 100.0 / 6.0).epsilon(1e-12));
  }
  SECTION("weights move the line towards the precise points") {
    // The first two points exact to 1e-6: the line runs through (0, 0) and (1, 1).
    const LinearFit f = weighted_line(x, y, {1e-6, 1e-6, 1.0}, false);
    CHECK(f.slope == Approx(1.0).epsilon(1e-9));
    CHECK(std::fabs(f.intercept) < 1e-9);
  }
  SECTION("through the origin: slope Sxy / Sxx about 0") {
    const LinearFit f = weighted_line(x, y, {}, true);
    CHECK(f.slope == Approx(7.0 / 5.0).epsilon(1e-14));  // (0 + 1 + 6) / (0 + 1 + 4)
    CHECK(f.intercept == 0.0);
    CHECK(f.intercept_se == 0.0);
    CHECK(f.dof == 2);
    // RSS = 0 + (1 - 1.4)^2 + (3 - 2.8)^2 = 0.2; s^2 = 0.1; var = 0.1 / 5.
    CHECK(f.slope_se * f.slope_se == Approx(0.02).epsilon(1e-13));
  }
}

TEST_CASE("fits: degenerate inputs give NaN, not a crash", "[fits]") {
  CHECK(std::isnan(weighted_line({}, {}, {}, true).slope));
  CHECK(std::isnan(weighted_line({1.0}, {2.0}, {}, false).slope));                // one point, two parameters
  CHECK(std::isnan(weighted_line({1.0, 1.0, 1.0}, {1.0, 2.0, 3.0}, {}, false).slope));  // x cannot separate them
  CHECK(std::isnan(weighted_line({0.0, 0.0}, {1.0, 2.0}, {}, true).slope));
  CHECK(std::isnan(weighted_line({1.0, 2.0}, {1.0}, {}, false).slope));           // lengths differ
  CHECK(std::isnan(weighted_line({1.0, 2.0}, {1.0, 2.0}, {1.0}, false).slope));
  // Non-finite points are dropped, not propagated.
  const LinearFit dropped = weighted_line({0.0, 1.0, std::nan(""), 2.0}, {1.0, 3.0, 4.0, 5.0}, {}, false);
  CHECK(dropped.points == 3);
  CHECK(dropped.slope == Approx(2.0).epsilon(1e-14));
  // Exactly determined without known errors: the values, but no errors.
  const LinearFit two = weighted_line({0.0, 1.0}, {1.0, 3.0}, {}, false);
  CHECK(two.slope == Approx(2.0).epsilon(1e-14));
  CHECK(std::isnan(two.slope_se));
  // ... with known errors the errors follow from them.
  CHECK(weighted_line({0.0, 1.0}, {1.0, 3.0}, {0.1, 0.1}, false).slope_se == Approx(0.1 * std::sqrt(2.0)).epsilon(1e-13));

  // Too few points per radius, or none in range.
  std::vector<FieldPoint> sparse;
  for (double r : {40.0, 50.0, 60.0})
    for (double t : {0.1, 0.5}) sparse.push_back({r, t, -1.0 / r, 0.0});
  const VelocityFit v = fit_velocity(sparse, 0.0, 100.0);
  CHECK(v.per_radius.empty());
  CHECK(std::isnan(v.a.value));
  CHECK(std::isnan(v.F.value));
  CHECK(v.radii_used == 0);
  CHECK(std::isnan(fit_velocity({}, 0.0, 100.0).a.value));
  const VelocityFit out_of_range = fit_velocity(velocity_field(20.0, 0.4, 0.0, false, nullptr), 200.0, 300.0);
  CHECK(std::isnan(out_of_range.a.value));
  CHECK(out_of_range.per_radius.size() == 31);

  const StressRatioFit s = fit_stress_ratios({}, {{50.0, 0.3, 1.7, 0.0}}, 40.0, 100.0);
  CHECK(std::isnan(s.mu_e.value));
  CHECK(std::isnan(s.K.value));
  CHECK(std::isnan(s.alpha.value));
  CHECK(s.shear_points == 0);
  CHECK(s.normal_points == 1);
}

TEST_CASE("fits: exact fields give the constants exactly", "[fits]") {
  for (bool known_se : {false, true}) {
    // Exact data with "known" errors of 0.01: chi^2 = 0, the errors stay those of the weights.
    std::vector<FieldPoint> v = velocity_field(20.0, 0.4, 0.01, known_se, nullptr);
    const VelocityFit fit = fit_velocity(v, 30.0, 90.0);
    CHECK(fit.a.value == Approx(20.0).epsilon(1e-10));
    CHECK(fit.F.value == Approx(0.4).epsilon(1e-10));
    CHECK(fit.radii_used == 31);
    CHECK(fit.points_used == 31 * 13);
    REQUIRE(fit.per_radius.size() == 31);
    for (const RadiusVelocityFit& at : fit.per_radius) {
      CHECK(at.in_range);
      CHECK(at.points == 13);
      CHECK(at.v_r0.value == Approx(20.0 / at.r).epsilon(1e-10));
      CHECK(at.F.value == Approx(0.4).epsilon(1e-10));
    }
    const RatioFields f = ratio_fields(0.3, 1.8, 0.5, 0.01, known_se, nullptr);
    const StressRatioFit s = fit_stress_ratios(f.rt_over_tt, f.tt_over_rr, 40.0, 100.0);
    CHECK(s.mu_e.value == Approx(0.3).epsilon(1e-10));
    CHECK(s.K.value == Approx(1.8).epsilon(1e-10));
    CHECK(s.alpha.value == Approx(0.5).epsilon(1e-10));
    CHECK(s.shear_points == 31 * 30);  // radii 40, 42, ..., 100
    CHECK(s.normal_points == 31 * 30);
    CHECK(s.r_lo == 40.0);
    CHECK(s.r_hi == 100.0);
  }
}

TEST_CASE("fits: the velocity range and the grouping by radius", "[fits]") {
  std::vector<FieldPoint> v = velocity_field(20.0, 0.4, 0.0, false, nullptr);
  // The top of the bed follows another law; leaving it out of [r_lo, r_hi] leaves it out of a and F.
  for (double t : folded_theta_r()) v.push_back({120.0, t, -50.0 / 120.0 * (1.0 - 0.9 * t * t), 0.0});
  const VelocityFit fit = fit_velocity(v, 40.0, 80.0);
  CHECK(fit.a.value == Approx(20.0).epsilon(1e-10));
  CHECK(fit.F.value == Approx(0.4).epsilon(1e-10));
  CHECK(fit.radii_used == 21);  // 40, 42, ..., 80
  CHECK(fit.points_used == 21 * 13);
  CHECK(fit.r_lo == 40.0);
  CHECK(fit.r_hi == 80.0);
  REQUIRE(fit.per_radius.size() == 32);
  CHECK(fit.per_radius.back().r == 120.0);
  CHECK_FALSE(fit.per_radius.back().in_range);
  CHECK(fit.per_radius.back().F.value == Approx(0.9).epsilon(1e-10));  // still reported

  // Round-off in r does not split a radius; a shuffled input order does not matter.
  std::vector<FieldPoint> jittered;
  for (size_t i = 0; i < v.size(); ++i) {
    FieldPoint p = v[v.size() - 1 - i];
    p.r *= 1.0 + ((i % 2) ? 1e-13 : -1e-13);
    jittered.push_back(p);
  }
  const VelocityFit same = fit_velocity(jittered, 40.0, 80.0);
  CHECK(same.per_radius.size() == 32);
  CHECK(same.a.value == Approx(20.0).epsilon(1e-10));

  // min_points_per_radius drops thin radii.
  const VelocityFit strict = fit_velocity(v, 40.0, 80.0, 14);
  CHECK(strict.per_radius.empty());
  CHECK(std::isnan(strict.a.value));
}

// Expected pull rms, not exactly 1 by construction: with known errors the per-radius rule
// max(1, chi^2/dof) at dof = 11 inflates the errors (rms about 0.94); with errors from the scatter
// the pulls are Student-t, rms sqrt(dof / (dof - 2)) = 1.105 at 1-degree bins (dof 11), so that path
// is run on half-degree bins (dof 24: 1.045). 1000 draws keep the rms within 0.03 of its expectation.
TEST_CASE("fits: pulls of the velocity fit over noisy fields", "[fits]") {
  const int draws = 1000;
  for (bool known_se : {true, false}) {
    NormalSource normal(known_se ? 20240611 : 77);
    const int bins_per_degree = known_se ? 1 : 2;
    std::vector<double> pull_a, pull_F, pull_v0, pull_F_r;
    for (int d = 0; d < draws; ++d) {
      const VelocityFit fit =
          fit_velocity(velocity_field(20.0, 0.4, 0.01, known_se, &normal, bins_per_degree), 30.0, 90.0);
      REQUIRE(fit.radii_used == 31);
      pull_a.push_back((fit.a.value - 20.0) / fit.a.se);
      pull_F.push_back((fit.F.value - 0.4) / fit.F.se);
      for (const RadiusVelocityFit& at : fit.per_radius) {  // independent data: pooled over radii
        pull_v0.push_back((at.v_r0.value - 20.0 / at.r) / at.v_r0.se);
        pull_F_r.push_back((at.F.value - 0.4) / at.F.se);
      }
    }
    INFO((known_se ? "known errors" : "errors from the scatter"));
    check_pulls(pull_a, "a");
    check_pulls(pull_F, "F");
    check_pulls(pull_v0, "v_r0(r)");
    check_pulls(pull_F_r, "F(r)");
  }
}

TEST_CASE("fits: pulls of the stress-ratio fits over noisy fields", "[fits]") {
  const int draws = 1000;
  for (bool known_se : {true, false}) {
    NormalSource normal(known_se ? 31337 : 4242);
    std::vector<double> pull_mu, pull_K, pull_alpha;
    for (int d = 0; d < draws; ++d) {
      const RatioFields f = ratio_fields(0.3, 1.8, 0.5, 0.05, known_se, &normal);
      const StressRatioFit s = fit_stress_ratios(f.rt_over_tt, f.tt_over_rr, 40.0, 100.0);
      REQUIRE(s.shear_line.weighted == known_se);
      pull_mu.push_back((s.mu_e.value - 0.3) / s.mu_e.se);
      pull_K.push_back((s.K.value - 1.8) / s.K.se);
      pull_alpha.push_back((s.alpha.value - 0.5) / s.alpha.se);
    }
    INFO((known_se ? "known errors" : "errors from the scatter"));
    check_pulls(pull_mu, "mu_e");
    check_pulls(pull_K, "K");
    check_pulls(pull_alpha, "alpha");
  }
}
