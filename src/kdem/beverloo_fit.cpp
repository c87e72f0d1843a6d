#include "kdem/beverloo_fit.hpp"

#include <cmath>
#include <stdexcept>

namespace kdem {

BeverlooFit fit_beverloo(const std::vector<double>& D, const std::vector<double>& m, const std::vector<double>& m_se,
                         const std::vector<double>& G) {
  if (m.size() != D.size() || m_se.size() != D.size() || G.size() != D.size())
    throw std::invalid_argument("fit_beverloo: D, m, m_se and G must have one value per case");
  std::vector<double> x, y, se;
  for (size_t i = 0; i < D.size(); ++i) {
    if (!(std::isfinite(D[i]) && std::isfinite(m[i]) && m[i] > 0 && std::isfinite(G[i]) && G[i] > 0)) continue;
    const double yi = std::cbrt((m[i] / G[i]) * (m[i] / G[i]));
    x.push_back(D[i]);
    y.push_back(yi);
    se.push_back(std::isfinite(m_se[i]) && m_se[i] > 0 ? 2.0 / 3.0 * yi * m_se[i] / m[i] : 0.0);
  }
  BeverlooFit out;
  if (x.size() < 3) return out;
  bool all_errors = true;
  for (double s : se) all_errors = all_errors && s > 0;
  out.line = weighted_line(x, y, all_errors ? se : std::vector<double>{}, false);
  const double b0 = out.line.intercept, b1 = out.line.slope;
  if (!(b1 > 0) || !std::isfinite(b0)) return out;
  out.C.value = b1 * std::sqrt(b1);
  out.C.se = 1.5 * std::sqrt(b1) * out.line.slope_se;
  out.k.value = -b0 / b1;
  // k = -b0 / b1 to first order in the errors of (b0, b1), their covariance included.
  const double dk_db0 = -1.0 / b1, dk_db1 = b0 / (b1 * b1);
  const double var_k = dk_db0 * dk_db0 * out.line.intercept_se * out.line.intercept_se +
                       dk_db1 * dk_db1 * out.line.slope_se * out.line.slope_se +
                       2.0 * dk_db0 * dk_db1 * out.line.covariance;
  out.k.se = var_k > 0 ? std::sqrt(var_k) : 0.0;
  return out;
}

}  // namespace kdem
