// kdem: the command-line entry point. Exit status: 0 success, 2 bad input, 1 failed run, 130 interrupted
// (Ctrl-C; the output is still valid and marked incomplete).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "kdem/config_error.hpp"
#include "kdem/hopper_analysis.hpp"
#include "kdem/hopper_config.hpp"
#include "kdem/hopper_study.hpp"
#include "kdem/child_processes.hpp"
#include "kdem/hopper_sweep.hpp"
#include "kdem/kokkos_session.hpp"
#include "kdem/runner.hpp"
#include "kdem/scene.hpp"
#include "kdem/scene_config.hpp"
#include "kdem/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"kdem: discrete element simulations of granular flow (Kokkos)"};
  app.set_version_flag("--version", std::string("kdem ") + kdem::kVersion + " (" + kdem::kGitHash + ")");
  app.require_subcommand(1);

  std::string config_path, out_dir = "kdem-out";
  int threads = 0;
  bool quiet = false;
  CLI::App* run = app.add_subcommand("run", "Run the scene described by a TOML config");
  run->add_option("config", config_path, "Scene config (TOML)")->required();
  run->add_option("--out", out_dir, "Output directory (created if missing)");
  run->add_option("--threads", threads, "Threads for the OpenMP backend (default: all)")->check(CLI::Range(1, 4096));
  run->add_flag("--quiet", quiet, "No progress line");
  bool resume = false;
  run->add_flag("--resume", resume,
                "Continue the run in --out from its checkpoint (a hopper study: from the replica in progress), "
                "with the same config");

  std::string analyze_path, report_dir;
  bool no_report = false;
  CLI::App* analyze = app.add_subcommand("analyze", "Fields, fits and theory of a hopper run; writes them into "
                                                    "RUN.h5 and summary.json and makes a report");
  analyze->add_option("run", analyze_path, "The run's hopper.h5")->required();
  analyze->add_option("--report", report_dir, "Report folder (default: report/ beside RUN.h5)");
  analyze->add_flag("--no-report", no_report, "Skip the figures and report.md");
  std::vector<double> bulk;
  analyze->add_option("--bulk", bulk, "Bulk fit range LO HI of r - r0 in d_p (default: the config's [analysis])")
      ->expected(2);

  std::string sweep_config, sweep_out = "kdem-out/sweep";
  std::vector<std::string> vary, vary_with;
  bool sweep_no_report = false;
  CLI::App* sweep = app.add_subcommand("sweep", "Parametric study: one parameter at a time about a base hopper config; "
                                                "each case run and analysed, the constants tabulated");
  sweep->add_option("config", sweep_config, "Base hopper config (TOML)")->required();
  CLI::Option* vary_option =
      sweep->add_option("--vary", vary, "table.key=v1,v2,... (repeat for more parameters, each varied on its own)")
          ->required()
          ->take_all();
  CLI::Option* with_option =
      sweep->add_option("--with", vary_with,
                        "table.key=w1,w2,...: a key that moves with the --vary before it, value for value "
                        "(e.g. --vary hopper.wall_angle=10,20 --with hopper.orifice_width=0.54,1.06)")
          ->take_all();
  sweep->add_option("--out", sweep_out, "Output directory: cases/<key>=<value>/ and sweep.csv, sweep.json, sweep.md");
  sweep->add_option("--threads", threads, "Threads for the OpenMP backend (default: all; with --jobs, per case)")
      ->check(CLI::Range(1, 4096));
  sweep->add_flag("--quiet", quiet, "No progress lines");
  sweep->add_flag("--no-report", sweep_no_report, "Skip each case's figures and report.md");
  int sweep_jobs = 1;
  sweep->add_option("--jobs", sweep_jobs,
                    "Cases run side by side, each a child `kdem run` with --threads threads (default: all cores / "
                    "jobs), its output in the case's run.log; the same results as one after another")
      ->check(CLI::Range(1, 4096));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (*analyze) {
    kdem::KokkosSession kokkos(1);
    try {
      kdem::AnalyzeOptions o;
      o.report_dir = report_dir;
      o.report = !no_report;
      if (bulk.size() == 2) o.bulk_lo = bulk[0], o.bulk_hi = bulk[1];
      const kdem::AnalyzeResult r = kdem::analyze_run(analyze_path, o);
      std::printf("kdem analyze: %d replicas; fields, fits and theory written into %s and summary.json%s%s\n",
                  r.replicas, analyze_path.c_str(), r.report_path.empty() ? "" : "; report: ",
                  r.report_path.c_str());
      return 0;
    } catch (const kdem::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "kdem analyze failed: %s\n", e.what());
      return 1;
    }
  }

  if (*sweep) {
    std::vector<kdem::SweepCasePlan> plan;
    try {  // every case validated before Kokkos starts
      // In the order given: each --with belongs to the --vary before it.
      std::vector<kdem::SweepParameter> parameters;
      size_t next_vary = 0, next_with = 0;
      for (const CLI::Option* given : sweep->parse_order()) {
        if (given != vary_option && given != with_option) continue;
        if ((given == vary_option ? next_vary >= vary.size() : next_with >= vary_with.size()))
          throw kdem::ConfigError("config error: kdem sweep: the order of --vary and --with could not be read back");
        if (given == vary_option) {
          parameters.push_back(kdem::parse_sweep_parameter(vary[next_vary++]));
          continue;
        }
        const std::string& w = vary_with[next_with++];
        if (parameters.empty())
          throw kdem::ConfigError("config error: --with '" + w + "' comes before any --vary; put it after the --vary " +
                                  "whose values it follows");
        kdem::add_co_varied_key(parameters.back(), w);
      }
      plan = kdem::plan_hopper_sweep(kdem::read_config_file(sweep_config), sweep_config, parameters);
    } catch (const kdem::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
    // Side by side, this process only analyses: one thread, so the cases' threads have the cores.
    kdem::KokkosSession kokkos(sweep_jobs > 1 ? 1 : threads);
    try {
      kdem::SweepOptions o;
      o.out_dir = sweep_out;
      o.progress = !quiet;
      o.reports = !sweep_no_report;
      o.jobs = sweep_jobs;
      if (sweep_jobs > 1) {
        o.kdem_executable = kdem::own_executable_path();
        const int cores = kdem::usable_cores();
        o.threads_per_job = threads > 0 ? threads : std::max(1, cores / sweep_jobs);
        // (One thread each has no barrier to spin at: more jobs than cores only share the cores.)
        if (o.threads_per_job > 1 && sweep_jobs * o.threads_per_job > cores)
          std::fprintf(stderr,
                       "warning: --jobs %d x %d threads is more than the %d cores kdem may use: OpenMP threads that "
                       "wait for a descheduled one can make each case many times slower (README, --threads)\n",
                       sweep_jobs, o.threads_per_job, cores);
      }
      const kdem::SweepResult r = kdem::run_hopper_sweep(plan, sweep_config, o);
      int complete = 0;
      for (const kdem::SweepCase& c : r.cases) complete += c.status == "complete";
      std::printf("kdem sweep: %d of %zu cases complete, %d failed; tables in %s/sweep.md, sweep.csv, sweep.json\n",
                  complete, r.cases.size(), r.failed, sweep_out.c_str());
      if (r.beverloo_fitted)
        std::printf("kdem sweep: Beverloo fit over %d orifice widths: C = %.4g +- %.2g, k = %.4g +- %.2g\n",
                    r.beverloo.line.points, r.beverloo.C.value, r.beverloo.C.se, r.beverloo.k.value, r.beverloo.k.se);
      if (r.interrupted) {
        std::fprintf(stderr, "kdem sweep: interrupted; run the same command again to continue\n");
        return 130;
      }
      return r.failed > 0 ? 1 : 0;
    } catch (const kdem::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "kdem sweep failed: %s\n", e.what());
      return 1;
    }
  }

  // Validate the config before starting Kokkos, so bad input never pays for (or crashes in) set-up.
  kdem::SceneConfig config;
  kdem::HopperConfig hopper;
  bool is_hopper = false;
  try {
    const std::string text = kdem::read_config_file(config_path);
    is_hopper = kdem::config_scene_kind(text, config_path) == "hopper";
    if (is_hopper)
      hopper = kdem::parse_hopper_config(text, config_path);
    else
      config = kdem::parse_scene_config(text, config_path);
  } catch (const kdem::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  for (const std::string& w : is_hopper ? hopper.warnings : config.warnings)
    std::fprintf(stderr, "warning: %s\n", w.c_str());

  kdem::KokkosSession kokkos(threads);
  const std::string kernel_warning =
      kdem::pair_kernel_backend_warning(kdem::pair_kernel_named(is_hopper ? hopper.pair_kernel : config.pair_kernel));
  if (!kernel_warning.empty()) std::fprintf(stderr, "warning: %s\n", kernel_warning.c_str());
  try {
    if (is_hopper) {
      kdem::StudyOptions options;
      options.out_dir = out_dir;
      options.progress = !quiet;
      options.resume = resume;
      const kdem::StudyResult r = kdem::run_hopper_study(hopper, options);
      std::printf("kdem run: hopper, %d of %ld replicas, m = %.4g +- %.2g (dimensionless), %.1f s, %.3g particle-steps/s; "
                  "output in %s\n",
                  r.replicas_done, hopper.replicas, r.m_dot_dimless, r.m_dot_dimless_se, r.wall_seconds,
                  r.particle_steps_per_second, out_dir.c_str());
      if (r.interrupted) {
        std::fprintf(stderr, "kdem run: interrupted; %s/hopper.h5 and summary.json are marked incomplete\n",
                     out_dir.c_str());
        return 130;
      }
      return 0;
    }
    kdem::RunOptions options;
    options.out_dir = out_dir;
    options.progress = !quiet;
    options.resume = resume;
    const kdem::RunResult r = kdem::run_scene(config, options);
    std::printf("kdem run: %ld steps, %d particles, %.2f s, %.3g particle-steps/s; output in %s\n", r.steps,
                r.particles, r.wall_seconds, r.particle_steps_per_second, out_dir.c_str());
    if (r.interrupted) {
      std::fprintf(stderr,
                   "kdem run: interrupted after step %ld of %ld; %s/run.json is marked incomplete; "
                   "continue with: kdem run %s --out %s --resume\n",
                   r.steps, config.steps, out_dir.c_str(), config_path.c_str(), out_dir.c_str());
      return 130;
    }
    return 0;
  } catch (const kdem::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "config error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kdem run failed: %s\n", e.what());
    return 1;
  }
}
