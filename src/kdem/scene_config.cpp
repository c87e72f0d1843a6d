#include "kdem/scene_config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "kdem/config_reader.hpp"

namespace kdem {

namespace {

double norm(const std::array<double, 3>& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

std::array<double, 3> unit(TableReader& t, const std::string& key, std::array<double, 3> a) {
  const double n = norm(a);
  if (!(n > 0.0)) t.fail(key, "[0, 0, 0] has no direction; give a non-zero vector");
  return {a[0] / n, a[1] / n, a[2] / n};
}

// Silbert et al. (2001) L3 parameters, as in the hopper study.
constexpr double kDefaultKn = 2.568e6;
constexpr double kDefaultGammaN = 5.094e3;

}  // namespace

void read_contact_table(TableReader& t, double& kn, double& kt, double& gamma_n, double& gamma_t, double& mu) {
  kn = t.number("kn", Range::positive(), kDefaultKn);
  kt = t.number("kt", Range::non_negative(), 2.0 / 7.0 * kn);
  gamma_n = t.number("gamma_n", Range::non_negative(), kDefaultGammaN);
  gamma_t = t.number("gamma_t", Range::non_negative(), 0.0);
  mu = t.number("mu", Range::non_negative(), 0.5);
  if (mu > 0.0 && !(kt > 0.0)) t.fail("kt", "must be > 0 when mu > 0 (the friction history needs a spring)");
  t.finish();
}

std::string check_collision_time_step(double dt, double diameter, double polydispersity, double density, double kn,
                                      double gamma_n) {
  // Stability: the binary collision time of the smallest pair must be resolved by >= 10 steps.
  const double d_min = diameter * (1.0 - polydispersity);
  const double m_min = density * M_PI / 6.0 * d_min * d_min * d_min;
  const double meff = 0.5 * m_min;
  const double w0sq = kn / meff - 0.25 * gamma_n * gamma_n;
  if (w0sq <= 0.0)
    throw ConfigError("config error: [contact].gamma_n = " + std::to_string(gamma_n) +
                      " is overdamped for the smallest pair (no collision time); reduce gamma_n below " +
                      std::to_string(2.0 * std::sqrt(kn / meff)));
  const double t_coll = M_PI / std::sqrt(w0sq);
  if (dt > t_coll / 10.0) {
    std::ostringstream m;
    m << "config error: [run].dt = " << dt << " s does not resolve the collision time of the smallest pair ("
      << t_coll << " s); allowed: dt <= " << t_coll / 10.0 << " s (a tenth of it; 1/50 is the usual choice)";
    throw ConfigError(m.str());
  }
  // Accuracy: beyond 1/25 of t_c the collisions are resolved but coarsely (the restitution and the
  // contact time drift; docs/accuracy-vs-cost.md). Allowed, with a warning.
  if (dt > t_coll / 25.0) {
    std::ostringstream m;
    m << "[run].dt = " << dt << " s is " << dt / t_coll << " of the smallest pair's collision time " << t_coll
      << " s: stable, but above 1/25 of it (the paper's 1e-6 s is about 1/43) collisions are resolved coarsely";
    return m.str();
  }
  return std::string();
}

SceneConfig parse_scene_config(const std::string& text, const std::string& source_name) {
  auto doc = parse_toml(text, source_name);
  toml::table resolved;
  TableReader root(*doc, "", resolved);
  SceneConfig c;
  root.string("scene", {"box"}, std::string("box"));

  {
    TableReader t = root.table("run", true);
    c.dt = t.number("dt", Range::positive(), 1e-6);
    c.steps = t.integer("steps", Range::non_negative());
    c.thermo_every = t.integer("thermo_every", Range::positive(), 1000);
    c.snapshot_every = t.integer("snapshot_every", Range::non_negative(), 0);
    c.seed = static_cast<uint64_t>(t.integer("seed", Range::non_negative(), 1));
    c.health_every = t.integer("health_every", Range::closed(0, 1e9), 100);
    c.max_overlap = t.number("max_overlap", {0.0, 1.0, true, false}, 0.1);
    c.checkpoint_interval = t.number("checkpoint_interval", Range::non_negative(), 600.0);
    t.finish();
  }
  {
    TableReader t = root.table("domain", true);
    c.lo = t.vec3("lo");
    c.hi = t.vec3("hi");
    for (int a = 0; a < 3; ++a)
      if (!(c.hi[a] > c.lo[a])) {
        std::ostringstream m;
        m << "hi[" << a << "] = " << c.hi[a] << " must be greater than lo[" << a << "] = " << c.lo[a];
        t.fail("hi", m.str());
      }
    c.periodic = t.bool3("periodic", std::array<bool, 3>{false, false, false});
    c.gravity = t.vec3("gravity", std::array<double, 3>{0.0, -981.0, 0.0});
    t.finish();
  }
  {
    TableReader t = root.table("particles", true);
    c.count = t.integer("count", Range::closed(1, 2.0e9));
    c.diameter = t.number("diameter", Range::positive(), 0.1);
    c.polydispersity = t.number("polydispersity", Range::half_open(0.0, 1.0), 0.1);
    c.density = t.number("density", Range::positive(), 2.5);
    c.insert_lo = t.vec3("insert_lo", c.lo);
    c.insert_hi = t.vec3("insert_hi", c.hi);
    for (int a = 0; a < 3; ++a) {
      if (!(c.insert_hi[a] > c.insert_lo[a]))
        t.fail("insert_hi", "must exceed insert_lo on every axis (axis " + std::to_string(a) + ")");
      if (c.insert_lo[a] < c.lo[a] || c.insert_hi[a] > c.hi[a])
        t.fail("insert_lo", "the insertion region must lie inside [domain] lo..hi (axis " + std::to_string(a) + ")");
    }
    c.initial_speed = t.number("initial_speed", Range::non_negative(), 0.0);
    t.finish();
  }
  {
    TableReader t = root.table("contact");
    read_contact_table(t, c.kn, c.kt, c.gamma_n, c.gamma_t, c.mu);
  }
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
  for (TableReader& t : root.tables("walls")) {
    WallConfig w;
    w.name = t.string("name", {}, t.path());
    w.point = t.vec3("point");
    w.normal = unit(t, "normal", t.vec3("normal"));
    w.bounded = t.has("along") || t.has("extent");
    if (w.bounded) {
      w.along = unit(t, "along", t.vec3("along"));
      const double d = w.along[0] * w.normal[0] + w.along[1] * w.normal[1] + w.along[2] * w.normal[2];
      if (std::fabs(d) > 1e-9) t.fail("along", "must be perpendicular to normal (dot product " + std::to_string(d) + ")");
      auto ext = t.numbers("extent", Range::any(), {});
      if (ext.size() != 2 || !(ext[1] > ext[0]))
        t.fail("extent", "must be [s_lo, s_hi] with s_hi > s_lo (distances along `along` from `point`)");
      w.s_lo = ext[0];
      w.s_hi = ext[1];
    }
    w.mu = t.number("mu", Range::non_negative(), c.mu);
    w.active = t.boolean("active", true);
    w.toggle_at = t.numbers("toggle_at", Range::non_negative(), {});
    for (size_t k = 1; k < w.toggle_at.size(); ++k)
      if (!(w.toggle_at[k] > w.toggle_at[k - 1])) t.fail("toggle_at", "times must be strictly increasing");
    if (w.mu > 0.0 && !(c.kt > 0.0)) t.fail("mu", "wall friction needs [contact].kt > 0");
    t.finish();
    c.walls.push_back(w);
  }
  if (c.walls.size() > 32)
    throw ConfigError("config error: [[walls]]: " + std::to_string(c.walls.size()) + " walls given; at most 32 are supported");
  root.finish();

  const std::string dt_warning = check_collision_time_step(c.dt, c.diameter, c.polydispersity, c.density, c.kn, c.gamma_n);
  if (!dt_warning.empty()) c.warnings.push_back(dt_warning);

  c.resolved_toml = to_toml_string(resolved);
  return c;
}

SceneConfig load_scene_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config error: cannot open config file '" + path + "'");
  std::stringstream s;
  s << in.rdbuf();
  return parse_scene_config(s.str(), path);
}

}  // namespace kdem
