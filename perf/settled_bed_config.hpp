#pragma once
// The benchmarks' bed: polydisperse frictional spheres (d_p = 0.1 cm +-10 %, Silbert L3 contacts,
// mu = 0.5) poured from a melted lattice onto a frictional floor, periodic in x and z.
#include <cmath>
#include <cstdint>

#include "kdem/scene_config.hpp"

namespace kdem {

// The box height above the insertion lattice [cm] that holds a 1,500-particle pour (below).
constexpr double kSettleHeadroom = 0.8;

inline SceneConfig settled_bed_config(int count, double width, uint64_t seed, double headroom = kSettleHeadroom) {
  SceneConfig c;
  c.dt = 1e-6;
  c.lo = {0, 0, 0};
  // Lattice insertion (spacing 1.02 x 0.11 cm) fills from the floor up: the insertion box just holds it.
  const int per_layer = static_cast<int>(std::pow(std::floor(width / (1.02 * 0.11)), 2));
  const double height = (count / per_layer + 2) * 1.02 * 0.11 + 0.2;
  c.hi = {width, height, width};
  c.periodic = {true, false, true};
  c.gravity = {0, -981, 0};
  c.count = count;
  c.diameter = 0.1, c.polydispersity = 0.1, c.density = 2.5;
  c.insert_lo = {0, 0.0, 0};
  c.insert_hi = c.hi;
  // Headroom above the insertion lattice: a particle launched upward at initial_speed (30 cm/s)
  // rises 0.46 cm, and leaving the box is an error (kernels/kdem/health.hpp). kSettleHeadroom
  // holds a 1,500-particle cell; in a 60,000-particle pour a particle kicked up by its neighbours
  // passed it (at 40 cm/s or more).
  c.hi[1] += headroom;
  c.kn = 2.568e6, c.kt = 2.0 / 7.0 * c.kn, c.gamma_n = 5.094e3, c.gamma_t = 0.0, c.mu = 0.5;
  c.skin = 0.01;
  c.seed = seed;
  c.initial_speed = 30.0;  // melts the insertion lattice so the bed packs randomly
  WallConfig floor;
  floor.point = {0, 0, 0};
  floor.normal = {0, 1, 0};
  floor.mu = 0.5;
  c.walls = {floor};
  return c;
}

}  // namespace kdem
