#pragma once
// `kdem analyze RUN.h5` (hopper-study.md §5-§7): fields of the static and the flowing bed averaged
// over replicas with standard errors, the scaling fits of §6, the theory of §7 for the fitted
// constants, all written into the run file under /analysis (dimensionless), the fitted constants
// added to summary.json, and a Markdown report with figures (scripts/hopper-report).
#include <limits>
#include <string>

#include "kdem/field_fits.hpp"
#include "kdem/flow_fit.hpp"

namespace kdem {

struct AnalyzeOptions {
  std::string report_dir;  // empty: <folder of the run file>/report
  bool report = true;      // run the plotting script
  // Overrides of the config's [analysis] bulk range (r - r0 in d_p), when both are finite.
  double bulk_lo = std::numeric_limits<double>::quiet_NaN(), bulk_hi = std::numeric_limits<double>::quiet_NaN();
};

struct AnalyzeResult {
  int replicas = 0;
  std::string report_path;  // report.md, when written
  // The case's constants, dimensionless, as summary.json has them (what a parameter sweep tabulates).
  MeanSe m_dot, m_s, tau;                          // steady rate and start-up fit over replicas
  FitValue a, F, mu_e, K, alpha;                   // flowing bed
  FitValue mu_e_static, K_static, alpha_static;    // static bed
  double phi_flowing = std::numeric_limits<double>::quiet_NaN();
  double m_th = std::numeric_limits<double>::quiet_NaN(), C_m = std::numeric_limits<double>::quiet_NaN();
  double D = std::numeric_limits<double>::quiet_NaN();           // orifice width
  double beverloo_G = std::numeric_limits<double>::quiet_NaN();  // G of the flowing bed's constants (§7)
};

// Throws ConfigError for a file that is not a kdem hopper run (or has no complete replica).
AnalyzeResult analyze_run(const std::string& h5_path, const AnalyzeOptions& options);

}  // namespace kdem
