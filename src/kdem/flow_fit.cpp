#include "kdem/flow_fit.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace kdem {

FlowBins flow_rate_bins(const std::vector<double>& t, const std::vector<double>& discharged, int samples_per_bin) {
  if (t.size() != discharged.size()) throw std::invalid_argument("flow_rate_bins: t and discharged differ in length");
  if (samples_per_bin < 1) throw std::invalid_argument("flow_rate_bins: samples_per_bin must be >= 1");
  FlowBins b;
  for (size_t k = 0; k + samples_per_bin < t.size(); k += samples_per_bin) {
    const size_t e = k + samples_per_bin;
    b.t0.push_back(t[k]);
    b.t1.push_back(t[e]);
    b.rate.push_back((discharged[e] - discharged[k]) / (t[e] - t[k]));
  }
  return b;
}

double startup_bin_average(double m_s, double tau, double t0, double t1) {
  return m_s * (1.0 - tau / (t1 - t0) * (std::exp(-t0 / tau) - std::exp(-t1 / tau)));
}

StartupFit fit_startup(const FlowBins& bins, double tau_guess) {
  StartupFit fit;
  const int n = static_cast<int>(bins.rate.size());
  fit.points = n;
  if (n < 3 || !(tau_guess > 0.0)) return fit;
  // Residuals and Jacobian in (m_s, log tau): tau stays positive without constraints.
  auto evaluate = [&](double m_s, double log_tau, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
    const double tau = std::exp(log_tau);
    for (int k = 0; k < n; ++k) {
      const double t0 = bins.t0[k], t1 = bins.t1[k], w = t1 - t0;
      const double e0 = std::exp(-t0 / tau), e1 = std::exp(-t1 / tau);
      const double shape = 1.0 - tau / w * (e0 - e1);
      r(k) = m_s * shape - bins.rate[k];
      if (J) {
        // d shape / d tau = -(e0 - e1) / w - (t0 e0 - t1 e1) / (tau w)
        const double dshape_dtau = -(e0 - e1) / w - (t0 * e0 - t1 * e1) / (tau * w);
        (*J)(k, 0) = shape;
        (*J)(k, 1) = m_s * dshape_dtau * tau;
      }
    }
  };
  double m_s = 0.0;
  for (int k = n / 2; k < n; ++k) m_s += bins.rate[k];
  m_s /= (n - n / 2);  // the later half is near the steady rate
  double log_tau = std::log(tau_guess);
  Eigen::VectorXd r(n), r_try(n);
  Eigen::MatrixXd J(n, 2);
  evaluate(m_s, log_tau, r, &J);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  for (int it = 0; it < 200; ++it) {
    fit.iterations = it + 1;
    const Eigen::Matrix2d JtJ = J.transpose() * J;
    const Eigen::Vector2d g = J.transpose() * r;
    Eigen::Matrix2d A = JtJ;
    A.diagonal() += lambda * JtJ.diagonal();
    const Eigen::Vector2d step = -A.ldlt().solve(g);
    evaluate(m_s + step(0), log_tau + step(1), r_try, nullptr);
    const double cost_try = r_try.squaredNorm();
    if (std::isfinite(cost_try) && cost_try < cost) {
      m_s += step(0);
      log_tau += step(1);
      const bool small = std::fabs(step(0)) <= 1e-10 * (std::fabs(m_s) + 1e-300) && std::fabs(step(1)) <= 1e-10;
      const bool flat = cost - cost_try <= 1e-14 * cost;
      evaluate(m_s, log_tau, r, &J);
      cost = cost_try;
      lambda = std::max(lambda / 3.0, 1e-12);
      if (small || flat) {
        fit.converged = true;
        break;
      }
    } else {
      lambda *= 4.0;
      if (lambda > 1e12) {  // no downhill step left: at the minimum to round-off
        fit.converged = true;
        break;
      }
    }
  }
  fit.m_s = m_s;
  fit.tau = std::exp(log_tau);
  fit.residual_rms = std::sqrt(cost / n);
  const Eigen::Matrix2d cov = (J.transpose() * J).inverse() * (cost / std::max(n - 2, 1));
  fit.m_s_se = std::sqrt(std::max(cov(0, 0), 0.0));
  fit.tau_se = fit.tau * std::sqrt(std::max(cov(1, 1), 0.0));  // d tau = tau d(log tau)
  return fit;
}

SteadyRate steady_rate(const std::vector<double>& t, const std::vector<double>& discharged, size_t first, size_t last,
                       int batches) {
  SteadyRate s;
  if (last >= t.size() || last <= first) return s;
  s.t_start = t[first];
  s.t_end = t[last];
  s.rate = (discharged[last] - discharged[first]) / (t[last] - t[first]);
  const size_t intervals = last - first;
  if (batches < 2 || intervals < static_cast<size_t>(batches)) return s;
  std::vector<double> rates;
  for (int k = 0; k < batches; ++k) {
    const size_t a = first + intervals * k / batches, b = first + intervals * (k + 1) / batches;
    rates.push_back((discharged[b] - discharged[a]) / (t[b] - t[a]));
  }
  s.batches = batches;
  s.se = mean_and_se(rates).se;
  return s;
}

FlowOverReplicas flow_over_replicas(const std::vector<ReplicaFlow>& replicas) {
  std::vector<double> rates, m_s, tau;
  const ReplicaFlow* only_rate = nullptr;
  const ReplicaFlow* only_fit = nullptr;
  for (const ReplicaFlow& r : replicas) {
    rates.push_back(r.steady.rate);
    only_rate = &r;
    if (!r.fit.converged) continue;
    m_s.push_back(r.fit.m_s);
    tau.push_back(r.fit.tau);
    only_fit = &r;
  }
  FlowOverReplicas out{mean_and_se(rates), mean_and_se(m_s), mean_and_se(tau)};
  if (out.steady_rate.n == 1) out.steady_rate.se = only_rate->steady.se;
  if (out.m_s.n == 1) out.m_s.se = only_fit->fit.m_s_se, out.tau.se = only_fit->fit.tau_se;
  const double none = std::numeric_limits<double>::quiet_NaN();
  for (MeanSe* s : {&out.steady_rate, &out.m_s, &out.tau})
    if (s->n == 0) s->mean = s->se = none;  // no estimate, not a zero one
  return out;
}

MeanSe mean_and_se(const std::vector<double>& values) {
  MeanSe m;
  m.n = static_cast<int>(values.size());
  if (m.n == 0) return m;
  for (double v : values) m.mean += v;
  m.mean /= m.n;
  if (m.n < 2) return m;
  double ss = 0.0;
  for (double v : values) ss += (v - m.mean) * (v - m.mean);
  m.se = std::sqrt(ss / (m.n - 1) / m.n);
  return m;
}

}  // namespace kdem
