#include "kdem/hopper_analysis.hpp"

#include "kdem/config_patch.hpp"
#include "kdem/json_text.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "kdem/config_error.hpp"
#include "kdem/field_fits.hpp"
#include "kdem/h5_output.hpp"
#include "kdem/hopper_config.hpp"
#include "kdem/hopper_fields.hpp"
#include "kdem/hopper_geometry.hpp"
#include "kdem/hopper_protocol.hpp"
#include "kdem/hopper_study.hpp"
#include "kdem/hopper_theory.hpp"

#ifndef KDEM_SCRIPTS_DIR
#define KDEM_SCRIPTS_DIR "scripts"
#endif

namespace kdem {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The fields the analysis averages, with their dimensionless scale.
struct FieldSpec {
  const char* name;
  double scale;
};

std::vector<FieldSpec> field_specs(const HopperConfig& c) {
  const Scales s = dimensionless_scales(c);
  const double strain = 1.0 / s.time;
  return {{"phi", 1.0},           {"v_r", s.velocity},      {"v_theta", s.velocity},  {"sigma_rr", s.stress},
          {"sigma_tt", s.stress}, {"sigma_rt", s.stress},   {"D_rr", strain},         {"D_tt", strain},
          {"D_rt", strain},       {"inertial_number", 1.0}, {"internal_friction", 1.0}, {"gamma", 1.0},
          {"gamma_D", 1.0},       {"a_r", c.gravity}};
}

const std::vector<double>& field_by_name(const HopperFields& F, const std::string& name) {
  for (const auto& [n, v] : F.named())
    if (n == name) return *v;
  throw std::logic_error("unknown field " + name);
}

struct MeanField {
  std::vector<double> mean, se;
};

// Mean and standard error over replicas, bin by bin, of the finite values.
MeanField over_replicas(const std::vector<std::vector<double>>& per_replica, size_t bins) {
  MeanField m{std::vector<double>(bins, kNaN), std::vector<double>(bins, kNaN)};
  for (size_t b = 0; b < bins; ++b) {
    std::vector<double> v;
    for (const auto& r : per_replica)
      if (std::isfinite(r[b])) v.push_back(r[b]);
    if (v.empty()) continue;
    const MeanSe s = mean_and_se(v);
    m.mean[b] = s.mean;
    m.se[b] = v.size() >= 2 ? s.se : kNaN;
  }
  return m;
}

struct WindowResult {
  std::map<std::string, MeanField> fields;  // dimensionless
  StressRatioFit ratios;
  VelocityFit velocity;
  double phi_bulk = kNaN;
};

void write_fit_value(H5Output& h5, const std::string& g, const std::string& name, const FitValue& v) {
  h5.set_attribute(g, name, v.value);
  h5.set_attribute(g, name + "_se", v.se);
}

}  // namespace

AnalyzeResult analyze_run(const std::string& h5_path, const AnalyzeOptions& options) {
  if (!fs::exists(h5_path)) throw ConfigError("analyze: RUN.h5 = '" + h5_path + "' does not exist");
  H5Output h5 = [&]() {
    try {
      return H5Output(h5_path, H5Mode::append);
    } catch (const std::exception& e) {
      throw ConfigError(std::string("analyze: ") + e.what());
    }
  }();
  if (!h5.exists("/config") || !h5.exists("/replicas"))
    throw ConfigError("analyze: '" + h5_path + "' is not a kdem hopper run (no /config or /replicas)");
  // The run's config, with the bulk range given here put in before it is read: the reader checks
  // the range against the bed, and a run whose own range it refuses can still be analysed with one
  // it accepts.
  std::string config_text = h5.read_text("/config");
  const std::string source = h5_path + ":/config";
  if (std::isfinite(options.bulk_lo) || std::isfinite(options.bulk_hi)) {
    if (!(std::isfinite(options.bulk_lo) && std::isfinite(options.bulk_hi) && options.bulk_lo >= 0 &&
          options.bulk_hi > options.bulk_lo))
      throw ConfigError("analyze: --bulk LO HI needs 0 <= LO < HI (r - r0 in particle diameters)");
    config_text = config_with_value(config_text, source, "analysis.bulk_lo", options.bulk_lo);
    config_text = config_with_value(config_text, source, "analysis.bulk_hi", options.bulk_hi);
  }
  const HopperConfig c = parse_hopper_config(config_text, source);
  if (!h5.exists("/fields_grid"))
    throw ConfigError("analyze: '" + h5_path + "' has no fields: the run had [fields].enabled = false");
  const HopperGeometry geo(c.orifice_width, c.wall_angle_deg * M_PI / 180.0, c.height, c.below_exit, c.thickness);
  const PolarGrid grid = PolarGrid::for_hopper(geo, c.field_dr, c.field_dtheta_deg * M_PI / 180.0);
  if (h5.attribute_long("/fields_grid", "nr") != grid.spec.nr ||
      h5.attribute_long("/fields_grid", "ntheta") != grid.spec.ntheta)
    throw ConfigError("analyze: the field grid in '" + h5_path + "' does not match its config");
  const Scales sc = dimensionless_scales(c);
  const double d = c.diameter;
  const double r0 = geo.r0 / d;
  const std::vector<FieldSpec> specs = field_specs(c);

  // Replicas that ran every phase.
  std::vector<std::string> replicas;
  for (const std::string& name : h5.children("/replicas")) {
    const std::string g = "/replicas/" + name;
    if (h5.attribute_long(g, "complete") == 1 && h5.exists(g + "/fields/flowing/sums")) replicas.push_back(g);
  }
  if (replicas.empty()) throw ConfigError("analyze: '" + h5_path + "' holds no complete replica with fields");

  PolarGrid folded;
  std::map<std::string, WindowResult> windows;
  for (const std::string window : {"static", "flowing"}) {
    std::map<std::string, std::vector<std::vector<double>>> per_replica;
    std::vector<std::vector<double>> rt_tt, tt_rr;
    for (const std::string& g : replicas) {
      const std::string path = g + "/fields/" + window;
      if (!h5.exists(path + "/sums")) continue;
      FieldSums sums;
      sums.sums = h5.read_doubles(path + "/sums");
      sums.samples = h5.attribute_long(path, "samples");
      const FieldSums f = fold_about_centreline(sums, grid, folded);
      const HopperFields F = fields_from_sums(f, folded, d, c.density);
      for (const FieldSpec& s : specs) {
        std::vector<double> v = field_by_name(F, s.name);
        for (double& x : v) x /= s.scale;
        per_replica[s.name].push_back(std::move(v));
      }
      std::vector<double> a(F.s_rt.size()), b(F.s_rt.size());
      for (size_t k = 0; k < a.size(); ++k) {
        a[k] = F.s_tt[k] > 0 ? F.s_rt[k] / F.s_tt[k] : kNaN;
        b[k] = F.s_rr[k] > 0 ? F.s_tt[k] / F.s_rr[k] : kNaN;
      }
      rt_tt.push_back(a);
      tt_rr.push_back(b);
    }
    WindowResult& W = windows[window];
    const size_t bins = static_cast<size_t>(folded.bins());
    for (auto& [name, v] : per_replica) W.fields[name] = over_replicas(v, bins);
    const MeanField rt = over_replicas(rt_tt, bins), tt = over_replicas(tt_rr, bins);
    // Fit points: bins wholly inside the hopper (not cut by the exit plane) within the bulk range.
    std::vector<FieldPoint> p_rt, p_tt, p_v;
    double phi_sum = 0;
    int phi_n = 0;
    for (int ir = 0; ir < folded.spec.nr; ++ir) {
      const double r = folded.r_center(ir) / d;
      if (r - r0 < c.bulk_lo || r - r0 > c.bulk_hi) continue;
      for (int j = 0; j < folded.spec.ntheta; ++j) {
        const int b = ir * folded.spec.ntheta + j;
        const double r_lo = ir * folded.spec.dr, r_hi = r_lo + folded.spec.dr;
        const double full = (r_hi * r_hi - r_lo * r_lo) * folded.spec.dtheta * folded.thickness;  // both halves
        if (folded.volume[b] < 0.999 * full) continue;
        const double theta = folded.theta_center(j), theta_r = theta / geo.theta_w;
        p_rt.push_back({r, theta_r, rt.mean[b], rt.se[b]});
        p_tt.push_back({r, theta_r, tt.mean[b], tt.se[b]});
        const double phi = W.fields["phi"].mean[b];
        if (std::isfinite(phi)) phi_sum += phi, ++phi_n;
        // Velocity: leave out the bins within wall_exclusion of the wall.
        if (r * std::sin(geo.theta_w - theta) >= c.wall_exclusion)
          p_v.push_back({r, theta_r, W.fields["v_r"].mean[b], W.fields["v_r"].se[b]});
      }
    }
    W.phi_bulk = phi_n > 0 ? phi_sum / phi_n : kNaN;
    W.ratios = fit_stress_ratios(p_rt, p_tt, r0 + c.bulk_lo, r0 + c.bulk_hi);
    if (window == "flowing") W.velocity = fit_velocity(p_v, r0 + c.bulk_lo, r0 + c.bulk_hi);
  }

  // Write the averaged fields, fits and theory.
  const std::string A = "/analysis";
  h5.set_attribute(A, "replicas_used", static_cast<long>(replicas.size()));
  h5.set_attribute(A, "d_p_cm", d);
  h5.set_attribute(A, "theta_w_rad", geo.theta_w);
  h5.set_attribute(A, "r0", r0);
  h5.set_attribute(A, "r_d", c.free_surface_radius / d);
  const double r_s_mean = [&]() {
    double s = 0;
    for (const std::string& g : replicas) s += h5.attribute_double(g, "r_s_cm");
    return s / replicas.size() / d;
  }();
  h5.set_attribute(A, "r_s", r_s_mean);
  h5.set_attribute(A, "bulk_lo", c.bulk_lo);
  h5.set_attribute(A, "bulk_hi", c.bulk_hi);
  h5.set_attribute(A, "wall_exclusion", c.wall_exclusion);
  h5.set_attribute(A, "phi_bulk_static", windows["static"].phi_bulk);
  h5.set_attribute(A, "phi_bulk_flowing", windows["flowing"].phi_bulk);
  h5.set_attribute(A, "units", std::string("lengths in d_p, velocity sqrt(g d_p), stress rho_p g d_p, strain rate "
                                           "sqrt(g / d_p), acceleration g; fields folded about the centreline"));
  std::vector<double> rc, tc;
  for (int ir = 0; ir < folded.spec.nr; ++ir) rc.push_back(folded.r_center(ir) / d);
  for (int j = 0; j < folded.spec.ntheta; ++j) tc.push_back(folded.theta_center(j) / geo.theta_w);
  h5.write(A + "/r", rc, rc.size());
  h5.write(A + "/theta_r", tc, tc.size());

  // The run's statistics over replicas, as summary.json has them, in dimensionless units.
  std::vector<ReplicaFlow> flows;
  for (const std::string& g : replicas) flows.push_back(read_replica_flow(h5, g));
  const FlowOverReplicas stats = flow_over_replicas(flows);
  auto in_units = [](MeanSe s, double unit) {
    s.mean /= unit;
    s.se /= unit;
    return s;
  };
  const MeanSe m = in_units(stats.steady_rate, sc.mass_flow), ms = in_units(stats.m_s, sc.mass_flow),
               ta = in_units(stats.tau, sc.time);

  std::map<std::string, TheoryParams> theory;
  for (auto& [window, W] : windows) {
    const bool flowing = window == "flowing";
    const std::string g = A + "/" + window;
    for (const auto& [name, f] : W.fields) {
      h5.write(g + "/" + name, f.mean, folded.spec.nr, folded.spec.ntheta);
      h5.write(g + "/" + name + "_se", f.se, folded.spec.nr, folded.spec.ntheta);
    }
    const std::string fg = g + "/fits";
    write_fit_value(h5, fg, "mu_e", W.ratios.mu_e);
    write_fit_value(h5, fg, "K", W.ratios.K);
    write_fit_value(h5, fg, "alpha", W.ratios.alpha);
    h5.set_attribute(fg, "stress_points", static_cast<long>(W.ratios.normal_points));
    h5.set_attribute(fg, "r_lo", r0 + c.bulk_lo);
    h5.set_attribute(fg, "r_hi", r0 + c.bulk_hi);
    TheoryParams P{W.ratios.K.value, W.ratios.alpha.value, W.ratios.mu_e.value, 0.0, 0.0, W.phi_bulk,
                   geo.theta_w, flowing ? c.free_surface_radius / d : r_s_mean, r0, c.wall_mu};
    if (flowing) {
      write_fit_value(h5, fg, "a", W.velocity.a);
      write_fit_value(h5, fg, "F", W.velocity.F);
      h5.set_attribute(fg, "velocity_points", static_cast<long>(W.velocity.points_used));
      std::vector<double> vr, v0, v0se, Fr, Frse;
      for (const RadiusVelocityFit& k : W.velocity.per_radius) {
        vr.push_back(k.r), v0.push_back(k.v_r0.value), v0se.push_back(k.v_r0.se), Fr.push_back(k.F.value),
            Frse.push_back(k.F.se);
      }
      h5.write(fg + "/vfit_r", vr, vr.size());
      h5.write(fg + "/vfit_v_r0", v0, v0.size());
      h5.write(fg + "/vfit_v_r0_se", v0se, v0se.size());
      h5.write(fg + "/vfit_F", Fr, Fr.size());
      h5.write(fg + "/vfit_F_se", Frse, Frse.size());
      P.a = W.velocity.a.value;
      P.F = W.velocity.F.value;
    }
    theory[window] = P;
    // Theory curves: the centreline profiles and the angular functions.
    const std::string tg = g + "/theory";
    std::vector<double> r_t, srr, stt, vr_t;
    for (int k = 0; k <= 200; ++k) {
      const double r = r0 + (P.R - r0) * k / 200.0;
      r_t.push_back(r);
      srr.push_back(sigma_rr(r, 0.0, P, flowing));
      stt.push_back(sigma_thetatheta(r, 0.0, P, flowing));
      vr_t.push_back(flowing ? radial_velocity(r, 0.0, P) : 0.0);
    }
    h5.write(tg + "/r", r_t, r_t.size());
    h5.write(tg + "/sigma_rr", srr, srr.size());
    h5.write(tg + "/sigma_tt", stt, stt.size());
    if (flowing) h5.write(tg + "/v_r", vr_t, vr_t.size());
    std::vector<double> th, f, rt, tt, cl, cr;
    for (int k = 0; k <= 100; ++k) {
      const double t = k / 100.0;
      th.push_back(t);
      f.push_back(internal_friction(t, P));
      rt.push_back(-P.mu_e * t);
      tt.push_back(kappa(t, P));
      cl.push_back(flowing ? coaxiality_lhs(t, P) : kNaN);
      cr.push_back(coaxiality_rhs(t, P));
    }
    h5.write(tg + "/theta_r", th, th.size());
    h5.write(tg + "/internal_friction", f, f.size());
    h5.write(tg + "/rt_over_tt", rt, rt.size());
    h5.write(tg + "/tt_over_rr", tt, tt.size());
    h5.write(tg + "/coaxiality_lhs", cl, cl.size());
    h5.write(tg + "/coaxiality_rhs", cr, cr.size());
    h5.set_attribute(tg, "F_predicted", predicted_F(geo.theta_w, P.mu_e, P.K, coefficient_B_F(c.wall_mu)));
    h5.set_attribute(tg, "alpha_predicted", predicted_alpha(P.mu_e, P.K, coefficient_B_alpha(c.wall_mu, flowing)));
    h5.set_attribute(tg, "R", P.R);
    h5.set_attribute(tg, "phi", P.phi);
    if (flowing) h5.set_attribute(tg, "m_th", theory_mass_flow_rate(P, c.thickness / d));
  }
  const double m_th = theory_mass_flow_rate(theory["flowing"], c.thickness / d);
  const std::string mf = A + "/mass_flow";
  h5.set_attribute(mf, "m_dot", m.mean);
  h5.set_attribute(mf, "m_dot_se", m.se);
  h5.set_attribute(mf, "m_th", m_th);
  h5.set_attribute(mf, "C_m", m.mean / m_th);
  h5.set_attribute(mf, "m_s_fit", ms.mean);
  h5.set_attribute(mf, "m_s_fit_se", ms.se);
  h5.set_attribute(mf, "tau_fit", ta.mean);
  h5.set_attribute(mf, "tau_fit_se", ta.se);
  h5.set_attribute(A, "complete", 1L);
  h5.flush();

  // summary.json beside the run file: the fitted constants added (replacing an earlier analysis).
  const fs::path summary = fs::path(h5_path).parent_path() / "summary.json";
  std::string text;
  {
    std::ifstream in(summary);
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  const auto cut = text.find(",\n  \"analysis\":");
  if (cut != std::string::npos) text = text.substr(0, cut) + "\n}\n";
  const auto close = text.rfind('}');
  if (close == std::string::npos) throw std::runtime_error("analyze: cannot read " + summary.string());
  const WindowResult& Wf = windows["flowing"];
  const WindowResult& Ws = windows["static"];
  std::ostringstream add;
  auto pair = [&](const std::string& k, const FitValue& v) {
    add << ",\n  \"" << k << "\": " << json_number(v.value) << ",\n  \"" << k << "_se\": " << json_number(v.se);
  };
  add << ",\n  \"analysis\": {\"replicas\": " << replicas.size() << ", \"bulk_lo\": " << json_number(c.bulk_lo)
      << ", \"bulk_hi\": " << json_number(c.bulk_hi) << "}";
  pair("a", Wf.velocity.a);
  pair("F", Wf.velocity.F);
  pair("mu_e", Wf.ratios.mu_e);
  pair("K", Wf.ratios.K);
  pair("alpha", Wf.ratios.alpha);
  pair("mu_e_static", Ws.ratios.mu_e);
  pair("K_static", Ws.ratios.K);
  pair("alpha_static", Ws.ratios.alpha);
  add << ",\n  \"phi_bulk_flowing\": " << json_number(Wf.phi_bulk) << ",\n  \"phi_bulk_static\": "
      << json_number(Ws.phi_bulk) << ",\n  \"m_th_dimless\": " << json_number(m_th) << ",\n  \"C_m\": "
      << json_number(m.mean / m_th) << "\n";
  std::string body = text.substr(0, close);
  while (!body.empty() && (body.back() == '\n' || body.back() == ' ')) body.pop_back();
  {
    std::ofstream out(summary.string() + ".partial");
    out << body << add.str() << "}\n";
  }
  fs::rename(summary.string() + ".partial", summary);

  AnalyzeResult result;
  result.replicas = static_cast<int>(replicas.size());
  result.m_dot = m;
  result.m_s = ms;
  result.tau = ta;
  result.a = Wf.velocity.a;
  result.F = Wf.velocity.F;
  result.mu_e = Wf.ratios.mu_e;
  result.K = Wf.ratios.K;
  result.alpha = Wf.ratios.alpha;
  result.mu_e_static = Ws.ratios.mu_e;
  result.K_static = Ws.ratios.K;
  result.alpha_static = Ws.ratios.alpha;
  result.phi_flowing = Wf.phi_bulk;
  result.m_th = m_th;
  result.C_m = m.mean / m_th;
  result.D = c.orifice_width / d;
  result.beverloo_G = beverloo_G(theory["flowing"], c.thickness / d);
  { H5Output closed = std::move(h5); }  // closed before the report script reads the file
  if (options.report) {
    const std::string dir =
        options.report_dir.empty() ? (fs::path(h5_path).parent_path() / "report").string() : options.report_dir;
    const char* scripts = std::getenv("KDEM_SCRIPTS_DIR");
    const std::string script = std::string(scripts ? scripts : KDEM_SCRIPTS_DIR) + "/hopper-report";
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + h5_path + "' '" + dir + "'";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("analyze: the report script failed: " + cmd);
    result.report_path = (fs::path(dir) / "report.md").string();
  }
  return result;
}

}  // namespace kdem
