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
#include "kdem/simulation.hpp"
#include "settled_bed.hpp"

using namespace kdem;

int main(int argc, char** argv) {
  CLI::App app{"kdem benchmark: settled dense frictional bed"};
  int target = 60000, cell_count = 1500, settle_steps = 400000, steps = 2000, threads = 0;
  double settle_ke = 1e-5;  // erg per particle: speeds ~0.1 cm/s
  double settle_headroom = kSettleHeadroom;
  double cell_width = 1.2;
  std::string lammps_data, cell_cache;
  bool kernel_times = true;
  app.add_option("--particles", target, "Approximate particles in the bed (tiles of the settled cell)");
  app.add_option("--cell-particles", cell_count, "Particles in the periodic cell that is settled and tiled");
  app.add_option("--cell-width", cell_width, "Width of the periodic cell in x and z [cm]");
  app.add_option("--settle-steps", settle_steps, "Most steps to settle the cell");
  app.add_option("--settle-ke", settle_ke, "Settled when the kinetic energy per particle is below this [erg]");
  app.add_option("--settle-headroom", settle_headroom,
                 "Box height above the poured lattice while the cell settles [cm] (a cell of tens of thousands "
                 "needs more than the default)")
      ->check(CLI::PositiveNumber);
  app.add_option("--steps", steps, "Timed steps");
  app.add_option("--threads", threads, "Threads (default: all)");
  app.add_option("--lammps-data", lammps_data, "Write the bed as a LAMMPS data file (atom_style sphere)");
  app.add_option("--cell-cache", cell_cache,
                 "Settled cell file: read it if it exists (for the same cell options), else write it");
  app.add_flag("!--no-kernel-times", kernel_times, "Skip the second, profiled pass that times each kernel");
  CLI11_PARSE(app, argc, argv);

  KokkosSession kokkos(threads);
  {
    SettledBedOptions bed_options;
    bed_options.target = target;
    bed_options.cell_count = cell_count;
    bed_options.cell_width = cell_width;
    bed_options.settle_steps = settle_steps;
    bed_options.settle_ke = settle_ke;
    bed_options.settle_headroom = settle_headroom;
    bed_options.cell_cache = cell_cache;
    const SettledBed settled = make_settled_bed(bed_options);
    const HostParticles& bed = settled.particles;
    const EngineSettings& s = settled.settings;
    const auto& walls = settled.walls;
    std::printf("bed: %d particles (%d x %d tiles of %d), box %.2f x %.2f x %.2f cm, friction mu = 0.5, dt = 1e-6 s, skin = %.3g cm\n",
                bed.n, settled.tiles_x, settled.tiles_z, settled.cell_count, s.box.hi[0], s.box.hi[1], s.box.hi[2],
                s.skin);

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
    std::printf("threads: %d (%s)\n", ExecSpace().concurrency(), ExecSpace::name());
    std::printf("neighbour builds: %d in %d steps; neighbour capacity %d\n", builds, steps, sim.neighbor_list().capacity);
    if (!kernel_times) {
      std::printf("kdem whole step: %.4g particle-steps/s (%d particles, %d steps, %.3f s)\n", rate, bed.n, steps, wall);
      return 0;
    }
    sim.set_profiling(true);
    timer.reset();
    sim.run(steps);
    const double wall_prof = timer.seconds();
    const KernelTimes& kt = sim.kernel_times();
    const double ps = double(bed.n) * steps;
    std::printf("kernel        seconds   share   particle-steps/s\n");
    const double parts[4] = {kt.neighbor, kt.pair, kt.wall, kt.integrate};
    const char* names[4] = {"neighbor", "pair", "wall", "integrate"};
    for (int q = 0; q < 4; ++q)
      std::printf("%-12s %8.3f  %5.1f%%   %.4g\n", names[q], parts[q], 100 * parts[q] / wall_prof, ps / parts[q]);
    std::printf("kdem whole step: %.4g particle-steps/s (%d particles, %d steps, %.3f s)\n", rate, bed.n, steps, wall);
  }
  return 0;
}
