#include "kdem/runner.hpp"

#include "kdem/id_order_sum.hpp"
#include "kdem/interrupt.hpp"

#include <Kokkos_Core.hpp>
#include <Kokkos_Timer.hpp>
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <unistd.h>

#include "kdem/config_error.hpp"
#include "kdem/scene.hpp"
#include "kdem/version.hpp"

namespace kdem {

namespace fs = std::filesystem;

void write_particles_csv(const std::string& path, const HostParticles& p, const Box& box) {
  std::vector<int> order(p.n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return p.id(a) < p.id(b); });
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  std::fprintf(f, "id,radius,mass,x,y,z,vx,vy,vz,wx,wy,wz\n");
  for (int i : order) {
    std::fprintf(f, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", p.id(i), p.radius(i),
                 p.mass(i), box.wrap(p.x(i, 0), 0), box.wrap(p.x(i, 1), 1), box.wrap(p.x(i, 2), 2), p.v(i, 0), p.v(i, 1),
                 p.v(i, 2), p.omega(i, 0), p.omega(i, 1), p.omega(i, 2));
  }
  if (std::fclose(f) != 0) throw std::runtime_error("error writing " + path);
}

std::string provenance_json() {
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  std::ostringstream s;
  s << "{\"kdem_version\": \"" << kVersion << "\", \"git_hash\": \"" << kGitHash << "\", \"kokkos_version\": "
    << KOKKOS_VERSION << ", \"execution_space\": \"" << ExecSpace::name()
    << "\", \"concurrency\": " << ExecSpace().concurrency() << ", \"host\": \"" << host << "\"}";
  return s.str();
}

double particle_kinetic_energy(const HostParticles& h, int i, bool with_spin) {
  double v2 = 0, w2 = 0;
  for (int a = 0; a < 3; ++a) v2 += h.v(i, a) * h.v(i, a), w2 += h.omega(i, a) * h.omega(i, a);
  return 0.5 * h.mass(i) * v2 + (with_spin ? 0.5 * 0.4 * h.mass(i) * h.radius(i) * h.radius(i) * w2 : 0.0);
}

double host_kinetic_energy(const HostParticles& h) {
  // Summed on the host in id order (id_order_sum.hpp): independent of the thread count and of the
  // particles' order in memory.
  IdOrderSum ke;
  for (int i = 0; i < h.n; ++i) ke.add(h.id(i), particle_kinetic_energy(h, i, true));
  return ke.total();
}

double host_translational_energy(const HostParticles& h) {
  IdOrderSum ke;
  for (int i = 0; i < h.n; ++i) ke.add(h.id(i), particle_kinetic_energy(h, i, false));
  return ke.total();
}

RunResult run_scene(const SceneConfig& c, const RunOptions& o) {
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  const std::string probe = (fs::path(o.out_dir) / ".kdem-write-test").string();
  {
    std::ofstream t(probe);
    if (ec || !t)
      throw ConfigError("config error: --out = '" + o.out_dir + "': the output directory cannot be created or written");
  }
  fs::remove(probe, ec);
  {
    std::ofstream r(fs::path(o.out_dir) / "config.resolved.toml");
    r << "# kdem " << kVersion << " (" << kGitHash << "): the configuration as run, defaults included\n"
      << c.resolved_toml;
  }

  const EngineSettings settings = engine_settings(c);
  const std::vector<PlaneWall> walls = make_walls(c);
  Simulation sim(settings, to_device(insert_particles(c, walls)), walls);
  sim.setup();

  // Wall toggles in time order.
  struct Toggle {
    double time;
    int wall;
  };
  std::vector<Toggle> toggles;
  for (size_t k = 0; k < c.walls.size(); ++k)
    for (double t : c.walls[k].toggle_at) toggles.push_back({t, static_cast<int>(k)});
  std::stable_sort(toggles.begin(), toggles.end(), [](const Toggle& a, const Toggle& b) { return a.time < b.time; });
  size_t next_toggle = 0;

  std::ofstream thermo(fs::path(o.out_dir) / "thermo.csv");
  thermo << "step,time,particles,kinetic_energy,neighbor_builds\n";
  auto log_thermo = [&](const HostParticles& h) {
    char line[256];
    std::snprintf(line, sizeof line, "%ld,%.9g,%d,%.17g,%d\n", sim.step_count(), sim.time(), h.n, host_kinetic_energy(h),
                  sim.neighbor_list().builds);
    thermo << line;
  };
  auto snapshot = [&](const HostParticles& h, const std::string& name) {
    write_particles_csv((fs::path(o.out_dir) / name).string(), h, settings.box);
  };

  {
    HostParticles h = to_host(sim.particles());
    log_thermo(h);
    if (c.snapshot_every > 0) snapshot(h, "particles_000000000.csv");
  }
  InterruptGuard guard;
  Kokkos::Timer timer;
  double last_report = 0.0;
  long done = 0;
  bool interrupted = false;
  for (long k = 1; k <= c.steps; ++k) {
    while (next_toggle < toggles.size() && toggles[next_toggle].time <= sim.time()) {
      const int w = toggles[next_toggle].wall;
      sim.set_wall_active(w, !sim.walls()[w].active);
      ++next_toggle;
    }
    sim.step();
    done = k;
    interrupted = interrupt_requested() && k < c.steps;  // a signal at the last step ends nothing early
    const bool do_thermo = k % c.thermo_every == 0 || k == c.steps || interrupted;
    const bool do_snap = c.snapshot_every > 0 && k % c.snapshot_every == 0;
    if (do_thermo || do_snap) {
      sim.check_health();  // nothing from a blown-up step is written
      HostParticles h = to_host(sim.particles());
      if (do_thermo) log_thermo(h);
      if (do_snap) {
        char name[64];
        std::snprintf(name, sizeof name, "particles_%09ld.csv", k);
        snapshot(h, name);
      }
    }
    if (interrupted) {
      if (o.progress) std::fprintf(stderr, "\n");
      break;
    }
    const double elapsed = timer.seconds();
    if (o.progress && (elapsed - last_report > 2.0 || k == c.steps)) {
      last_report = elapsed;
      const double rate = k / elapsed;
      std::fprintf(stderr, "\rkdem run: step %ld/%ld  t = %.5f s  N = %d  %.0f steps/s  ETA %.0f s   ", k, c.steps,
                   sim.time(), sim.particles().n, rate, (c.steps - k) / rate);
      if (k == c.steps) std::fprintf(stderr, "\n");
    }
  }
  RunResult r;
  r.wall_seconds = timer.seconds();
  r.steps = done;
  r.interrupted = interrupted;
  r.particles = sim.particles().n;
  r.particle_steps_per_second = r.wall_seconds > 0 ? double(done) * r.particles / r.wall_seconds : 0.0;
  sim.check_health();
  snapshot(to_host(sim.particles()), "particles_final.csv");
  std::ofstream j(fs::path(o.out_dir) / "run.json");
  j << "{\"complete\": " << (interrupted ? "false" : "true") << ", \"interrupted\": " << (interrupted ? "true" : "false")
    << ", \"steps\": " << r.steps << ", \"steps_planned\": " << c.steps << ", \"particles\": " << r.particles
    << ", \"wall_seconds\": " << r.wall_seconds
    << ", \"particle_steps_per_second\": " << r.particle_steps_per_second
    << ", \"neighbor_builds\": " << sim.neighbor_list().builds << ", \"provenance\": " << provenance_json() << "}\n";
  return r;
}

}  // namespace kdem
