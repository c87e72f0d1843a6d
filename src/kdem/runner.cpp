#include "kdem/runner.hpp"

#include "kdem/id_order_sum.hpp"
#include "kdem/interrupt.hpp"
#include "kdem/run_checkpoint.hpp"

#include <Kokkos_Core.hpp>
#include <Kokkos_Timer.hpp>
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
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

namespace {

// thermo.csv's line for the current step.
std::string thermo_line(const Simulation& sim, const HostParticles& h) {
  char line[256];
  std::snprintf(line, sizeof line, "%ld,%.9g,%d,%.17g,%d\n", sim.step_count(), sim.time(), h.n, host_kinetic_energy(h),
                sim.neighbor_list().builds);
  return line;
}

// The run's checkpoint, or nullptr without --resume. Throws ConfigError when there is none to
// resume or it does not belong to this config and output.
std::unique_ptr<RunCheckpoint> checkpoint_to_resume(const SceneConfig& c, const RunOptions& o) {
  if (!o.resume) return nullptr;
  const std::string path = run_checkpoint_path(o.out_dir);
  if (!fs::exists(path)) {
    std::string why = "a checkpoint is written every [run].checkpoint_interval seconds and when a run is interrupted";
    std::ifstream j(fs::path(o.out_dir) / "run.json");
    std::stringstream text;
    text << j.rdbuf();
    if (text.str().find("\"complete\": true") != std::string::npos) why = "its run.json says the run is complete";
    throw ConfigError("config error: --resume: no checkpoint in '" + o.out_dir + "' (" + why +
                      "); run without --resume");
  }
  auto k = std::make_unique<RunCheckpoint>(read_run_checkpoint(path));
  if (k->config != c.resolved_toml)
    throw ConfigError("config error: --resume: '" + o.out_dir +
                      "' was run with a different configuration; resume with the config in its config.resolved.toml, "
                      "or choose another --out");
  if (k->engine.step > c.steps)
    throw ConfigError("config error: --resume: the checkpoint in '" + o.out_dir + "' is at step " +
                      std::to_string(k->engine.step) + ", past [run].steps = " + std::to_string(c.steps));
  const fs::path thermo = fs::path(o.out_dir) / "thermo.csv";
  if (!fs::exists(thermo) || fs::file_size(thermo) < static_cast<std::uintmax_t>(k->thermo_bytes))
    throw ConfigError("config error: --resume: '" + thermo.string() + "' is missing or shorter than when the checkpoint " +
                      "was written; it cannot be continued, run without --resume");
  return k;
}

// The last step of a run that starts at step `first`: the first step after which the loop has
// something to do (a thermo line, a snapshot, the requested stop, the run's end), the step before
// the next wall toggle is due (it is due at the start of the first step s with toggle_time <=
// sim.time() there, the test the loop makes), and at most 100 steps on.
long last_step_of_run(long first, long steps, long thermo_every, long snapshot_every, long stop_after_step,
                      double toggle_time, double dt) {
  long last = std::min(steps, first + 99);
  last = std::min(last, (first + thermo_every - 1) / thermo_every * thermo_every);
  if (snapshot_every > 0) last = std::min(last, (first + snapshot_every - 1) / snapshot_every * snapshot_every);
  if (stop_after_step >= first) last = std::min(last, stop_after_step);
  if (toggle_time >= 0.0) {
    // Step k starts at time (k - 1) dt, as sim.time() says: stop before the first such k that toggles.
    for (long k = first + 1; k <= last; ++k)
      if (toggle_time <= static_cast<double>(k - 1) * dt) {
        last = k - 1;
        break;
      }
  }
  return last;
}

}  // namespace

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
  const std::unique_ptr<RunCheckpoint> resume = checkpoint_to_resume(c, o);
  const std::string checkpoint_path = run_checkpoint_path(o.out_dir);
  if (!resume) fs::remove(checkpoint_path, ec);  // an earlier run's, never to be resumed into this one
  {
    std::ofstream r(fs::path(o.out_dir) / "config.resolved.toml");
    r << "# kdem " << kVersion << " (" << kGitHash << "): the configuration as run, defaults included\n"
      << c.resolved_toml;
  }

  const EngineSettings settings = engine_settings(c);
  const std::vector<PlaneWall> walls = make_walls(c);
  Simulation sim(settings, to_device(resume ? resume->engine.particles : insert_particles(c, walls)), walls);
  if (resume) sim.restore_state(resume->engine);
  else sim.setup();

  // Wall toggles in time order.
  struct Toggle {
    double time;
    int wall;
  };
  std::vector<Toggle> toggles;
  for (size_t k = 0; k < c.walls.size(); ++k)
    for (double t : c.walls[k].toggle_at) toggles.push_back({t, static_cast<int>(k)});
  std::stable_sort(toggles.begin(), toggles.end(), [](const Toggle& a, const Toggle& b) { return a.time < b.time; });
  size_t next_toggle = resume ? static_cast<size_t>(resume->next_toggle) : 0;
  if (next_toggle > toggles.size()) throw std::runtime_error(checkpoint_path + ": more wall toggles applied than the config has");

  const fs::path thermo_path = fs::path(o.out_dir) / "thermo.csv";
  // A resumed run keeps the lines up to its checkpoint (dropping any written after it, and the line
  // an interrupt adds), so the file ends up as an uninterrupted run writes it.
  if (resume) fs::resize_file(thermo_path, static_cast<std::uintmax_t>(resume->thermo_bytes));
  std::ofstream thermo(thermo_path, resume ? std::ios::app : std::ios::trunc);
  auto snapshot = [&](const HostParticles& h, const std::string& name) {
    write_particles_csv((fs::path(o.out_dir) / name).string(), h, settings.box);
  };
  if (!resume) {
    thermo << "step,time,particles,kinetic_energy,neighbor_builds\n";
    HostParticles h = to_host(sim.particles());
    thermo << thermo_line(sim, h);
    if (c.snapshot_every > 0) snapshot(h, "particles_000000000.csv");
  }
  const long first = sim.step_count() + 1;
  const double wall_before = resume ? resume->wall_seconds : 0.0;
  if (resume && o.progress)
    std::fprintf(stderr, "resuming at step %ld of %ld (t = %.6g s) from %s\n", first - 1, c.steps, sim.time(),
                 checkpoint_path.c_str());

  auto write_checkpoint = [&](double wall_seconds) {
    thermo.flush();
    if (!thermo) throw std::runtime_error("error writing " + thermo_path.string());
    RunCheckpoint k;
    k.config = c.resolved_toml;
    k.engine = sim.save_state();
    k.next_toggle = static_cast<long>(next_toggle);
    k.thermo_bytes = static_cast<long>(fs::file_size(thermo_path));
    k.wall_seconds = wall_seconds;
    write_run_checkpoint(checkpoint_path, k);
  };

  InterruptGuard guard;
  Kokkos::Timer timer;
  Kokkos::Timer since_checkpoint;
  double last_report = 0.0;
  long done = first - 1;
  bool interrupted = false;
  for (long k = first; k <= c.steps; ++k) {
    while (next_toggle < toggles.size() && toggles[next_toggle].time <= sim.time()) {
      const int w = toggles[next_toggle].wall;
      sim.set_wall_active(w, !sim.walls()[w].active);
      ++next_toggle;
    }
    // Steps k..last in one run, which joins neighbouring half steps (Simulation::run) with the bits
    // of stepping one by one. A run ends where anything below is due, and after 100 steps (0.25 s
    // for 60,000 particles on 2 cores), so that signals, checkpoints and progress are still looked
    // at often; a signal already waiting ends the run after this one step.
    const long last =
        interrupt_requested()
            ? k
            : last_step_of_run(k, c.steps, c.thermo_every, c.snapshot_every, o.stop_after_step,
                               next_toggle < toggles.size() ? toggles[next_toggle].time : -1.0, settings.dt);
    sim.run(last - k + 1);
    k = last;
    done = k;
    // A signal at the last step ends nothing early.
    interrupted = (interrupt_requested() || k == o.stop_after_step) && k < c.steps;
    const bool do_thermo = k % c.thermo_every == 0 || k == c.steps;
    const bool do_snap = c.snapshot_every > 0 && k % c.snapshot_every == 0;
    const bool do_checkpoint =
        interrupted || (c.checkpoint_interval > 0.0 && since_checkpoint.seconds() >= c.checkpoint_interval && k < c.steps);
    if (do_thermo || do_snap || do_checkpoint) {
      sim.check_health();  // nothing from a blown-up step is written
      HostParticles h = to_host(sim.particles());
      if (do_thermo) thermo << thermo_line(sim, h);
      if (do_snap) {
        char name[64];
        std::snprintf(name, sizeof name, "particles_%09ld.csv", k);
        snapshot(h, name);
      }
      if (do_checkpoint) {
        write_checkpoint(wall_before + timer.seconds());
        since_checkpoint.reset();
      }
      if (interrupted && !do_thermo) thermo << thermo_line(sim, h);  // where it stopped; a resume drops it
    }
    if (interrupted) {
      if (o.progress) std::fprintf(stderr, "\n");
      break;
    }
    const double elapsed = timer.seconds();
    if (o.progress && (elapsed - last_report > 2.0 || k == c.steps)) {
      last_report = elapsed;
      const double rate = (k - first + 1) / elapsed;
      std::fprintf(stderr, "\rkdem run: step %ld/%ld  t = %.5f s  N = %d  %.0f steps/s  ETA %.0f s   ", k, c.steps,
                   sim.time(), sim.particles().n, rate, (c.steps - k) / rate);
      if (k == c.steps) std::fprintf(stderr, "\n");
    }
  }
  thermo.close();
  if (!thermo) throw std::runtime_error("error writing " + thermo_path.string());
  RunResult r;
  const double wall_here = timer.seconds();
  r.wall_seconds = wall_before + wall_here;
  r.steps = done;
  r.resumed_from_step = resume ? first - 1 : -1;
  r.interrupted = interrupted;
  r.particles = sim.particles().n;
  r.particle_steps_per_second = wall_here > 0 ? double(done - first + 1) * r.particles / wall_here : 0.0;
  sim.check_health();
  snapshot(to_host(sim.particles()), "particles_final.csv");
  std::ofstream j(fs::path(o.out_dir) / "run.json");
  j << "{\"complete\": " << (interrupted ? "false" : "true") << ", \"interrupted\": " << (interrupted ? "true" : "false")
    << ", \"steps\": " << r.steps << ", \"steps_planned\": " << c.steps << ", \"resumed_from_step\": "
    << (resume ? std::to_string(r.resumed_from_step) : std::string("null")) << ", \"particles\": " << r.particles
    << ", \"wall_seconds\": " << r.wall_seconds
    << ", \"particle_steps_per_second\": " << r.particle_steps_per_second
    << ", \"neighbor_builds\": " << sim.neighbor_list().builds << ", \"provenance\": " << provenance_json() << "}\n";
  j.close();
  if (!j) throw std::runtime_error("error writing " + (fs::path(o.out_dir) / "run.json").string());
  if (!interrupted) fs::remove(checkpoint_path, ec);  // complete: nothing to resume
  return r;
}

}  // namespace kdem
