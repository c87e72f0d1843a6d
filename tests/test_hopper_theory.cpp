// The hopper theory of ../shared/docs/hopper-study.md §7 (kdem/hopper_theory.hpp): every expected
// value is the spec's formula written out here with concrete numbers, not a call to the code.
#include <catch2/catch.hpp>
#include <cmath>

#include "kdem/hopper_theory.hpp"

using namespace kdem;

namespace {

constexpr double kThetaW = M_PI / 12.0;  // 15 degrees

// K = 1.8, alpha = 0.5, mu_e = 0.3, a = 20, F = 0.4, phi = 0.6, theta_w = 15 deg, R = 140,
// r0 = 15.45, mu_w = 0.5.
TheoryParams reference_params() { return {1.8, 0.5, 0.3, 20.0, 0.4, 0.6, kThetaW, 140.0, 15.45, 0.5}; }

}  // namespace

TEST_CASE("theory: kappa, A and p profiles by hand", "[theory]") {
  const TheoryParams P = reference_params();
  // theta_r = 0.5: theta_r^2 = 0.25.
  CHECK(kappa(0.5, P) == Approx(1.8 * (1.0 - 0.5 * 0.25)).epsilon(1e-15));  // 1.575
  CHECK(kappa(0.5, P) == Approx(1.575).epsilon(1e-15));
  CHECK(flow_amplitude(0.5, P) == Approx(20.0 * (1.0 - 0.4 * 0.25)).epsilon(1e-15));  // 18
  CHECK(flow_amplitude(0.5, P) == Approx(18.0).epsilon(1e-15));
  // p = 1.575 (1 + 0.3 / (pi/12)) - 1 = 1.575 (1 + 3.6/pi) - 1
  CHECK(stress_exponent(0.5, P) == Approx(1.575 * (1.0 + 3.6 / M_PI) - 1.0).epsilon(1e-14));
  CHECK(stress_exponent(0.5, P) == Approx(2.3798170546620927).epsilon(1e-14));
  // Centreline: kappa = K.
  CHECK(stress_exponent(0.0, P) == Approx(1.8 * (1.0 + 3.6 / M_PI) - 1.0).epsilon(1e-14));
}

TEST_CASE("theory: stresses and velocity at r = 60, theta_r = 0.5 by hand", "[theory]") {
  const TheoryParams P = reference_params();
  const double r = 60.0, theta = 0.5 * kThetaW;
  const double p = 1.575 * (1.0 + 3.6 / M_PI) - 1.0;
  // Gravity term phi cos(theta) r / (p - 1) [1 - (r/R)^(p-1)], inertial term phi A^2 / ((p+2) r^2) [1 - (r/R)^(p+2)].
  const double gravity = 0.6 * std::cos(M_PI / 24.0) * 60.0 / (p - 1.0) * (1.0 - std::pow(60.0 / 140.0, p - 1.0));
  const double inertia = 0.6 * 18.0 * 18.0 / ((p + 2.0) * 3600.0) * (1.0 - std::pow(60.0 / 140.0, p + 2.0));
  const double s_rr = gravity - inertia;
  CHECK(s_rr == Approx(17.81975423307483).epsilon(1e-13));  // the same arithmetic done independently
  CHECK(sigma_rr(r, theta, P, true) == Approx(s_rr).epsilon(1e-13));
  CHECK(sigma_thetatheta(r, theta, P, true) == Approx(1.575 * s_rr).epsilon(1e-13));
  CHECK(sigma_rtheta(r, theta, P, true) == Approx(-0.3 * 0.5 * 1.575 * s_rr).epsilon(1e-13));
  CHECK(radial_velocity(r, theta, P) == Approx(-18.0 / 60.0).epsilon(1e-15));

  const PolarStress s = theory_stress(r, theta, P, true);
  CHECK(s.rr == sigma_rr(r, theta, P, true));
  CHECK(s.tt == sigma_thetatheta(r, theta, P, true));
  CHECK(s.rt == sigma_rtheta(r, theta, P, true));

  SECTION("the static bed has A = 0: the gravity term alone") {
    CHECK(sigma_rr(r, theta, P, false) == Approx(gravity).epsilon(1e-13));
    CHECK(gravity == Approx(17.831782029421877).epsilon(1e-13));
    TheoryParams no_flow = P;
    no_flow.a = 0.0;
    CHECK(sigma_rr(r, theta, no_flow, true) == Approx(sigma_rr(r, theta, P, false)).epsilon(1e-15));
    CHECK(sigma_thetatheta(r, theta, P, false) == Approx(1.575 * gravity).epsilon(1e-13));
  }
  SECTION("the stress vanishes at the free surface") {
    CHECK(sigma_rr(140.0, theta, P, true) == 0.0);
    CHECK(sigma_rr(140.0, theta, P, false) == 0.0);
  }
}

TEST_CASE("theory: symmetry about the centreline", "[theory]") {
  const TheoryParams P = reference_params();
  for (double r : {20.0, 60.0, 120.0}) {
    for (double theta_r : {0.2, 0.5, 0.9}) {
      const double theta = theta_r * kThetaW;
      for (bool flowing : {true, false}) {
        CHECK(sigma_rr(r, -theta, P, flowing) == sigma_rr(r, theta, P, flowing));
        CHECK(sigma_thetatheta(r, -theta, P, flowing) == sigma_thetatheta(r, theta, P, flowing));
        CHECK(sigma_rtheta(r, -theta, P, flowing) == -sigma_rtheta(r, theta, P, flowing));
        CHECK(sigma_rtheta(r, theta, P, flowing) != 0.0);
      }
      CHECK(radial_velocity(r, -theta, P) == radial_velocity(r, theta, P));
    }
    CHECK(sigma_rtheta(r, 0.0, P, true) == 0.0);
  }
}

TEST_CASE("theory: the p -> 1 limit of sigma_rr", "[theory]") {
  // K = 1, alpha = 0, mu_e = theta_w: p = 1 (1 + 1) - 1 = 1 exactly everywhere.
  TheoryParams P = reference_params();
  P.K = 1.0;
  P.alpha = 0.0;
  P.mu_e = kThetaW;
  REQUIRE(stress_exponent(0.0, P) == 1.0);
  const double r = 60.0;
  // Static: phi g' r ln(R/r) at theta = 0.
  const double limit = 0.6 * 60.0 * std::log(140.0 / 60.0);
  CHECK(sigma_rr(r, 0.0, P, false) == Approx(limit).epsilon(1e-14));
  // Flowing at p = 1: the inertial term has p + 2 = 3: phi a^2 / (3 r^2) [1 - (r/R)^3].
  const double inertia = 0.6 * 400.0 / (3.0 * 3600.0) * (1.0 - std::pow(60.0 / 140.0, 3.0));
  CHECK(sigma_rr(r, 0.0, P, true) == Approx(limit - inertia).epsilon(1e-14));

  // Continuous through the limit: p = 1 +- eps approaches it linearly, from both sides.
  for (double eps : {1e-4, 1e-8, 1e-12}) {
    for (double sign : {1.0, -1.0}) {
      TheoryParams near = P;
      near.mu_e = kThetaW * (1.0 + sign * eps);  // p - 1 = sign * eps
      const double s = sigma_rr(r, 0.0, near, false);
      REQUIRE(std::isfinite(s));
      // d/dq [(1 - e^{-qL})/q] at q = 0 is -L^2/2: the first-order correction.
      const double L = std::log(140.0 / 60.0);
      const double first_order = limit * (1.0 - 0.5 * sign * eps * L);
      CHECK(s == Approx(first_order).epsilon(eps * eps + 1e-14));  // the next term is limit x^2/6, x = eps L
    }
  }
  // Away from the limit the stable form agrees with the plain formula.
  TheoryParams off = P;
  off.mu_e = kThetaW * 1.001;  // p - 1 = 0.001
  const double plain = 0.6 * 60.0 / 0.001 * (1.0 - std::pow(60.0 / 140.0, 0.001));
  CHECK(sigma_rr(r, 0.0, off, false) == Approx(plain).epsilon(1e-10));
}

TEST_CASE("theory: internal friction, from the fits and from the stresses", "[theory]") {
  const TheoryParams P = reference_params();
  // From the stresses at theta_r = 0.5: kappa = 1.575, mu_e theta_r kappa = 0.3 * 0.5 * 1.575.
  const double f_half = std::sqrt(0.575 * 0.575 + 4.0 * std::pow(0.15 * 1.575, 2)) / 2.575;
  CHECK(f_half == Approx(0.2890221307501251).epsilon(1e-14));
  CHECK(internal_friction(0.5, P) == Approx(f_half).epsilon(1e-14));
  // The spec's formula with kappa = K: sqrt(0.8^2 + 4 0.09 1.8^2) / 2.8.
  const double f_fits = std::sqrt(0.64 + 4.0 * 0.09 * 3.24) / 2.8;
  CHECK(f_fits == Approx(0.4800085033260413).epsilon(1e-14));
  CHECK(internal_friction_from_fits(0.3, 1.8) == Approx(f_fits).epsilon(1e-14));

  // Consistency: the formula with the same kappa and mu_e theta_r is the stress-based f.
  for (double theta_r : {-0.9, -0.3, 0.0, 0.2, 0.5, 1.0}) {
    CHECK(internal_friction_from_fits(P.mu_e * theta_r, kappa(theta_r, P)) ==
          Approx(internal_friction(theta_r, P)).epsilon(1e-14));
    // ... and f = tau / sigma of the theory stresses, at any r, static or flowing.
    for (double r : {20.0, 90.0}) {
      for (bool flowing : {true, false}) {
        const PolarStress s = theory_stress(r, theta_r * kThetaW, P, flowing);
        REQUIRE(s.rr > 0.0);
        CHECK(internal_friction_of_stress(s.rr, s.tt, s.rt) == Approx(internal_friction(theta_r, P)).epsilon(1e-13));
      }
    }
  }
  // At the wall (|theta_r| = 1) the spec's formula as written is the stress-based f.
  CHECK(internal_friction_from_fits(P.mu_e, kappa(1.0, P)) == Approx(internal_friction(1.0, P)).epsilon(1e-14));
  CHECK(internal_friction(-0.5, P) == internal_friction(0.5, P));

  // tau / sigma of a plain stress: s_rr = 3, s_tt = 1, s_rt = 1: tau = sqrt(4 + 4)/2, sigma = 2.
  CHECK(internal_friction_of_stress(3.0, 1.0, 1.0) == Approx(std::sqrt(8.0) / 4.0).epsilon(1e-15));
}

TEST_CASE("theory: principal angles", "[theory]") {
  CHECK(principal_angle(2.0, 1.0, 0.0) == 0.0);             // r is the major axis
  CHECK(principal_angle(1.0, 2.0, 0.0) == Approx(M_PI / 2));  // theta is
  CHECK(principal_angle(1.0, 2.0, -0.0) == Approx(M_PI / 2));  // not -pi/2: the range is (-pi/2, pi/2]
  CHECK(principal_angle(1.0, 1.0, 0.5) == Approx(M_PI / 4));
  CHECK(principal_angle(1.0, 1.0, -0.5) == Approx(-M_PI / 4));
  // tan 2 gamma = 2 * 1 / (3 - 1) = 1: gamma = pi / 8.
  CHECK(principal_angle(3.0, 1.0, 1.0) == Approx(M_PI / 8).epsilon(1e-15));

  // For the theory stress the angle is principal (no shear on it) and the major axis.
  const TheoryParams P = reference_params();
  for (double theta_r : {-0.8, 0.3, 0.7}) {
    const PolarStress s = theory_stress(60.0, theta_r * kThetaW, P, true);
    const double g = principal_angle(s.rr, s.tt, s.rt);
    const double c = std::cos(g), sn = std::sin(g);
    const double shear = -(s.rr - s.tt) * sn * c + s.rt * (c * c - sn * sn);
    const double along = s.rr * c * c + s.tt * sn * sn + 2.0 * s.rt * sn * c;
    const double across = s.rr * sn * sn + s.tt * c * c - 2.0 * s.rt * sn * c;
    CHECK(std::fabs(shear) < 1e-12 * s.rr);
    CHECK(along > across);
    CHECK(g > -M_PI / 2);
    CHECK(g <= M_PI / 2);
  }
}

TEST_CASE("theory: mass flow rate, exit-stress velocity constant and the Beverloo form", "[theory]") {
  const TheoryParams P = reference_params();
  const double b = 2.0;
  // m_th = 2 phi a b theta_w (1 - F/3) = 2 0.6 20 2 (pi/12) (1 - 0.4/3)
  CHECK(theory_mass_flow_rate(P, b) == Approx(2.0 * 0.6 * 20.0 * 2.0 * (M_PI / 12.0) * (1.0 - 0.4 / 3.0)).epsilon(1e-14));

  const double p0 = 1.8 * (1.0 + 3.6 / M_PI) - 1.0;
  CHECK(p0 == Approx(2.862648062470963).epsilon(1e-14));
  const double C = 0.6;
  CHECK(velocity_constant_from_exit_stress(C, P) ==
        Approx(0.6 * std::sqrt((p0 + 2.0) / (p0 - 1.0)) * std::pow(15.45, 1.5)).epsilon(1e-14));
  const double sin_w = std::sin(M_PI / 12.0);
  const double G = 0.6 * 2.0 * (M_PI / 12.0) * (1.0 - 0.4 / 3.0) / (std::sqrt(2.0) * std::pow(sin_w, 1.5)) *
                   std::sqrt((p0 + 2.0) / (p0 - 1.0));
  CHECK(beverloo_G(P, b) == Approx(G).epsilon(1e-14));
  CHECK(beverloo_mass_flow_rate(C, 1.5, 8.0, P, b) == Approx(0.6 * G * std::pow(6.5, 1.5)).epsilon(1e-14));

  // With r0 = D / (2 sin theta_w) and k = 0, m_th with a from the exit stress is the Beverloo form.
  TheoryParams from_exit = P;
  from_exit.r0 = 8.0 / (2.0 * sin_w);
  from_exit.a = velocity_constant_from_exit_stress(C, from_exit);
  CHECK(theory_mass_flow_rate(from_exit, b) == Approx(beverloo_mass_flow_rate(C, 0.0, 8.0, P, b)).epsilon(1e-13));
}

TEST_CASE("theory: parameter relations by hand", "[theory]") {
  // B_F = 1 - 0.5/3; F = 2 (pi/12) 0.3 / (B_F 0.8).
  CHECK(coefficient_B_F(0.5) == Approx(1.0 - 0.5 / 3.0).epsilon(1e-15));
  CHECK(predicted_F(kThetaW, 0.3, 1.8, coefficient_B_F(0.5)) ==
        Approx(2.0 * (M_PI / 12.0) * 0.3 / ((1.0 - 0.5 / 3.0) * 0.8)).epsilon(1e-14));
  // B_alpha = 1 + 0.5/0.6 (flowing), 1 + 0.5/0.9 (static); alpha = B 0.09 1.8 2.8 / 0.8.
  CHECK(coefficient_B_alpha(0.5, true) == Approx(1.0 + 0.5 / 0.6).epsilon(1e-15));
  CHECK(coefficient_B_alpha(0.5, false) == Approx(1.0 + 0.5 / 0.9).epsilon(1e-15));
  CHECK(predicted_alpha(0.3, 1.8, 1.0 + 0.5 / 0.6) == Approx((1.0 + 0.5 / 0.6) * 0.09 * 1.8 * 2.8 / 0.8).epsilon(1e-14));
  // K(mu_p) = 2.2 - 0.6 exp(-0.4 / 0.2).
  CHECK(stress_ratio_K_of_friction(0.4, 2.2, 0.6, 0.2) == Approx(2.2 - 0.6 * std::exp(-2.0)).epsilon(1e-15));
  CHECK(stress_ratio_K_of_friction(0.0, 2.2, 0.6, 0.2) == Approx(1.6).epsilon(1e-15));

  const TheoryParams P = reference_params();
  // Coaxiality at theta_r = 0.5: F / (theta_w 0.75) and mu_e kappa / (kappa - 1) with kappa = 1.575.
  CHECK(coaxiality_lhs(0.5, P) == Approx(0.4 / ((M_PI / 12.0) * 0.75)).epsilon(1e-14));
  CHECK(coaxiality_rhs(0.5, P) == Approx(0.3 * 1.575 / 0.575).epsilon(1e-14));
}

TEST_CASE("theory: NaN where a formula is undefined", "[theory]") {
  const TheoryParams P = reference_params();
  // K <= 1 in the relations, B_F <= 0.
  CHECK(std::isnan(predicted_F(kThetaW, 0.3, 1.0, 0.8)));
  CHECK(std::isnan(predicted_F(kThetaW, 0.3, 0.7, 0.8)));
  CHECK(std::isnan(predicted_F(kThetaW, 0.3, 1.8, 0.0)));
  CHECK(std::isnan(predicted_F(0.0, 0.3, 1.8, 0.8)));
  CHECK(std::isnan(coefficient_B_F(3.0)));
  CHECK(std::isnan(predicted_alpha(0.3, 1.0, 1.5)));
  CHECK(std::isnan(predicted_alpha(0.3, 0.5, 1.5)));
  CHECK(std::isnan(stress_ratio_K_of_friction(0.4, 2.2, 0.6, 0.0)));
  CHECK(std::isnan(predicted_F(kThetaW, std::nan(""), 1.8, 0.8)));

  // A bad wall angle poisons everything that needs theta_w.
  for (double theta_w : {0.0, -0.1, 2.0, std::nan("")}) {
    TheoryParams bad = P;
    bad.theta_w = theta_w;
    CHECK(std::isnan(kappa(0.5, bad)));
    CHECK(std::isnan(stress_exponent(0.5, bad)));
    CHECK(std::isnan(sigma_rr(60.0, 0.1, bad, true)));
    CHECK(std::isnan(sigma_rtheta(60.0, 0.1, bad, false)));
    CHECK(std::isnan(radial_velocity(60.0, 0.1, bad)));
    CHECK(std::isnan(theory_mass_flow_rate(bad, 1.0)));
    CHECK(std::isnan(beverloo_G(bad, 1.0)));
    CHECK(std::isnan(coaxiality_lhs(0.5, bad)));
  }
  // Outside the bed.
  CHECK(std::isnan(sigma_rr(0.0, 0.1, P, true)));
  CHECK(std::isnan(sigma_rr(-5.0, 0.1, P, false)));
  CHECK(std::isnan(sigma_rr(140.5, 0.1, P, true)));
  CHECK(std::isnan(radial_velocity(0.0, 0.1, P)));
  TheoryParams no_surface = P;
  no_surface.R = 0.0;
  CHECK(std::isnan(sigma_rr(60.0, 0.1, no_surface, false)));

  // Friction without a compressive mean stress; an isotropic stress has no principal axis.
  CHECK(std::isnan(internal_friction_from_fits(0.3, -1.0)));
  CHECK(std::isnan(internal_friction_of_stress(-1.0, -2.0, 0.1)));
  CHECK(std::isnan(internal_friction_of_stress(0.0, 0.0, 0.0)));
  CHECK(std::isnan(principal_angle(2.0, 2.0, 0.0)));
  CHECK(std::isnan(principal_angle(std::nan(""), 1.0, 0.0)));

  // (p0 + 2)/(p0 - 1) must be positive and finite: p0 = 1 and p0 in (-2, 1) are out.
  TheoryParams p_one = P;
  p_one.K = 1.0;
  p_one.mu_e = kThetaW;  // p0 = 1
  CHECK(std::isnan(velocity_constant_from_exit_stress(0.6, p_one)));
  CHECK(std::isnan(beverloo_G(p_one, 1.0)));
  TheoryParams p_low = P;
  p_low.K = 0.5;  // p0 = 0.5 (1 + 3.6/pi) - 1 = 0.07
  CHECK(std::isnan(velocity_constant_from_exit_stress(0.6, p_low)));
  TheoryParams no_exit = P;
  no_exit.r0 = 0.0;
  CHECK(std::isnan(velocity_constant_from_exit_stress(0.6, no_exit)));
  CHECK(std::isnan(beverloo_mass_flow_rate(0.6, 2.0, 1.5, P, 1.0)));  // D < k
  CHECK(std::isnan(theory_mass_flow_rate(P, 0.0)));
  CHECK(std::isnan(beverloo_G(P, -1.0)));

  // Coaxiality: the wall (|theta_r| = 1) on the left, kappa <= 1 on the right.
  CHECK(std::isnan(coaxiality_lhs(1.0, P)));
  CHECK(std::isnan(coaxiality_lhs(-1.0, P)));
  TheoryParams weak = P;
  weak.K = 1.0;
  CHECK(std::isnan(coaxiality_rhs(0.5, weak)));
}
