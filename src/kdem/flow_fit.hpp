#pragma once
// Mass-flow statistics of the hopper protocol (../shared/docs/hopper-study.md §4-§6): flow-rate
// bins from a cumulative discharge series, the start-up fit m_t = m_s (1 - exp(-t_f / tau)), the
// steady rate over a window with a batch-means standard error, and mean +- standard error over
// replicas.
#include <cstddef>
#include <vector>

namespace kdem {

// Mass flow rate in bins [t0, t1) with t1 - t0 = width: rate = (D(t1) - D(t0)) / width, from a
// cumulative discharge D sampled at increasing times (bin edges must fall on samples).
struct FlowBins {
  std::vector<double> t0, t1, rate;
};
FlowBins flow_rate_bins(const std::vector<double>& t, const std::vector<double>& discharged, int samples_per_bin);

// Least-squares fit of the bin averages of m_s (1 - exp(-t / tau)), i.e.
// m_s [1 - tau / (t1 - t0) (exp(-t0 / tau) - exp(-t1 / tau))], by Levenberg-Marquardt (Eigen).
// Standard errors from the covariance s^2 (J^T J)^-1 with s^2 the residual variance.
struct StartupFit {
  double m_s = 0, tau = 0;
  double m_s_se = 0, tau_se = 0;
  double residual_rms = 0;
  int points = 0;
  int iterations = 0;
  bool converged = false;
};
StartupFit fit_startup(const FlowBins& bins, double tau_guess);
double startup_bin_average(double m_s, double tau, double t0, double t1);

// Steady rate over the window [t(first), t(last)] of samples first..last, and its standard error
// from `batches` batch means of equal sample counts.
struct SteadyRate {
  double rate = 0, se = 0;
  double t_start = 0, t_end = 0;
  int batches = 0;
};
SteadyRate steady_rate(const std::vector<double>& t, const std::vector<double>& discharged, std::size_t first, std::size_t last,
                       int batches);

// Mean and standard error of the mean (sample standard deviation / sqrt(n); 0 for n < 2).
struct MeanSe {
  double mean = 0, se = 0;
  int n = 0;
};
MeanSe mean_and_se(const std::vector<double>& values);

// What a complete replica gives the statistics over replicas.
struct ReplicaFlow {
  SteadyRate steady;
  StartupFit fit;
};
struct FlowOverReplicas {
  MeanSe steady_rate, m_s, tau;
};
// Mean +- standard error over replicas of the steady rate (every replica) and of the start-up fit's
// m_s and tau (only fits that converged: a failed fit's numbers are not estimates). Where a mean
// rests on a single replica, that replica's own error (batch means, fit covariance) stands in; one
// on none is NaN.
FlowOverReplicas flow_over_replicas(const std::vector<ReplicaFlow>& replicas);

}  // namespace kdem
