#include "kdem/hopper_config.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "kdem/config_reader.hpp"
#include "kdem/scene_config.hpp"

namespace kdem {

namespace {
// Upper bounds that keep derived counts far inside their integer types: a phase of at most 1e6 s
// and 1e15 steps (a long holds 9.2e18), a hopper of at most 1e9 particles (indices are int).
constexpr double kMaxSeconds = 1e6;
constexpr double kMaxSteps = 1e15;
constexpr double kMaxParticles = 1e9;
}  // namespace

double mean_particle_volume(double diameter, double p) {
  return M_PI / 6.0 * diameter * diameter * diameter * (1.0 + p * p);
}

std::string read_config_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config error: cannot open config file '" + path + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string config_scene_kind(const std::string& text, const std::string& source_name) {
  auto doc = parse_toml(text, source_name);
  const auto* node = doc->get("scene");
  if (!node) return "box";
  const auto* value = node->as_string();
  if (!value || (value->get() != "box" && value->get() != "hopper"))
    throw ConfigError("config error: scene: must be \"box\" or \"hopper\"");
  return value->get();
}

HopperConfig parse_hopper_config(const std::string& text, const std::string& source_name) {
  auto doc = parse_toml(text, source_name);
  toml::table resolved;
  TableReader root(*doc, "", resolved);
  HopperConfig c;
  root.string("scene", {"hopper"});
  {
    TableReader t = root.table("run", true);
    c.dt = t.number("dt", Range::positive(), 1e-6);
    c.seed = static_cast<uint64_t>(t.integer("seed", Range::non_negative(), 1));
    c.replicas = t.integer("replicas", Range::closed(1, 10000), 1);
    c.health_every = t.integer("health_every", Range::closed(0, 1e9), 100);
    c.max_overlap = t.number("max_overlap", {0.0, 1.0, true, false}, 0.1);
    t.finish();
  }
  {
    TableReader t = root.table("particles");
    c.diameter = t.number("diameter", Range::positive(), 0.1);
    c.polydispersity = t.number("polydispersity", Range::half_open(0.0, 1.0), 0.1);
    c.density = t.number("density", Range::positive(), 2.5);
    t.finish();
  }
  {
    TableReader t = root.table("hopper", true);
    c.orifice_width = t.number("orifice_width", Range::positive());
    c.wall_angle_deg = t.number("wall_angle", {0.0, 60.0, true, false});
    c.height = t.number("height", Range::positive());
    c.below_exit = t.number("below_exit", Range::positive(), 2.0);
    c.thickness = t.number("thickness", Range::positive());
    c.wall_mu = t.number("wall_mu", Range::non_negative(), 0.5);
    // The orifice must pass particles, and the periodic layer must hold the neighbour stencil.
    if (c.orifice_width <= c.diameter * (1.0 + c.polydispersity))
      t.fail("orifice_width", "= " + std::to_string(c.orifice_width) +
                                  " cm must exceed the largest particle diameter (" +
                                  std::to_string(c.diameter * (1.0 + c.polydispersity)) + " cm)");
    if (c.below_exit < 2.0 * c.diameter)
      t.fail("below_exit", "= " + std::to_string(c.below_exit) + " cm must be at least 2 diameters (" +
                               std::to_string(2.0 * c.diameter) + " cm)");
    t.finish();
  }
  {
    TableReader t = root.table("contact");
    read_contact_table(t, c.kn, c.kt, c.gamma_n, c.gamma_t, c.mu);
  }
  // The time step first: later checks (sample intervals) would only be symptoms of a wrong dt.
  const std::string dt_warning = check_collision_time_step(c.dt, c.diameter, c.polydispersity, c.density, c.kn, c.gamma_n);
  if (!dt_warning.empty()) c.warnings.push_back(dt_warning);
  if (c.wall_mu > 0.0 && !(c.kt > 0.0))
    throw ConfigError("config error: hopper.wall_mu = " + std::to_string(c.wall_mu) +
                      " needs [contact].kt > 0 (the wall friction history needs a spring)");
  {
    TableReader t = root.table("neighbor");
    c.skin = t.number("skin", Range::positive(), 0.2 * c.diameter);
    // The default is the engine's (kContactMarginPerSkin, kernels/kdem/contact_list.hpp; this library
    // is built without Kokkos); 0 turns the contact list off. Never changes a result.
    c.contact_margin = t.number("contact_margin", Range::closed(0.0, c.skin), c.skin / 8.0);
    c.reorder_every = t.integer("reorder_every", Range::closed(0, 1e9), 20);
    c.pair_kernel = t.string("pair_kernel", {"auto", "full_list", "colored"}, std::string("auto"));
    t.finish();
  }
  // The wedge's exit radius and wall length (hopper_geometry.hpp), which later tables are checked against.
  const double theta = c.wall_angle_deg * M_PI / 180.0;
  const double r0 = c.orifice_width / (2.0 * std::sin(theta));
  const double r_top = r0 + c.height / std::cos(theta);
  {
    TableReader t = root.table("protocol");
    c.solid_fraction = t.number("solid_fraction", {0.0, 0.74, true, false}, 0.6);
    // The paper's r_d = h0 + r0 - 2.6 cm; it must leave a bed above the orifice and stay in the hopper.
    const double r_d_default = c.height + r0 - 2.6;
    c.free_surface_radius = t.number("free_surface_radius", {r0, r_top, true, true},
                                     r_d_default > r0 ? std::optional<double>(r_d_default) : std::nullopt);
    c.fill_margin = t.number("fill_margin", Range::non_negative(), 3.0 * c.diameter);
    c.settle_ke = t.number("settle_ke", Range::positive(), 1e-4);
    c.settle_translational_only = t.string("settle_energy", {"total", "translational"}, "total") == "translational";
    c.settle_check_every = t.integer("settle_check_every", Range::closed(1, 1e9), 1000);
    c.settle_min_time = t.number("settle_min_time", Range::closed(0.0, kMaxSeconds), 0.05);
    c.settle_max_time = t.number("settle_max_time", {c.settle_min_time, kMaxSeconds, true, false}, 1.0);
    c.static_time = t.number("static_time", Range::closed(0.0, kMaxSeconds), 0.1);
    c.startup_taus = t.number("startup_taus", Range::closed(0.0, 1e6), 5.0);
    c.surface_drop = t.number("surface_drop", {0.0, c.free_surface_radius - r0, true, true}, 0.5);
    c.flow_max_time = t.number("flow_max_time", {0.0, kMaxSeconds, true, false}, 0.5);
    c.m_s_dimless = t.number("m_s_dimless", Range::positive(), 32.0);
    c.tau_dimless = t.number("tau_dimless", Range::positive(), 2.0);
    c.shaping_source = t.string("shaping_source", {"config", "first_replica"}, std::string("config"));
    c.flow_sample_every = t.integer("flow_sample_every", Range::closed(1, 1e9), 500);
    c.flow_bin = t.number("flow_bin", {0.0, kMaxSeconds, true, false}, 0.002);
    const double samples_per_bin = c.flow_bin / (c.flow_sample_every * c.dt);
    if (std::fabs(samples_per_bin - std::round(samples_per_bin)) > 1e-6 || std::round(samples_per_bin) < 1)
      t.fail("flow_bin", "= " + std::to_string(c.flow_bin) + " s must be a whole number (>= 1) of mass samples of " +
                             std::to_string(c.flow_sample_every * c.dt) + " s (flow_sample_every x dt)");
    c.remove_every = t.integer("remove_every", Range::closed(1, 1e9), 100);
    // Every phase's length in steps must fit the step counter.
    const double time_unit = std::sqrt(c.diameter / c.gravity);
    const std::pair<const char*, double> phase_seconds[] = {{"settle_max_time", c.settle_max_time},
                                                            {"static_time", c.static_time},
                                                            {"startup_taus", c.startup_taus * c.tau_dimless * time_unit},
                                                            {"flow_max_time", c.flow_max_time}};
    for (const auto& [key, seconds] : phase_seconds)
      if (seconds / c.dt > kMaxSteps) {
        std::ostringstream m;
        m << "makes a phase of " << seconds << " s, " << seconds / c.dt << " steps of dt = " << c.dt
          << " s; at most " << kMaxSteps << " steps";
        t.fail(key, m.str());
      }
    t.finish();
    // A hopper full to the top of its walls must stay countable in int indices.
    const double wedge_area = theta * r_top * r_top - r0 * r0 * std::sin(theta) * std::cos(theta);
    const double full = c.solid_fraction * wedge_area * c.thickness / mean_particle_volume(c.diameter, c.polydispersity);
    if (full > kMaxParticles) {
      std::ostringstream m;
      m << "config error: a hopper of hopper.height = " << c.height << " cm and hopper.thickness = " << c.thickness
        << " cm holds about " << full << " particles of particles.diameter = " << c.diameter << " cm; at most "
        << kMaxParticles;
      throw ConfigError(m.str());
    }
  }
  {
    TableReader t = root.table("fields");
    c.fields = t.boolean("enabled", true);
    c.field_dr = t.number("dr", {0.0, c.height, true, false}, 2.0 * c.diameter);
    // The analysis folds the angular bins about the centreline, so they must tile the wedge in an
    // even number; the default is the even tiling nearest to 1 degree.
    const int half_bins_default = std::max(1, static_cast<int>(std::lround(c.wall_angle_deg)));
    c.field_dtheta_deg = t.number("dtheta", {0.0, 2.0 * c.wall_angle_deg, true, false},
                                  c.wall_angle_deg / half_bins_default);
    const double bins = 2.0 * c.wall_angle_deg / c.field_dtheta_deg;
    if (std::fabs(bins - 2.0 * std::round(bins / 2.0)) > 1e-9) {  // the tolerance of the grid and the fold
      std::ostringstream m;
      m << "= " << c.field_dtheta_deg << " deg gives " << bins << " angular bins across the " << 2.0 * c.wall_angle_deg
        << " deg wedge; the fields are folded about the centreline, so it must be 2 x wall_angle / (an even "
        << "number), e.g. " << c.wall_angle_deg / half_bins_default << " (" << 2 * half_bins_default << " bins)";
      t.fail("dtheta", m.str());
    }
    c.field_sample_every = t.integer("sample_every", Range::closed(1, 1e9), 1000);
    t.finish();
  }
  {
    TableReader t = root.table("analysis");
    // The flowing bed's fits take the bins with r - r0 (in d_p) in [bulk_lo, bulk_hi] over the flow
    // collection, while the free surface falls from r_d to r_d - surface_drop. A range past r_d
    // fits bins that were empty all along: refused. One past r_d - surface_drop fits bins that
    // empty during the window: warned. The default is the paper's (20, 80), cut at that surface.
    const double bed_start = (c.free_surface_radius - r0) / c.diameter;
    const double bed_end = (c.free_surface_radius - c.surface_drop - r0) / c.diameter;
    c.bulk_lo = t.number("bulk_lo", Range::non_negative(), 20.0);
    if (c.bulk_lo >= bed_start) {
      std::ostringstream m;
      m << c.bulk_lo << (t.has("bulk_lo") ? "" : " (the default)") << " is above the free surface of the flowing bed (r_d - r0 = "
        << bed_start << " d_p): set [analysis] bulk_lo and bulk_hi below " << bed_end
        << " (the surface at the end of flow collection)";
      t.fail("bulk_lo", m.str());
    }
    const double default_hi = bed_end < 80.0 && bed_end > c.bulk_lo ? std::floor(bed_end * 10.0) / 10.0 : 80.0;
    c.bulk_hi = t.number("bulk_hi", {c.bulk_lo, 1e9, true, false}, std::max(default_hi, c.bulk_lo + 1.0));
    if (c.bulk_hi > bed_start) {
      std::ostringstream m;
      m << c.bulk_hi << " reaches above the free surface of the flowing bed (r_d - r0 = " << bed_start
        << " d_p, with protocol.free_surface_radius = " << c.free_surface_radius << " cm and r0 = " << r0
        << " cm): its bins hold no particles; lower it to at most " << bed_end
        << " (the surface at the end of flow collection) or raise protocol.free_surface_radius";
      t.fail("bulk_hi", m.str());
    }
    if (c.bulk_hi > bed_end) {
      std::ostringstream m;
      m << "[analysis].bulk_hi = " << c.bulk_hi << " reaches above the free surface at the end of flow collection (r_d - "
        << "surface_drop - r0 = " << bed_end << " d_p): the top bins of the bulk range empty while the flowing "
        << "bed's fields are collected";
      c.warnings.push_back(m.str());
    }
    c.wall_exclusion = t.number("wall_exclusion", Range::non_negative(), 2.0);
    t.finish();
  }
  {
    TableReader t = root.table("output");
    c.snapshots = t.boolean("snapshots", true);
    c.checkpoint_interval = t.number("checkpoint_interval", Range::non_negative(), 600.0);
    t.finish();
  }
  root.finish();
  c.resolved_toml = to_toml_string(resolved);
  return c;
}

}  // namespace kdem
