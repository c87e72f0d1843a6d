#include "kdem/hopper_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "kdem/child_processes.hpp"
#include "kdem/config_error.hpp"
#include "kdem/config_patch.hpp"
#include "kdem/h5_output.hpp"
#include "kdem/hopper_config.hpp"
#include "kdem/hopper_protocol.hpp"
#include "kdem/hopper_study.hpp"
#include "kdem/interrupt.hpp"
#include "kdem/json_text.hpp"
#include "kdem/version.hpp"

namespace kdem {

namespace fs = std::filesystem;

namespace {

// "table.key=v1,v2,..." as given to `option` (--vary or --with).
SweepKey parse_key_values(const std::string& argument, const char* option) {
  const auto fail = [&](const std::string& why) {
    throw ConfigError(std::string("config error: ") + option + " '" + argument + "': " + why +
                      " (expected table.key=v1,v2,..., e.g. hopper.orifice_width=0.6,0.8,1.0)");
  };
  const size_t eq = argument.find('=');
  if (eq == std::string::npos || eq == 0) fail("no '='");
  SweepKey p;
  p.key = argument.substr(0, eq);
  std::stringstream list(argument.substr(eq + 1));
  std::string item;
  while (std::getline(list, item, ',')) {
    size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v)) fail("'" + item + "' is not a finite number");
    p.values.push_back(v);
  }
  if (p.values.empty()) fail("no values");
  return p;
}

}  // namespace

SweepParameter parse_sweep_parameter(const std::string& argument) {
  SweepKey k = parse_key_values(argument, "--vary");
  return {std::move(k.key), std::move(k.values), {}};
}

void add_co_varied_key(SweepParameter& parameter, const std::string& argument) {
  SweepKey k = parse_key_values(argument, "--with");
  const auto fail = [&](const std::string& why) {
    throw ConfigError("config error: --with '" + argument + "': " + why +
                      " (a --with key moves with the --vary before it, value for value)");
  };
  if (k.values.size() != parameter.values.size())
    fail(std::to_string(k.values.size()) + " values, but --vary " + parameter.key + " has " +
         std::to_string(parameter.values.size()));
  bool repeated = k.key == parameter.key;
  for (const SweepKey& w : parameter.with) repeated = repeated || w.key == k.key;
  if (repeated) fail(k.key + " is varied by that --vary already");
  parameter.with.push_back(std::move(k));
}

namespace {

std::string file_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The shortest text that reads back as `value`: distinct values never share a case folder. An
// integer is written out in full (10, not 1e+01).
std::string shortest_text(double value) {
  char v[64];
  if (written_as_integer(value)) {
    std::snprintf(v, sizeof v, "%.0f", value);
    return v;
  }
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(v, sizeof v, "%.*g", digits, value);
    if (std::strtod(v, nullptr) == value) break;
  }
  return v;
}

std::string setting_name(const std::string& key, double value) { return key + "=" + shortest_text(value); }

// "key=value", and "+key2=value2" for each key varied with it: the case's folder and its name in messages.
std::string case_name(const std::string& key, double value, const std::vector<SweepSetting>& with) {
  std::string name = setting_name(key, value);
  for (const SweepSetting& w : with) name += "+" + setting_name(w.key, w.value);
  return name;
}

// The same for a planned or a run case (both carry key, value and with).
template <class Case>
std::string case_name(const Case& c) {
  return case_name(c.key, c.value, c.with);
}

// The keys varied with the parameter, as "key=value; key=value" (empty when none).
std::string with_text(const std::vector<SweepSetting>& with) {
  std::string t;
  for (const SweepSetting& w : with) t += (t.empty() ? "" : "; ") + setting_name(w.key, w.value);
  return t;
}

// The config.resolved.toml a study writes, without its header line (which names the kdem version).
std::string resolved_config_in(const fs::path& dir) {
  const std::string text = file_text(dir / "config.resolved.toml");
  const size_t eol = text.find('\n');
  return eol == std::string::npos ? std::string() : text.substr(eol + 1);
}

// Whether two resolved configs describe the same simulation: [analysis] only tells kdem analyze
// where to fit, so a case folder run with another bulk range is reused and analysed anew.
bool same_simulation(const std::string& a, const std::string& b) {
  return config_without_table(a, "config.resolved.toml", "analysis") ==
         config_without_table(b, "config.resolved.toml", "analysis");
}

// Whether the folder holds a finished study: hopper.h5's root says complete = 1. (Not a search of
// summary.json for "complete": true, which an interrupted study's finished replicas also carry.)
bool holds_complete_run(const fs::path& dir) {
  if (!fs::exists(dir / "config.resolved.toml") || !fs::exists(dir / "hopper.h5")) return false;
  try {
    const H5Output h5((dir / "hopper.h5").string(), H5Mode::read);
    return h5.attribute_long("/", "complete") == 1;
  } catch (const std::exception&) {  // a file left unreadable by a crash: not complete
    return false;
  }
}

bool holds_checkpoint(const fs::path& dir) {
  return fs::exists(dir / ".hopper.checkpoint.h5") || fs::exists(dir / ".hopper.state.h5");
}

// Every replica's warnings in the folder's hopper.h5, in replica order.
std::vector<std::string> replica_warnings(const fs::path& dir) {
  std::vector<std::string> all;
  const H5Output h5((dir / "hopper.h5").string(), H5Mode::read);
  for (const std::string& name : h5.children("/replicas")) {
    const std::string g = "/replicas/" + name + "/warnings";
    if (!h5.exists(g)) continue;
    for (const std::string& w : h5.read_strings(g)) all.push_back(w);
  }
  return all;
}

// Runs the case's study unless its folder already holds a complete run of this config; resumes
// from a checkpoint when there is one. Returns the study's interrupted flag.
bool run_case(const HopperConfig& config, const fs::path& dir, bool progress) {
  if (holds_complete_run(dir)) return false;
  StudyOptions o;
  o.out_dir = dir.string();
  o.progress = progress;
  o.resume = holds_checkpoint(dir);
  return run_hopper_study(config, o).interrupted;
}

// How a case's run ended when it ran as a child process: "" (complete), "interrupted", "not run"
// (an interrupt came first), or "failed: <why>".
using RunEnd = std::string;

// The cases `to_run` (indices into plan) as child `kdem run`s, options.jobs at a time.
std::map<size_t, RunEnd> run_cases_side_by_side(const std::vector<SweepCasePlan>& plan,
                                                const std::vector<SweepCase>& cases, const std::vector<size_t>& to_run,
                                                const SweepOptions& o) {
  std::map<size_t, RunEnd> end;
  std::vector<ChildCommand> commands;
  std::vector<size_t> which;
  for (size_t i : to_run) {
    const fs::path dir(cases[i].dir);
    if (holds_complete_run(dir)) {
      end[i] = "";
      continue;
    }
    ChildCommand c;
    c.argv = {o.kdem_executable, "run", (dir / "config.toml").string(), "--out", dir.string(), "--threads",
              std::to_string(o.threads_per_job)};
    if (!o.progress) c.argv.push_back("--quiet");  // else its progress line goes to the log, and is shown below
    if (holds_checkpoint(dir)) c.argv.push_back("--resume");
    c.log_path = (dir / "run.log").string();
    commands.push_back(std::move(c));
    which.push_back(i);
  }
  if (o.progress)
    std::fprintf(stderr, "kdem sweep: %zu of %zu cases to run, %d at a time, %d thread%s each\n", commands.size(),
                 to_run.size(), o.jobs, o.threads_per_job, o.threads_per_job == 1 ? "" : "s");
  const auto name = [&](size_t c) { return case_name(plan[which[c]]); };
  ChildCallbacks on;
  if (o.progress) {
    on.started = [&](size_t c) {
      std::fprintf(stderr, "kdem sweep: started %s (log: %s)\n", name(c).c_str(), commands[c].log_path.c_str());
    };
    on.exited = [&](size_t c, const ChildOutcome& r) {
      std::fprintf(stderr, "kdem sweep: %s ended after %.0f s, exit status %d: %s\n", name(c).c_str(), r.seconds,
                   r.exit_code, r.last_line.c_str());
    };
    on.running = [&](size_t c, const std::string& line) {  // each running case's progress line, once a minute
      std::fprintf(stderr, "kdem sweep: %s: %s\n", name(c).c_str(), line.c_str());
    };
  }
  const std::vector<ChildOutcome> outcomes = run_child_processes(commands, o.jobs, on);
  for (size_t c = 0; c < commands.size(); ++c) {
    const ChildOutcome& r = outcomes[c];
    const size_t i = which[c];
    if (!r.started) end[i] = "not run";
    else if (r.exit_code == 130) end[i] = "interrupted";
    else if (r.exit_code == 0) end[i] = "";
    else end[i] = "failed: " + (r.last_line.empty() ? "kdem run exited with status " + std::to_string(r.exit_code)
                                                    : r.last_line);
  }
  return end;
}

struct Column {
  const char* name;
  FitValue (*get)(const AnalyzeResult&);
};

FitValue fv(double value, double se) {
  FitValue f;
  f.value = value;
  f.se = se;
  return f;
}

// The tabulated constants: each with its standard error (NaN where it has none).
const std::vector<Column>& columns() {
  static const std::vector<Column> c = {
      {"m_dot", [](const AnalyzeResult& r) { return fv(r.m_dot.mean, r.m_dot.se); }},
      {"m_s", [](const AnalyzeResult& r) { return fv(r.m_s.mean, r.m_s.se); }},
      {"tau", [](const AnalyzeResult& r) { return fv(r.tau.mean, r.tau.se); }},
      {"a", [](const AnalyzeResult& r) { return r.a; }},
      {"F", [](const AnalyzeResult& r) { return r.F; }},
      {"mu_e", [](const AnalyzeResult& r) { return r.mu_e; }},
      {"K", [](const AnalyzeResult& r) { return r.K; }},
      {"alpha", [](const AnalyzeResult& r) { return r.alpha; }},
      {"mu_e_static", [](const AnalyzeResult& r) { return r.mu_e_static; }},
      {"K_static", [](const AnalyzeResult& r) { return r.K_static; }},
      {"alpha_static", [](const AnalyzeResult& r) { return r.alpha_static; }},
      {"phi", [](const AnalyzeResult& r) { return fv(r.phi_flowing, NAN); }},
      {"m_th", [](const AnalyzeResult& r) { return fv(r.m_th, NAN); }},
      {"C_m", [](const AnalyzeResult& r) { return fv(r.C_m, NAN); }},
      {"D", [](const AnalyzeResult& r) { return fv(r.D, NAN); }},
      {"G", [](const AnalyzeResult& r) { return fv(r.beverloo_G, NAN); }},
  };
  return c;
}

std::string csv_number(double v) {
  char s[40];
  std::snprintf(s, sizeof s, "%.10g", v);
  return s;
}

void write_tables(const fs::path& out, const std::string& base_name, const SweepResult& r) {
  {
    std::ofstream csv(out / "sweep.csv.partial");
    csv << "parameter,value,with,case_dir,status,warnings,replicas";
    for (const Column& c : columns()) csv << "," << c.name << "," << c.name << "_se";
    csv << "\n";
    for (const SweepCase& k : r.cases) {
      std::string status = k.status;
      for (char& ch : status)
        if (ch == ',' || ch == '\n') ch = ';';
      csv << k.key << "," << csv_number(k.value) << "," << with_text(k.with) << "," << k.dir << "," << status << ","
          << k.warnings.size() << ","
          << (k.status == "complete" ? k.constants.replicas : 0);
      for (const Column& c : columns()) {
        const FitValue v = k.status == "complete" ? c.get(k.constants) : FitValue{};
        csv << "," << csv_number(v.value) << "," << csv_number(v.se);
      }
      csv << "\n";
    }
  }
  fs::rename(out / "sweep.csv.partial", out / "sweep.csv");

  auto fit_json = [](const BeverlooFit& f) {
    return "{\"C\": " + json_number(f.C.value) + ", \"C_se\": " + json_number(f.C.se) + ", \"k\": " +
           json_number(f.k.value) + ", \"k_se\": " + json_number(f.k.se) + ", \"points\": " +
           std::to_string(f.line.points) + ", \"chi2\": " + json_number(f.line.chi2) + ", \"dof\": " +
           std::to_string(f.line.dof) + "}";
  };
  {
    std::ofstream j(out / "sweep.json.partial");
    j << "{\n  \"kdem_version\": " << json_string(kVersion) << ", \"git_hash\": " << json_string(kGitHash)
      << ",\n  \"base_config\": " << json_string(base_name) << ",\n  \"complete\": "
      << (!r.interrupted && r.failed == 0 ? "true" : "false") << ",\n  \"units\": "
      << json_string("dimensionless (hopper-study.md section 1); value in the config's units") << ",\n  \"cases\": [";
    for (size_t i = 0; i < r.cases.size(); ++i) {
      const SweepCase& k = r.cases[i];
      j << (i ? ",\n" : "\n") << "    {\"parameter\": " << json_string(k.key) << ", \"value\": " << json_number(k.value)
        << ", \"with\": {";
      for (size_t w = 0; w < k.with.size(); ++w)
        j << (w ? ", " : "") << json_string(k.with[w].key) << ": " << json_number(k.with[w].value);
      j << "}, \"dir\": " << json_string(k.dir) << ", \"status\": " << json_string(k.status) << ", \"warnings\": [";
      for (size_t w = 0; w < k.warnings.size(); ++w) j << (w ? ", " : "") << json_string(k.warnings[w]);
      j << "]";
      if (k.status == "complete") {
        j << ", \"replicas\": " << k.constants.replicas;
        for (const Column& c : columns()) {
          const FitValue v = c.get(k.constants);
          j << ", \"" << c.name << "\": " << json_number(v.value) << ", \"" << c.name << "_se\": " << json_number(v.se);
        }
      }
      j << "}";
    }
    j << "\n  ]";
    if (r.beverloo_fitted)
      j << ",\n  \"beverloo\": " << fit_json(r.beverloo) << ",\n  \"beverloo_plain\": " << fit_json(r.beverloo_plain);
    j << "\n}\n";
  }
  fs::rename(out / "sweep.json.partial", out / "sweep.json");

  {
    std::ofstream md(out / "sweep.md.partial");
    auto pm = [](const FitValue& v) {
      char s[64];
      if (!std::isfinite(v.value)) return std::string("-");
      if (std::isfinite(v.se)) std::snprintf(s, sizeof s, "%.4g +- %.2g", v.value, v.se);
      else std::snprintf(s, sizeof s, "%.4g", v.value);
      return std::string(s);
    };
    md << "# Parametric sweep about " << base_name << "\n\n"
       << "kdem " << kVersion << " (" << kGitHash << "). Dimensionless constants (hopper-study.md §1, §6), "
       << "mean +- standard error over replicas (m, m_s, tau) or the fit's standard error.\n\n"
       << "| parameter | value | with | status | warnings | replicas | m | m_s | tau | a | F | mu_e | K | alpha | K static "
          "| C_m |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const SweepCase& k : r.cases) {
      const bool ok = k.status == "complete";
      const AnalyzeResult& c = k.constants;
      md << "| " << k.key << " | " << csv_number(k.value) << " | " << with_text(k.with) << " | " << k.status << " | "
         << k.warnings.size() << " | " << (ok ? c.replicas : 0);
      if (ok)
        md << " | " << pm(fv(c.m_dot.mean, c.m_dot.se)) << " | " << pm(fv(c.m_s.mean, c.m_s.se)) << " | "
           << pm(fv(c.tau.mean, c.tau.se)) << " | " << pm(c.a) << " | " << pm(c.F) << " | " << pm(c.mu_e) << " | "
           << pm(c.K) << " | " << pm(c.alpha) << " | " << pm(c.K_static) << " | " << pm(fv(c.C_m, NAN)) << " |\n";
      else
        md << " | - | - | - | - | - | - | - | - | - | - |\n";
    }
    // Each case's warnings once, under the table: a case that ran with one (a shaping estimate too
    // low left its bed shallower than r_d) is not quite the case its config describes.
    std::set<std::string> listed;  // case folders; cases that share one share its warnings
    bool heading = false;
    for (const SweepCase& k : r.cases) {
      if (k.warnings.empty() || !listed.insert(k.dir).second) continue;
      if (!heading) md << "\nWarnings of the runs (each case's replicas, hopper.h5):\n\n";
      heading = true;
      md << "- " << case_name(k) << ":\n";
      for (const std::string& w : k.warnings) md << "  - " << w << "\n";
    }
    if (r.beverloo_fitted) {
      md << "\nBeverloo fit over the orifice widths, (m / G)^(2/3) = C^(2/3) (D - k): C = " << pm(r.beverloo.C)
         << ", k = " << pm(r.beverloo.k) << " (" << r.beverloo.line.points << " cases); with G = 1 (m = C (D - k)^(3/2)): C = "
         << pm(r.beverloo_plain.C) << ", k = " << pm(r.beverloo_plain.k) << ".\n";
    }
  }
  fs::rename(out / "sweep.md.partial", out / "sweep.md");
}

}  // namespace

std::vector<SweepCasePlan> plan_hopper_sweep(const std::string& base_text, const std::string& base_name,
                                             const std::vector<SweepParameter>& vary) {
  if (vary.empty()) throw ConfigError("config error: kdem sweep: give at least one --vary table.key=v1,v2,...");
  std::vector<SweepCasePlan> plan;
  for (const SweepParameter& p : vary)
    for (size_t i = 0; i < p.values.size(); ++i) {
      SweepCasePlan k{p.key, p.values[i], {}, {}, {}};
      for (const SweepKey& w : p.with) k.with.push_back({w.key, w.values.at(i)});
      const std::string id = case_name(k);
      const std::string name = base_name + " with " + id;
      k.text = config_with_value(base_text, base_name, k.key, k.value);
      for (const SweepSetting& w : k.with) k.text = config_with_value(k.text, name, w.key, w.value);
      if (config_scene_kind(k.text, name) != "hopper")
        throw ConfigError("config error: kdem sweep: " + base_name + " is not a hopper config (scene = \"hopper\")");
      try {
        k.config = parse_hopper_config(k.text, name);
      } catch (const ConfigError& e) {
        throw ConfigError(std::string(e.what()) + " (in the sweep's case " + id + ")");
      }
      for (const std::string& w : k.config.warnings)
        std::fprintf(stderr, "warning: case %s: %s\n", id.c_str(), w.c_str());
      plan.push_back(std::move(k));
    }
  return plan;
}

SweepResult run_hopper_sweep(const std::vector<SweepCasePlan>& plan, const std::string& base_name,
                             const SweepOptions& o) {
  using Planned = SweepCasePlan;
  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out / "cases", ec);
  if (ec) throw ConfigError("config error: --out = '" + o.out_dir + "': the output directory cannot be created");

  InterruptGuard guard;  // Ctrl-C between two cases stops the sweep there
  SweepResult result;
  std::map<std::string, std::string> dir_of_config;  // identical configs run once
  std::vector<bool> first_with_config;
  for (const Planned& k : plan) {
    auto [it, fresh] =
        dir_of_config.emplace(k.config.resolved_toml, (out / "cases" / case_name(k)).string());
    result.cases.push_back({k.key, k.value, k.with, it->second, "not run", {}, {}});
    first_with_config.push_back(fresh);
    // A folder from an earlier sweep must hold this case's config: resumed or reused, it would
    // otherwise mix two studies.
    if (fresh && fs::exists(fs::path(it->second) / "config.resolved.toml") &&
        !same_simulation(resolved_config_in(it->second), k.config.resolved_toml))
      throw ConfigError("config error: kdem sweep: '" + it->second +
                        "' holds a run of another configuration (the base config changed?); choose another --out");
  }
  // Each case's folder and config.toml, before any case runs.
  for (size_t i = 0; i < plan.size(); ++i) {
    if (!first_with_config[i]) continue;
    const Planned& k = plan[i];
    fs::create_directories(result.cases[i].dir, ec);
    if (ec) throw ConfigError("config error: --out = '" + o.out_dir + "': cannot create " + result.cases[i].dir);
    std::ofstream(fs::path(result.cases[i].dir) / "config.toml")
        << "# " << base_name << " with " << case_name(k) << " (kdem sweep)\n" << k.text;
  }
  // Side by side: every case's run first (as child processes), then the analyses in order.
  std::map<size_t, RunEnd> ran;
  if (o.jobs > 1) {
    if (o.kdem_executable.empty()) throw std::logic_error("run_hopper_sweep: jobs > 1 needs kdem_executable");
    std::vector<size_t> to_run;
    for (size_t i = 0; i < plan.size(); ++i)
      if (first_with_config[i]) to_run.push_back(i);
    ran = run_cases_side_by_side(plan, result.cases, to_run, o);
    result.interrupted = result.interrupted || interrupt_requested();
  }
  for (size_t i = 0; i < plan.size(); ++i) {
    SweepCase& sc = result.cases[i];
    const Planned& k = plan[i];
    if (!first_with_config[i]) {  // the same config as an earlier case (the base value of another parameter)
      const SweepCase& same = *std::find_if(result.cases.begin(), result.cases.begin() + i,
                                            [&](const SweepCase& c) { return c.dir == sc.dir; });
      sc.status = same.status;
      sc.constants = same.constants;
      sc.warnings = same.warnings;
      continue;
    }
    if (o.jobs > 1) {
      const RunEnd& end = ran.at(i);
      if (end == "interrupted" || end == "not run") {  // (cases whose runs did complete are analysed still)
        sc.status = end;
        result.interrupted = true;
        continue;
      }
      if (!end.empty()) {
        sc.status = end;
        ++result.failed;
        continue;
      }
      if (interrupt_requested()) {  // Ctrl-C after the runs: the analyses wait for the next sweep
        sc.status = "not analysed (interrupted)";
        result.interrupted = true;
        continue;
      }
    } else if (result.interrupted || interrupt_requested()) {
      result.interrupted = true;
      continue;
    }
    if (o.progress && o.jobs <= 1)
      std::fprintf(stderr, "kdem sweep: case %zu of %zu: %s in %s\n", i + 1, plan.size(),
                   case_name(k).c_str(), sc.dir.c_str());
    try {
      if (o.jobs <= 1 && run_case(k.config, sc.dir, o.progress)) {
        sc.status = "interrupted";
        result.interrupted = true;
        continue;
      }
      AnalyzeOptions a;
      a.report = o.reports;
      a.bulk_lo = k.config.bulk_lo;  // this sweep's range, whatever the folder's run was analysed with
      a.bulk_hi = k.config.bulk_hi;
      sc.constants = analyze_run((fs::path(sc.dir) / "hopper.h5").string(), a);
      sc.warnings = replica_warnings(sc.dir);
      sc.status = "complete";
    } catch (const std::exception& e) {  // this case's (a phase missed its criterion, the fill did not fit, ...)
      sc.status = std::string("failed: ") + e.what();
      ++result.failed;
      if (o.progress) std::fprintf(stderr, "kdem sweep: case %zu failed: %s\n", i + 1, e.what());
    }
  }

  std::vector<double> D, m, m_se, G;
  std::map<std::string, bool> seen;
  for (const SweepCase& c : result.cases)
    if (c.key == "hopper.orifice_width" && c.status == "complete" && !seen[c.dir]) {
      seen[c.dir] = true;
      D.push_back(c.constants.D);
      m.push_back(c.constants.m_dot.mean);
      m_se.push_back(c.constants.m_dot.se);
      G.push_back(c.constants.beverloo_G);
    }
  if (D.size() >= 3) {
    result.beverloo_fitted = true;
    result.beverloo = fit_beverloo(D, m, m_se, G);
    result.beverloo_plain = fit_beverloo(D, m, m_se, std::vector<double>(D.size(), 1.0));
  }
  write_tables(out, base_name, result);
  if (o.reports) {  // figures; the tables are written already, so a missing matplotlib costs only them
    const char* scripts = std::getenv("KDEM_SCRIPTS_DIR");
    const std::string cmd = "/usr/bin/python3 '" + std::string(scripts ? scripts : KDEM_SCRIPTS_DIR) +
                            "/sweep-report' '" + (out / "sweep.json").string() + "' > /dev/null";
    if (std::system(cmd.c_str()) != 0)
      std::fprintf(stderr, "kdem sweep: warning: the figures were not made (%s failed)\n", cmd.c_str());
  }
  return result;
}

}  // namespace kdem
