#pragma once
// The benchmarks' settled dense bed, built once for every perf program: a small periodic cell of
// polydisperse frictional spheres (settled_bed_config.hpp) is poured and settled until its kinetic
// energy per particle is below a threshold, then tiled in x and z (a tiled periodic cell is as
// settled as the cell). The settled cell can be cached in a CSV file so that A/B runs start from
// the same bed.
#include <Kokkos_Timer.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "kdem/runner.hpp"
#include "kdem/scene.hpp"
#include "kdem/simulation.hpp"
#include "settled_bed_config.hpp"

namespace kdem {

struct SettledBedOptions {
  int target = 60000;         // particles wanted; the bed is a whole number of tiles
  int cell_count = 1500;      // particles in the settled periodic cell
  double cell_width = 1.2;    // [cm] in x and z
  int settle_steps = 400000;  // most steps to settle the cell
  double settle_ke = 1e-5;    // [erg] per particle: speeds ~0.1 cm/s
  double settle_headroom = kSettleHeadroom;  // [cm] box height above the insertion lattice while settling
  std::string cell_cache;     // read the settled cell from here if it exists, else write it
};

struct SettledBed {
  HostParticles particles;
  EngineSettings settings;
  std::vector<PlaneWall> walls;
  int tiles_x = 1, tiles_z = 1, cell_count = 0;
};

inline SceneConfig settled_bed_cell_config(int count, double width, double headroom) {
  SceneConfig c = settled_bed_config(count, width, 5, headroom);
  c.reorder_every = 20;
  return c;
}

namespace detail {

inline bool read_cell_cache(const std::string& path, HostParticles& cell) {
  std::ifstream in(path.empty() ? std::string("/nonexistent") : path);
  if (!in) return false;
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::array<double, 11>> rows;
  while (std::getline(in, line)) {
    std::array<double, 11> r{};
    int id;
    if (std::sscanf(line.c_str(), "%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &id, &r[0], &r[1], &r[2], &r[3],
                    &r[4], &r[5], &r[6], &r[7], &r[8], &r[9], &r[10]) == 12)
      rows.push_back(r);
  }
  if (rows.empty()) return false;
  cell = make_host_particles(static_cast<int>(rows.size()));
  for (int i = 0; i < cell.n; ++i) {
    cell.id(i) = i;
    cell.radius(i) = rows[i][0];
    cell.mass(i) = rows[i][1];
    for (int d = 0; d < 3; ++d)
      cell.x(i, d) = rows[i][2 + d], cell.v(i, d) = rows[i][5 + d], cell.omega(i, d) = rows[i][8 + d];
  }
  std::fprintf(stderr, "read settled cell of %d from %s\n", cell.n, path.c_str());
  return true;
}

}  // namespace detail

inline SettledBed make_settled_bed(const SettledBedOptions& o) {
  const SceneConfig c = settled_bed_cell_config(o.cell_count, o.cell_width, o.settle_headroom);
  SettledBed bed;
  bed.walls = make_walls(c);
  HostParticles cell;
  if (!detail::read_cell_cache(o.cell_cache, cell)) {
    Kokkos::Timer t_settle;
    Simulation sim(engine_settings(c), to_device(insert_particles(c, bed.walls)), bed.walls);
    sim.setup();
    const int chunk = std::min(o.settle_steps, 10000);
    while (sim.step_count() < o.settle_steps) {
      sim.run(chunk);
      if (sim.kinetic_energy() / o.cell_count < o.settle_ke) break;
    }
    cell = to_host(sim.particles());
    std::fprintf(stderr, "settled cell of %d in %ld steps (%.1f s), kinetic energy per particle %.3g erg\n", cell.n,
                 sim.step_count(), t_settle.seconds(), sim.kinetic_energy() / cell.n);
    if (!o.cell_cache.empty()) write_particles_csv(o.cell_cache, cell, engine_settings(c).box);
  }
  double cell_top = 0;
  for (int i = 0; i < cell.n; ++i) cell_top = std::max(cell_top, cell.x(i, 1) + cell.radius(i));

  const int tiles = std::max(1, static_cast<int>(std::lround(static_cast<double>(o.target) / cell.n)));
  const int tx = std::max(1, static_cast<int>(std::floor(std::sqrt(static_cast<double>(tiles)))));
  const int tz = std::max(1, (tiles + tx - 1) / tx);
  HostParticles p = make_host_particles(cell.n * tx * tz);
  int k = 0;
  for (int a = 0; a < tx; ++a)
    for (int b = 0; b < tz; ++b)
      for (int i = 0; i < cell.n; ++i, ++k) {
        p.id(k) = k + 1;
        p.radius(k) = cell.radius(i);
        p.mass(k) = cell.mass(i);
        const double wx = cell.x(i, 0) - o.cell_width * std::floor(cell.x(i, 0) / o.cell_width);
        const double wz = cell.x(i, 2) - o.cell_width * std::floor(cell.x(i, 2) / o.cell_width);
        p.x(k, 0) = wx + a * o.cell_width;
        p.x(k, 1) = cell.x(i, 1);
        p.x(k, 2) = wz + b * o.cell_width;
        for (int d = 0; d < 3; ++d) p.v(k, d) = cell.v(i, d), p.omega(k, d) = cell.omega(i, d);
      }
  bed.particles = p;
  bed.settings = engine_settings(c);
  bed.settings.box.hi[0] = tx * o.cell_width;
  bed.settings.box.hi[2] = tz * o.cell_width;
  bed.settings.box.hi[1] = cell_top + 0.5;
  bed.tiles_x = tx;
  bed.tiles_z = tz;
  bed.cell_count = cell.n;
  return bed;
}

}  // namespace kdem
