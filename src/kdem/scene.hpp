#pragma once
// Turns a validated SceneConfig into engine objects: settings, walls and inserted particles.
#include <vector>

#include "kdem/scene_config.hpp"
#include "kdem/simulation.hpp"

namespace kdem {

EngineSettings engine_settings(const SceneConfig& c);
std::vector<PlaneWall> make_walls(const SceneConfig& c);

// Non-overlapping random insertion: sites on a lattice with spacing just above the largest diameter
// inside the insertion region (clear of active walls), a random subset of them, each jittered within
// its free space, random diameters
// uniform in [1 - p, 1 + p] d, random velocity directions of magnitude initial_speed.
// Throws ConfigError naming [particles].count when the region cannot hold that many.
HostParticles insert_particles(const SceneConfig& c, const std::vector<PlaneWall>& walls);

// Mass of a sphere as LAMMPS computes it from diameter and density (same operation order).
inline double sphere_mass(double radius, double density) {
  return 4.0 * M_PI / 3.0 * radius * radius * radius * density;
}

}  // namespace kdem
