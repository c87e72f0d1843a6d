// Stress test of numerical stability (issue 6): where does a settled frictional bed blow up?
//  1. time step: the paper's dt (1e-6 s) times 1, 2, 4, ... until the bed blows up;
//  2. stiffness: kn times 2, 4, 8, ... at the paper's dt (kt = 2/7 kn, gamma_n scaled with sqrt(kn)
//     so the restitution stays 0.88);
//  3. insertion overlaps: a lattice of spheres compressed by a fraction delta of their diameter,
//     released in a periodic box without gravity.
// Each trial restores the same settled state and runs `--probe-time` of simulated time with the
// engine's stability checks every step (kernels/kdem/health.hpp). A trial "blows up" when the
// engine stops it (non-finite values, an overlap beyond max_overlap, a particle leaving the box) or
// when the settled bed's kinetic energy per particle passes m g d_p. Positions are reported against
// the binary collision time t_c of the lightest pair, the natural unit of the step.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "kdem/kokkos_session.hpp"
#include "settled_bed_config.hpp"
#include "kdem/random.hpp"
#include "kdem/runner.hpp"
#include "kdem/scene.hpp"
#include "kdem/simulation.hpp"

using namespace kdem;

namespace {

constexpr double kDt = 1e-6, kKn = 2.568e6, kGammaN = 5.094e3, kDensity = 2.5, kG = 981.0;

double collision_time(double kn, double gamma_n, double m_min) {
  const double meff = 0.5 * m_min, w0sq = kn / meff - 0.25 * gamma_n * gamma_n;
  return w0sq > 0 ? M_PI / std::sqrt(w0sq) : INFINITY;
}

struct Trial {
  std::string knob;
  double value = 0;       // the knob's factor (dt / 1e-6 s, kn / kn_paper) or the overlap fraction delta
  double dt = 0, dt_over_tc = 0;
  bool blew_up = false;
  std::string how;        // the engine's message, or the energy criterion, or "stable"
  double ke_per_particle = 0;  // at the end (or when stopped) [m g d_p]
  double max_speed = 0;        // [cm/s]
};

// Runs sim for `steps` or until it is stopped; ke_limit in erg per particle (0: none).
void probe(Simulation& sim, long steps, double ke_limit, double mgd, Trial& t) {
  const long chunk = 50;
  try {
    for (long done = 0; done < steps; done += chunk) {
      sim.run(std::min(chunk, steps - done));
      const HostParticles h = to_host(sim.particles());
      const double ke = host_kinetic_energy(h) / h.n;
      t.ke_per_particle = ke / mgd;
      for (int i = 0; i < h.n; ++i)
        t.max_speed = std::max(t.max_speed, std::sqrt(h.v(i, 0) * h.v(i, 0) + h.v(i, 1) * h.v(i, 1) + h.v(i, 2) * h.v(i, 2)));
      if (ke_limit > 0 && ke > ke_limit) {
        std::ostringstream m;
        m << "kinetic energy per particle " << ke / mgd << " m g d_p at step " << sim.step_count() << " (bed exploding)";
        t.blew_up = true;
        t.how = m.str();
        return;
      }
    }
    t.how = "stable";
  } catch (const InstabilityError& e) {
    t.blew_up = true;
    t.how = e.what();
    const size_t cut = t.how.find("; the step is unstable");
    if (cut != std::string::npos) t.how = t.how.substr(0, cut);
  }
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c == '\n' ? ' ' : c;
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kdem stability stress test: time step, stiffness and insertion overlaps until blow-up"};
  int count = 800, threads = 0;
  long settle_steps = 150000;
  double probe_time = 0.002, width = 0.8;
  std::string out;
  bool quick = false;
  app.add_option("--particles", count, "Particles in the settled bed");
  app.add_option("--width", width, "Periodic width of the bed in x and z [cm]");
  app.add_option("--settle-steps", settle_steps, "Steps to settle the bed at dt = 1e-6 s");
  app.add_option("--probe-time", probe_time, "Simulated time per trial [s]");
  app.add_option("--json", out, "Write the trials as JSON here");
  app.add_option("--threads", threads, "Threads (default: all)");
  app.add_flag("--quick", quick, "A few trials of a small bed (the ctest)");
  CLI11_PARSE(app, argc, argv);
  if (quick) count = 150, width = 0.5, settle_steps = 5000, probe_time = 0.0002;

  KokkosSession kokkos(threads);
  std::vector<Trial> trials;
  {
    // The settled bed.
    const SceneConfig c = settled_bed_config(count, width, 11);
    const auto walls = make_walls(c);
    EngineSettings base = engine_settings(c);
    base.health_every = 1;
    Simulation bed(base, to_device(insert_particles(c, walls)), walls);
    bed.setup();
    bed.run(settle_steps);
    const EngineState settled = bed.save_state();
    const HostParticles h = settled.particles;
    double m_min = h.mass(0), m_mean = 0;
    for (int i = 0; i < h.n; ++i) m_min = std::min(m_min, h.mass(i)), m_mean += h.mass(i) / h.n;
    const double mgd = m_mean * kG * c.diameter;
    const double tc = collision_time(kKn, kGammaN, m_min);
    std::printf("settled bed: %d particles, kinetic energy per particle %.3g m g d_p after %ld steps; "
                "t_c (lightest pair) = %.4g s, paper dt / t_c = %.4f\n",
                h.n, host_kinetic_energy(h) / h.n / mgd, settle_steps, tc, kDt / tc);

    // 1. Time step.
    const std::vector<double> dt_factors =
        quick ? std::vector<double>{1, 8} : std::vector<double>{1, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 24, 28, 32, 40};
    for (double f : dt_factors) {
      EngineSettings s = base;
      s.dt = f * kDt;
      Simulation sim(s, to_device(h), walls);
      sim.restore_state(settled);
      Trial t{"dt", f, s.dt, s.dt / tc};
      probe(sim, static_cast<long>(std::ceil(probe_time / s.dt)), mgd, mgd, t);
      trials.push_back(t);
      if (t.blew_up && !quick) break;
    }
    // 2. Stiffness at the paper's dt.
    const std::vector<double> kn_factors =
        quick ? std::vector<double>{1, 64} : std::vector<double>{1, 4, 16, 64, 128, 256, 512, 1024, 2048, 4096};
    for (double f : kn_factors) {
      EngineSettings s = base;
      s.contact.kn = f * kKn;
      s.contact.kt = 2.0 / 7.0 * s.contact.kn;
      s.contact.gamma_n = std::sqrt(f) * kGammaN;
      std::vector<PlaneWall> w = walls;
      for (PlaneWall& pw : w) pw.contact.kn = s.contact.kn, pw.contact.kt = s.contact.kt, pw.contact.gamma_n = s.contact.gamma_n;
      Simulation sim(s, to_device(h), w);
      sim.restore_state(settled);
      const double tc_k = collision_time(s.contact.kn, s.contact.gamma_n, m_min);
      Trial t{"kn", f, s.dt, s.dt / tc_k};
      probe(sim, static_cast<long>(std::ceil(probe_time / s.dt)), mgd, mgd, t);
      trials.push_back(t);
      if (t.blew_up && !quick) break;
    }
  }
  {
    // 3. Insertion overlaps: 6 x 6 x 6 monodisperse spheres (d = 0.1 cm) on a lattice of spacing
    // d (1 - delta), periodic in every direction, no gravity, positions jittered by 0.5 % of d.
    const double d = 0.1, r = 0.05;
    const int side = quick ? 4 : 6;
    const std::vector<double> deltas =
        quick ? std::vector<double>{0.05} : std::vector<double>{0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5};
    for (double delta : deltas) {
      for (double max_overlap : {0.1, 1.0}) {
        const double a = d * (1.0 - delta);
        EngineSettings s;
        for (int k = 0; k < 3; ++k) s.box.lo[k] = 0, s.box.hi[k] = side * a, s.box.periodic[k] = true;
        s.contact = {kKn, 2.0 / 7.0 * kKn, kGammaN, 0.0, 0.5};
        s.dt = kDt;
        s.skin = 0.01;
        s.health_every = 1;
        s.max_overlap = max_overlap;
        if (side * a < 2.0 * (2.0 * r + s.skin) + 1e-9) continue;  // too small a periodic box for the list
        HostParticles p = make_host_particles(side * side * side);
        Rng rng(17);
        int n = 0;
        for (int i = 0; i < side; ++i)
          for (int j = 0; j < side; ++j)
            for (int k = 0; k < side; ++k, ++n) {
              p.id(n) = n;
              p.radius(n) = r;
              p.mass(n) = kDensity * 4.0 / 3.0 * M_PI * r * r * r;
              const double c[3] = {(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a};
              for (int q = 0; q < 3; ++q) p.x(n, q) = c[q] + 0.005 * d * (2.0 * rng.uniform() - 1.0);
            }
        Simulation sim(s, to_device(p), {});
        const double mgd = p.mass(0) * kG * d;
        Trial t{max_overlap < 0.5 ? "overlap (max_overlap 0.1)" : "overlap (max_overlap 1.0)", delta, s.dt,
                s.dt / collision_time(kKn, kGammaN, p.mass(0))};
        try {
          sim.setup();
          probe(sim, static_cast<long>(std::ceil(probe_time / s.dt)), 0.0, mgd, t);
        } catch (const std::exception& e) {
          t.blew_up = true;
          t.how = e.what();
        }
        trials.push_back(t);
      }
    }
  }

  std::printf("\n%-26s %8s %10s %8s  %-9s %12s %10s  %s\n", "knob", "value", "dt [s]", "dt/t_c", "outcome",
              "KE [m g d]", "max |v|", "how");
  for (const Trial& t : trials)
    std::printf("%-26s %8.4g %10.3g %8.4f  %-9s %12.4g %10.4g  %s\n", t.knob.c_str(), t.value, t.dt, t.dt_over_tc,
                t.blew_up ? "BLOW-UP" : "stable", t.ke_per_particle, t.max_speed, t.how.substr(0, 160).c_str());
  if (!out.empty()) {
    std::ofstream j(out);
    j << "[\n";
    for (size_t k = 0; k < trials.size(); ++k) {
      const Trial& t = trials[k];
      j << "  {\"knob\": \"" << t.knob << "\", \"value\": " << t.value << ", \"dt\": " << t.dt
        << ", \"dt_over_tc\": " << t.dt_over_tc << ", \"blew_up\": " << (t.blew_up ? "true" : "false")
        << ", \"ke_per_particle_mgd\": " << t.ke_per_particle << ", \"max_speed\": " << t.max_speed << ", \"how\": \""
        << json_escape(t.how) << "\"}" << (k + 1 < trials.size() ? "," : "") << "\n";
    }
    j << "]\n";
  }
  return 0;
}
