// Benchmark: a settled dense bed of polydisperse frictional spheres on a frictional floor, periodic
// in x and z. The bed is made by settling a small periodic cell and tiling it (a tiled periodic cell
// is as settled as the cell). Reports particle-steps per second for the whole step and per kernel,
// and can write the same bed as a LAMMPS data file for the side-by-side run.
#include <CLI/CLI.hpp>
#include <Kokkos_Timer.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "kdem/kokkos_session.hpp"
#include "settled_bed_config.hpp"
#include "kdem/runner.hpp"
#include "kdem/scene.hpp"
#include "kdem/simulation.hpp"

using namespace kdem;

namespace {

SceneConfig cell_config(int count, double width) {
  SceneConfig c = settled_bed_config(count, width, 5);
  c.reorder_every = 20;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kdem benchmark: settled dense frictional bed"};
  int target = 60000, cell_count = 1500, settle_steps = 400000, steps = 2000, threads = 0;
  double settle_ke = 1e-5;  // erg per particle: speeds ~0.1 cm/s
  double cell_width = 1.2;
  std::string lammps_data, cell_cache;
  app.add_option("--particles", target, "Approximate particles in the bed (tiles of the settled cell)");
  app.add_option("--cell-particles", cell_count, "Particles in the periodic cell that is settled and tiled");
  app.add_option("--cell-width", cell_width, "Width of the periodic cell in x and z [cm]");
  app.add_option("--settle-steps", settle_steps, "Most steps to settle the cell");
  app.add_option("--settle-ke", settle_ke, "Settled when the kinetic energy per particle is below this [erg]");
  app.add_option("--steps", steps, "Timed steps");
  app.add_option("--threads", threads, "Threads (default: all)");
  app.add_option("--lammps-data", lammps_data, "Write the bed as a LAMMPS data file (atom_style sphere)");
  app.add_option("--cell-cache", cell_cache,
                 "Settled cell file: read it if it exists (for the same cell options), else write it");
  CLI11_PARSE(app, argc, argv);

  KokkosSession kokkos(threads);
  {
    // 1. Settle the cell.
    SceneConfig c = cell_config(cell_count, cell_width);
    auto walls = make_walls(c);
    Kokkos::Timer t_settle;
    HostParticles cell;
    double cell_top = 0;
        std::ifstream cached(cell_cache.empty() ? std::string("/nonexistent") : cell_cache);
    if (cached) {
      std::string line;
      std::getline(cached, line);
      std::vector<std::array<double, 12>> rows;
      while (std::getline(cached, line)) {
        std::array<double, 12> r{};
        int id;
        std::sscanf(line.c_str(), "%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &id, &r[0], &r[1], &r[2], &r[3], &r[4],
                    &r[5], &r[6], &r[7], &r[8], &r[9], &r[10]);
        rows.push_back(r);
      }
      cell = make_host_particles(static_cast<int>(rows.size()));
      for (int i = 0; i < cell.n; ++i) {
        cell.id(i) = i;
        cell.radius(i) = rows[i][0];
        cell.mass(i) = rows[i][1];
        for (int d = 0; d < 3; ++d)
          cell.x(i, d) = rows[i][2 + d], cell.v(i, d) = rows[i][5 + d], cell.omega(i, d) = rows[i][8 + d];
        cell_top = std::max(cell_top, cell.x(i, 1) + cell.radius(i));
      }
      std::fprintf(stderr, "read settled cell of %d from %s\n", cell.n, cell_cache.c_str());
    } else {
      Simulation sim(engine_settings(c), to_device(insert_particles(c, walls)), walls);
      sim.setup();
      const int chunk = std::min(settle_steps, 10000);
      while (sim.step_count() < settle_steps) {
        sim.run(chunk);
        if (sim.kinetic_energy() / cell_count < settle_ke) break;
      }
      cell = to_host(sim.particles());
      std::fprintf(stderr, "settled cell of %d in %ld steps (%.1f s), kinetic energy per particle %.3g erg\n", cell.n,
                   sim.step_count(), t_settle.seconds(), sim.kinetic_energy() / cell.n);
      for (int i = 0; i < cell.n; ++i) cell_top = std::max(cell_top, cell.x(i, 1) + cell.radius(i));
    }
    if (!cached && !cell_cache.empty()) write_particles_csv(cell_cache, cell, engine_settings(c).box);
    // 2. Tile it in x and z.
    const int tiles = std::max(1, static_cast<int>(std::lround(static_cast<double>(target) / cell.n)));
    int tx = std::max(1, static_cast<int>(std::floor(std::sqrt(static_cast<double>(tiles)))));
    int tz = std::max(1, (tiles + tx - 1) / tx);
    HostParticles bed = make_host_particles(cell.n * tx * tz);
    int k = 0;
    for (int a = 0; a < tx; ++a)
      for (int b = 0; b < tz; ++b)
        for (int i = 0; i < cell.n; ++i, ++k) {
          bed.id(k) = k + 1;
          bed.radius(k) = cell.radius(i);
          bed.mass(k) = cell.mass(i);
          const double wx = cell.x(i, 0) - cell_width * std::floor(cell.x(i, 0) / cell_width);
          const double wz = cell.x(i, 2) - cell_width * std::floor(cell.x(i, 2) / cell_width);
          bed.x(k, 0) = wx + a * cell_width;
          bed.x(k, 1) = cell.x(i, 1);
          bed.x(k, 2) = wz + b * cell_width;
          for (int d = 0; d < 3; ++d) bed.v(k, d) = cell.v(i, d), bed.omega(k, d) = cell.omega(i, d);
        }
    EngineSettings s = engine_settings(c);
    s.box.hi[0] = tx * cell_width;
    s.box.hi[2] = tz * cell_width;
    s.box.hi[1] = cell_top + 0.5;
    std::printf("bed: %d particles (%d x %d tiles of %d), box %.2f x %.2f x %.2f cm, friction mu = 0.5, dt = 1e-6 s, skin = %.3g cm\n",
                bed.n, tx, tz, cell.n, s.box.hi[0], s.box.hi[1], s.box.hi[2], s.skin);

    if (!lammps_data.empty()) {
      std::ofstream f(lammps_data);
      f.precision(17);
      f << "kdem benchmark bed\n\n" << bed.n << " atoms\n1 atom types\n\n";
      f << s.box.lo[0] << " " << s.box.hi[0] << " xlo xhi\n" << s.box.lo[1] << " " << s.box.hi[1] << " ylo yhi\n"
        << s.box.lo[2] << " " << s.box.hi[2] << " zlo zhi\n\nAtoms # sphere\n\n";
      for (int i = 0; i < bed.n; ++i)
        f << bed.id(i) << " 1 " << 2 * bed.radius(i) << " " << bed.mass(i) / (4.0 * M_PI / 3.0 * std::pow(bed.radius(i), 3))
          << " " << bed.x(i, 0) << " " << bed.x(i, 1) << " " << bed.x(i, 2) << "\n";
      f << "\nVelocities\n\n";
      for (int i = 0; i < bed.n; ++i)
        f << bed.id(i) << " " << bed.v(i, 0) << " " << bed.v(i, 1) << " " << bed.v(i, 2) << " " << bed.omega(i, 0) << " "
          << bed.omega(i, 1) << " " << bed.omega(i, 2) << "\n";
      std::fprintf(stderr, "wrote %s\n", lammps_data.c_str());
    }

    // 3. Time the whole step, then the kernels (profiling fences between kernels).
    Simulation sim(s, to_device(bed), walls);
    sim.setup();
    sim.run(100);  // warm-up
    Kokkos::fence();
    Kokkos::Timer timer;
    const int builds0 = sim.neighbor_list().builds;
    sim.run(steps);
    Kokkos::fence();
    const double wall = timer.seconds();
    const double rate = double(bed.n) * steps / wall;
    const int builds = sim.neighbor_list().builds - builds0;
    sim.set_profiling(true);
    timer.reset();
    sim.run(steps);
    const double wall_prof = timer.seconds();
    const KernelTimes& kt = sim.kernel_times();
    const double ps = double(bed.n) * steps;
    std::printf("threads: %d (%s)\n", ExecSpace().concurrency(), ExecSpace::name());
    std::printf("neighbour builds: %d in %d steps; neighbour capacity %d\n", builds, steps, sim.neighbor_list().capacity);
    std::printf("kernel        seconds   share   particle-steps/s\n");
    const double parts[4] = {kt.neighbor, kt.pair, kt.wall, kt.integrate};
    const char* names[4] = {"neighbor", "pair", "wall", "integrate"};
    for (int q = 0; q < 4; ++q)
      std::printf("%-12s %8.3f  %5.1f%%   %.4g\n", names[q], parts[q], 100 * parts[q] / wall_prof, ps / parts[q]);
    std::printf("kdem whole step: %.4g particle-steps/s (%d particles, %d steps, %.3f s)\n", rate, bed.n, steps, wall);
  }
  return 0;
}
