// Run time against error for the knobs that trade them (issue 6, docs/accuracy-vs-cost.md):
//  1. binary collisions: restitution and contact time of a head-on collision against the analytic
//     damped oscillator (tests/analytic_contact.hpp has the same closed form), for the smallest pair
//     of the polydisperse bed (d = 0.09 cm, the shortest collision) and the mean pair (0.1 cm),
//     averaged over where in a step the contact starts; time step 0.5x to 4x the paper's 1e-6 s;
//  2. an elastic gas (gamma_n = gamma_t = mu = 0: the exact dynamics conserves energy) in a periodic
//     box: the relative change of total energy (kinetic + 1/2 kn delta^2 per contact) over a fixed
//     simulated time, against the time step and the Verlet skin, with the wall time of each run.
// Output: markdown tables on stdout and, with --json FILE, the numbers for
// scripts/plot-accuracy-vs-cost. Timed runs: keep the machine otherwise idle.
#include <CLI/CLI.hpp>
#include <Kokkos_Timer.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "kdem/kokkos_session.hpp"
#include "kdem/random.hpp"
#include "kdem/runner.hpp"
#include "kdem/scene.hpp"
#include "kdem/simulation.hpp"

using namespace kdem;

namespace {

constexpr double kDt = 1e-6, kKn = 2.568e6, kGammaN = 5.094e3, kDensity = 2.5;

EngineSettings open_settings(double dt, double kn, double gamma_n, double mu) {
  EngineSettings s;
  for (int a = 0; a < 3; ++a) {
    s.box.lo[a] = -1.0;
    s.box.hi[a] = 1.0;
    s.box.periodic[a] = false;
  }
  s.contact = {kn, 2.0 / 7.0 * kn, gamma_n, 0.0, mu};
  s.dt = dt;
  s.skin = 0.01;
  return s;
}

// ---------------------------------------------------------------- binary collisions

struct CollisionResult {
  double diameter = 0, dt = 0, steps_per_contact = 0;
  double e_exact = 0, tc_exact = 0;
  double e_mean_error = 0, e_max_error = 0;   // relative to e_exact: mean over phases, and worst phase
  double tc_mean_error = 0, tc_max_error = 0; // relative to tc_exact
};

// Two equal spheres approaching head-on at relative speed vn; the contact starts `phase` of a step
// after the first step. Returns (restitution, contact time from interpolated overlap zero crossings).
std::pair<double, double> head_on(double diameter, double vn, double dt, double phase) {
  const double r = 0.5 * diameter;
  const double gap = vn * dt * (20.0 + phase);
  HostParticles h = make_host_particles(2);
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? -1.0 : 1.0;
    h.id(i) = i;
    h.radius(i) = r;
    h.mass(i) = sphere_mass(r, kDensity);
    h.x(i, 0) = side * (r + 0.5 * gap);
    h.v(i, 0) = -side * 0.5 * vn;
  }
  Simulation sim(open_settings(dt, kKn, kGammaN, 0.0), to_device(h), {});
  sim.setup();
  auto overlap = [&](const HostParticles& p) { return 2.0 * r - (p.x(1, 0) - p.x(0, 0)); };
  double prev = overlap(h), t_start = -1;
  const long max_steps = static_cast<long>(1.0e-3 / dt);
  for (long k = 0; k < max_steps; ++k) {
    sim.step();
    h = to_host(sim.particles());
    const double now = overlap(h), t = sim.time();
    if (prev <= 0 && now > 0) t_start = t - dt * now / (now - prev);
    if (prev > 0 && now <= 0 && t_start >= 0) {
      const double tc = t - dt * now / (now - prev) - t_start;
      sim.step();  // the last half kick with contact force
      h = to_host(sim.particles());
      return {(h.v(1, 0) - h.v(0, 0)) / vn, tc};
    }
    prev = now;
  }
  throw std::runtime_error("accuracy_vs_cost: a head-on contact did not end within 1 ms");
}

CollisionResult collision_errors(double diameter, double dt, double vn, int phases) {
  CollisionResult out;
  out.diameter = diameter;
  out.dt = dt;
  const double meff = 0.5 * sphere_mass(0.5 * diameter, kDensity);
  const double w = std::sqrt(kKn / meff - 0.25 * kGammaN * kGammaN);
  out.tc_exact = M_PI / w;
  out.e_exact = std::exp(-0.5 * kGammaN * out.tc_exact);
  out.steps_per_contact = out.tc_exact / dt;
  for (int k = 0; k < phases; ++k) {
    const auto [e, tc] = head_on(diameter, vn, dt, (k + 0.5) / phases);
    const double de = std::fabs(e / out.e_exact - 1.0), dtc = std::fabs(tc / out.tc_exact - 1.0);
    out.e_mean_error += (e / out.e_exact - 1.0) / phases;
    out.tc_mean_error += (tc / out.tc_exact - 1.0) / phases;
    out.e_max_error = std::max(out.e_max_error, de);
    out.tc_max_error = std::max(out.tc_max_error, dtc);
  }
  return out;
}

// ---------------------------------------------------------------- elastic gas

struct GasResult {
  double dt = 0, skin = 0;
  int particles = 0;
  long steps = 0;
  double energy_drift = 0;      // (E(T) - E(0)) / E(0)
  double energy_max_dev = 0;    // max over samples of |E(t) - E(0)| / E(0)
  double wall_seconds = 0;
  double particle_steps_per_second = 0;
  long neighbor_builds = 0;
};

// Kinetic + rotational + elastic energy (1/2 kn delta^2 per touching pair), on the host.
double total_energy(const HostParticles& h, const Box& box, double kn) {
  double e = host_kinetic_energy(h);
  for (int i = 0; i < h.n; ++i)
    for (int j = i + 1; j < h.n; ++j) {
      const Vec3 d = box.minimum_image({h.x(j, 0) - h.x(i, 0), h.x(j, 1) - h.x(i, 1), h.x(j, 2) - h.x(i, 2)});
      const double overlap = h.radius(i) + h.radius(j) - std::sqrt(dot(d, d));
      if (overlap > 0) e += 0.5 * kn * overlap * overlap;
    }
  return e;
}

// A jittered cubic lattice at solid fraction ~0.2, d = 0.1 cm +-10 %, random velocities of rms
// speed v_rms and zero total momentum, in a box periodic on all axes.
HostParticles gas_state(int per_side, double v_rms, uint64_t seed, Box& box) {
  const double d = 0.1, spacing = d * std::cbrt(M_PI / (6.0 * 0.2));
  const double side = per_side * spacing;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = 0.0;
    box.hi[a] = side;
    box.periodic[a] = true;
  }
  Rng rng(seed);
  const int n = per_side * per_side * per_side;
  HostParticles h = make_host_particles(n);
  double p[3] = {0, 0, 0}, m_total = 0;
  for (int i = 0; i < n; ++i) {
    const int c[3] = {i % per_side, (i / per_side) % per_side, i / (per_side * per_side)};
    h.id(i) = i;
    h.radius(i) = 0.5 * d * rng.uniform(0.9, 1.1);
    h.mass(i) = sphere_mass(h.radius(i), kDensity);
    const double jitter = 0.5 * (spacing - 1.1 * d) * 0.9;
    for (int a = 0; a < 3; ++a) {
      h.x(i, a) = (c[a] + 0.5) * spacing + rng.uniform(-jitter, jitter);
      h.v(i, a) = rng.uniform(-1.0, 1.0);  // rescaled to v_rms below
      p[a] += h.mass(i) * h.v(i, a);
    }
    m_total += h.mass(i);
  }
  double ke = 0;
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      h.v(i, a) -= p[a] / m_total;
      ke += 0.5 * h.mass(i) * h.v(i, a) * h.v(i, a);
    }
  // Rescale to the requested rms speed exactly.
  const double scale = v_rms / std::sqrt(2.0 * ke / m_total);
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) h.v(i, a) *= scale;
  return h;
}

GasResult elastic_gas(const HostParticles& start, const Box& box, double dt, double skin, double sim_time,
                      int samples) {
  GasResult out;
  out.dt = dt;
  out.skin = skin;
  out.particles = start.n;
  EngineSettings s;
  s.box = box;
  s.contact = {kKn, 2.0 / 7.0 * kKn, 0.0, 0.0, 0.0};
  s.dt = dt;
  s.skin = skin;
  s.reorder_every = 20;
  Simulation sim(s, to_device(start), {});
  sim.setup();
  const double e0 = total_energy(to_host(sim.particles()), box, kKn);
  out.steps = static_cast<long>(std::llround(sim_time / dt));
  const long per_sample = out.steps / samples;
  double wall = 0, e = e0;
  for (int k = 0; k < samples; ++k) {
    Kokkos::fence();
    Kokkos::Timer timer;
    sim.run(per_sample);
    Kokkos::fence();
    wall += timer.seconds();
    e = total_energy(to_host(sim.particles()), box, kKn);
    out.energy_max_dev = std::max(out.energy_max_dev, std::fabs(e / e0 - 1.0));
  }
  out.steps = per_sample * samples;
  out.energy_drift = e / e0 - 1.0;
  out.wall_seconds = wall;
  out.particle_steps_per_second = static_cast<double>(out.steps) * start.n / wall;
  out.neighbor_builds = sim.neighbor_builds();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kdem accuracy against cost: binary collisions and an elastic gas, for dt and the Verlet skin"};
  std::vector<double> dt_factors{0.5, 1.0, 2.0, 4.0};
  std::vector<double> skins{0.005, 0.01, 0.02, 0.04};
  int phases = 16, per_side = 12, samples = 10;
  double vn = 10.0, v_rms = 50.0, gas_time = 0.02;
  std::string json_path;
  bool quick = false;
  app.add_option("--dt-factors", dt_factors, "time steps as factors of 1e-6 s")->check(CLI::PositiveNumber);
  app.add_option("--skins", skins, "Verlet skins [cm] for the gas at 1e-6 s")->check(CLI::PositiveNumber);
  app.add_option("--phases", phases, "contact start phases per collision average")->check(CLI::Range(1, 1000));
  app.add_option("--vn", vn, "head-on approach speed [cm/s]")->check(CLI::PositiveNumber);
  app.add_option("--gas-side", per_side, "gas: particles per lattice side (n = side^3)")->check(CLI::Range(4, 40));
  app.add_option("--gas-speed", v_rms, "gas: rms speed [cm/s]")->check(CLI::PositiveNumber);
  app.add_option("--gas-time", gas_time, "gas: simulated time per run [s]")->check(CLI::PositiveNumber);
  app.add_option("--json", json_path, "write the results here");
  app.add_flag("--quick", quick, "tiny sizes (the ctest run): 2 phases, a 5^3 gas for 1 ms");
  CLI11_PARSE(app, argc, argv);
  if (quick) {
    phases = 2, per_side = 5, gas_time = 1e-3, samples = 2;
    dt_factors = {1.0, 4.0};
    skins = {0.01, 0.02};
  }
  KokkosSession kokkos(0);

  std::vector<CollisionResult> collisions;
  std::printf("## Binary collisions (head-on, v_n = %g cm/s, %d contact phases)\n\n", vn, phases);
  std::printf("| d [cm] | dt [s] | steps per contact | e exact | e error (mean) | e error (worst phase) | "
              "t_c error (mean) | t_c error (worst) |\n|---|---|---|---|---|---|---|---|\n");
  for (double d : {0.09, 0.1})
    for (double f : dt_factors) {
      const CollisionResult c = collision_errors(d, f * kDt, vn, phases);
      collisions.push_back(c);
      std::printf("| %.2f | %.2g | %.1f | %.5f | %+.2e | %.2e | %+.2e | %.2e |\n", d, c.dt, c.steps_per_contact,
                  c.e_exact, c.e_mean_error, c.e_max_error, c.tc_mean_error, c.tc_max_error);
    }

  Box box{};
  const HostParticles gas = gas_state(per_side, v_rms, 2026, box);
  std::vector<GasResult> gas_runs;
  std::printf("\n## Elastic gas (%d particles, solid fraction 0.2, v_rms = %g cm/s, %g s simulated)\n\n", gas.n,
              v_rms, gas_time);
  std::printf("| dt [s] | skin [cm] | steps | neighbour builds | energy drift | max abs(dE)/E | wall [s] | "
              "particle-steps/s |\n|---|---|---|---|---|---|---|---|\n");
  auto report = [&](const GasResult& g) {
    gas_runs.push_back(g);
    std::printf("| %.2g | %g | %ld | %ld | %+.2e | %.2e | %.2f | %.3g |\n", g.dt, g.skin, g.steps, g.neighbor_builds,
                g.energy_drift, g.energy_max_dev, g.wall_seconds, g.particle_steps_per_second);
    std::fflush(stdout);
  };
  for (double f : dt_factors) report(elastic_gas(gas, box, f * kDt, 0.01, gas_time, samples));
  for (double skin : skins)
    if (skin != 0.01) report(elastic_gas(gas, box, kDt, skin, gas_time, samples));

  if (!json_path.empty()) {
    std::ofstream j(json_path);
    j.precision(10);
    j << "{\n \"collisions\": [\n";
    for (size_t k = 0; k < collisions.size(); ++k) {
      const auto& c = collisions[k];
      j << "  {\"diameter\": " << c.diameter << ", \"dt\": " << c.dt << ", \"steps_per_contact\": " << c.steps_per_contact
        << ", \"e_exact\": " << c.e_exact << ", \"e_mean_error\": " << c.e_mean_error << ", \"e_max_error\": "
        << c.e_max_error << ", \"tc_exact\": " << c.tc_exact << ", \"tc_mean_error\": " << c.tc_mean_error
        << ", \"tc_max_error\": " << c.tc_max_error << "}" << (k + 1 < collisions.size() ? ",\n" : "\n");
    }
    j << " ],\n \"gas\": [\n";
    for (size_t k = 0; k < gas_runs.size(); ++k) {
      const auto& g = gas_runs[k];
      j << "  {\"dt\": " << g.dt << ", \"skin\": " << g.skin << ", \"particles\": " << g.particles << ", \"steps\": "
        << g.steps << ", \"neighbor_builds\": " << g.neighbor_builds << ", \"energy_drift\": " << g.energy_drift
        << ", \"energy_max_dev\": " << g.energy_max_dev << ", \"wall_seconds\": " << g.wall_seconds
        << ", \"particle_steps_per_second\": " << g.particle_steps_per_second << "}"
        << (k + 1 < gas_runs.size() ? ",\n" : "\n");
    }
    j << " ]\n}\n";
    if (!j) {
      std::fprintf(stderr, "accuracy_vs_cost: cannot write --json '%s'\n", json_path.c_str());
      return 2;
    }
  }
  return 0;
}
