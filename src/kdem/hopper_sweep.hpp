#pragma once
// `kdem sweep`: the parametric study of hopper-study.md §8. One parameter varies at a time about a
// base hopper config; each case is a complete study (kdem run) in a folder of its own, analysed
// (kdem analyze), and the cases' constants are tabulated as the paper's tables are, with the
// cross-case Beverloo fit m = C G (D - k)^(3/2) when the orifice width varies.
#include <string>
#include <vector>

#include "kdem/beverloo_fit.hpp"
#include "kdem/hopper_analysis.hpp"
#include "kdem/hopper_config.hpp"

namespace kdem {

// "table.key=v1,v2,..." (values in the config's units, e.g. hopper.orifice_width=0.6,0.8,1.0).
struct SweepKey {
  std::string key;
  std::vector<double> values;
};

// One parameter of the sweep (one --vary): `key` over `values`, and the keys that move with it in
// lockstep (--with after it): its i-th case sets each of them to their i-th value. That is how the
// study's cases that change two inputs at once are written: theta_w with D = 2 r0 sin theta_w
// (r0 held), d_p with b = 10 d_p, or the orifice with a bed that deepens with it.
struct SweepParameter {
  std::string key;
  std::vector<double> values;
  std::vector<SweepKey> with;
};
// Throws ConfigError naming the argument when it is not of that form or a value is not a number.
SweepParameter parse_sweep_parameter(const std::string& argument);
// Adds `argument` ("table.key=w1,w2,...", one value per value of the parameter) as a key varied
// with `parameter`. Throws ConfigError naming the argument when it is malformed, when its count
// of values differs from the parameter's, or when its key is already one of the parameter's.
void add_co_varied_key(SweepParameter& parameter, const std::string& argument);

struct SweepOptions {
  std::string out_dir = "kdem-out/sweep";
  bool progress = true;
  bool reports = true;  // each case's report (figures and report.md), and the sweep's figures (scripts/sweep-report)
  // jobs > 1: that many cases run side by side, each as `kdem_executable run CASE/config.toml
  // --threads threads_per_job` (its output in CASE/run.log); the same bits as one after another.
  int jobs = 1;
  int threads_per_job = 1;
  std::string kdem_executable;
};

// A key set to a value in a case (the parameter's own, or one varied with it).
struct SweepSetting {
  std::string key;
  double value = 0.0;
};

struct SweepCase {
  std::string key;
  double value = 0.0;
  std::vector<SweepSetting> with;  // the keys varied with `key`, at their values in this case
  std::string dir;     // the case's folder (shared by cases whose configs are identical)
  std::string status;  // "complete", "interrupted", "not run" or "failed: <why>"
  AnalyzeResult constants;  // when complete
  std::vector<std::string> warnings;  // the replicas' warnings (hopper.h5), e.g. a shaping estimate too low
};

struct SweepResult {
  std::vector<SweepCase> cases;
  bool interrupted = false;
  int failed = 0;
  // Over the complete cases of the parameter hopper.orifice_width (whatever is varied with it),
  // when 3 or more: with each case's G, and the plain Beverloo law (G = 1).
  bool beverloo_fitted = false;
  BeverlooFit beverloo, beverloo_plain;
};

// One case: the base config with `key` set to `value` (and the keys varied with it set to
// theirs), as text and as validated.
struct SweepCasePlan {
  std::string key;
  double value = 0.0;
  std::vector<SweepSetting> with;
  std::string text;
  HopperConfig config;
};

// Every case's config, validated (and its warnings printed), before anything runs. Throws
// ConfigError naming the case for a key or value the config reader refuses.
std::vector<SweepCasePlan> plan_hopper_sweep(const std::string& base_text, const std::string& base_name,
                                             const std::vector<SweepParameter>& vary);

// Runs (or, for cases whose folders hold a complete run of the same config, reuses; or resumes
// from a checkpoint) every case and writes sweep.csv, sweep.json and sweep.md into out_dir. A case
// that fails is recorded and the others still run; Ctrl-C stops the sweep after the current
// case's checkpoint (kdem sweep again continues it).
SweepResult run_hopper_sweep(const std::vector<SweepCasePlan>& plan, const std::string& base_name,
                             const SweepOptions& options);

}  // namespace kdem
