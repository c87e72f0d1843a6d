#pragma once
// Turns a validated SceneConfig into engine objects: settings, walls and inserted particles.
#include <string>
#include <vector>

#include "kdem/random.hpp"
#include "kdem/scene_config.hpp"
#include "kdem/simulation.hpp"

namespace kdem {

EngineSettings engine_settings(const SceneConfig& c);
// [neighbor].pair_kernel as validated by the config readers: "auto", "full_list" or "colored".
PairKernel pair_kernel_named(const std::string& name);
// A warning for a pair kernel that is valid but slow on this build's backend, or "" if none: the
// colored sweep runs one thread per slab of cells, far too few for a GPU.
std::string pair_kernel_backend_warning(PairKernel kernel);
std::vector<PlaneWall> make_walls(const SceneConfig& c);

// Non-overlapping random insertion: sites on a lattice with spacing just above the largest diameter
// inside the insertion region (clear of active walls), a random subset of them, each jittered within
// its free space, random diameters
// uniform in [1 - p, 1 + p] d, random velocity directions of magnitude initial_speed.
// Throws ConfigError naming [particles].count when the region cannot hold that many.
HostParticles insert_particles(const SceneConfig& c, const std::vector<PlaneWall>& walls);

// Particles on `count` of the given lattice sites (spacing apart, at least one largest diameter):
// a random subset in random order, each with a diameter uniform in [1 - p, 1 + p] d, jittered within
// its site's free space (so a settled bed is not a crystal of stacked columns), and a velocity of
// magnitude initial_speed in a random direction. Ids are 0..count-1.
struct SiteFill {
  double diameter, polydispersity, density, spacing, initial_speed;
};
HostParticles place_on_sites(const std::vector<Vec3>& sites, long count, const SiteFill& fill, Rng& rng);

// Mass of a sphere as LAMMPS computes it from diameter and density (same operation order).
inline double sphere_mass(double radius, double density) {
  return 4.0 * M_PI / 3.0 * radius * radius * radius * density;
}

}  // namespace kdem
