#pragma once
// Closed-form results of the linear spring-dashpot contact, used as test references.
// Normal motion of the overlap delta: meff delta'' = -kn delta - meff gamma_n delta', delta(0) = 0,
// delta'(0) = v_n, so delta(t) = (v_n / w) exp(-gamma_n t / 2) sin(w t), w = sqrt(kn/meff - gamma_n^2/4).
#include <cmath>

namespace kdem::test {

struct DampedContact {
  double kn, gamma_n, meff;
  double omega0() const { return std::sqrt(kn / meff); }
  double omega() const { return std::sqrt(kn / meff - 0.25 * gamma_n * gamma_n); }
  double duration() const { return M_PI / omega(); }
  double restitution() const { return std::exp(-0.5 * gamma_n * duration()); }

  // integral over the contact of |F_n| / meff, for an approach speed v_n: the friction impulse per
  // unit mu and mass when the contact slides throughout. F_n is tensile for a moment at the start
  // (the dashpot pulls before the spring has built up), hence |.|, as the Coulomb cap uses |F_n|.
  double abs_normal_impulse_per_mass(double v_n, int samples = 200000) const {
    const double w = omega(), h = duration() / samples, g2 = 0.5 * gamma_n;
    double sum = 0.0;
    for (int k = 0; k < samples; ++k) {
      const double t = (k + 0.5) * h;
      const double e = std::exp(-g2 * t);
      const double delta = v_n / w * e * std::sin(w * t);
      const double rate = v_n * e * (std::cos(w * t) - g2 / w * std::sin(w * t));
      sum += std::fabs(kn / meff * delta + gamma_n * rate) * h;
    }
    return sum;
  }
};

}  // namespace kdem::test
