#pragma once
// Small builders shared by the tests.
#include <vector>

#include "kdem/particles.hpp"
#include "kdem/scene.hpp"
#include "kdem/simulation.hpp"

namespace kdem::test {

struct Sphere {
  Vec3 x, v, omega;
  double radius;
};

inline Particles make_particles(const std::vector<Sphere>& s, double density = 2.5) {
  HostParticles h = make_host_particles(static_cast<int>(s.size()));
  for (size_t i = 0; i < s.size(); ++i) {
    h.id(i) = static_cast<int>(i);
    h.radius(i) = s[i].radius;
    h.mass(i) = sphere_mass(s[i].radius, density);
    const Vec3* src[3] = {&s[i].x, &s[i].v, &s[i].omega};
    decltype(h.x)* dst[3] = {&h.x, &h.v, &h.omega};
    for (int k = 0; k < 3; ++k) {
      (*dst[k])(i, 0) = src[k]->x;
      (*dst[k])(i, 1) = src[k]->y;
      (*dst[k])(i, 2) = src[k]->z;
    }
  }
  return to_device(h);
}

// The paper's contact parameters (Silbert L3) with a chosen friction.
inline HookeParams spec_contact(double mu) { return {2.568e6, 2.0 / 7.0 * 2.568e6, 5.094e3, 0.0, mu}; }

inline EngineSettings open_box(double half_size, HookeParams c, Vec3 gravity = {0, 0, 0}) {
  EngineSettings s;
  for (int a = 0; a < 3; ++a) {
    s.box.lo[a] = -half_size;
    s.box.hi[a] = half_size;
    s.box.periodic[a] = false;
  }
  s.contact = c;
  s.gravity = gravity;
  s.dt = 1e-6;
  s.skin = 0.01;
  return s;
}

inline PlaneWall plane_wall(Vec3 point, Vec3 normal, HookeParams c) {
  PlaneWall w{};
  w.point = point;
  const double n = sqrt(dot(normal, normal));
  w.normal = (1.0 / n) * normal;
  w.contact = c;
  w.active = 1;
  return w;
}

// A dense frictional pile on a tilted wall and a floor, periodic in z, run until contacts and
// history are well developed. particle_mu and wall_mu_scale (on the floor's 0.3 and the tilted
// wall's 0.5) select other friction combinations.
inline Simulation frictional_pile(int reorder_every, PairKernel kernel, double particle_mu = 0.5,
                                  double wall_mu_scale = 1.0, double contact_margin = -1.0) {
  SceneConfig c;
  c.dt = 1e-6;
  c.lo = {0, 0, 0};
  c.hi = {1.2, 1.2, 0.45};
  c.periodic = {false, false, true};
  c.gravity = {0, -981, 0};
  c.count = 300;
  c.diameter = 0.1;
  c.polydispersity = 0.1;
  c.density = 2.5;
  c.insert_lo = {0.0, 0.1, 0.0};
  c.insert_hi = {1.2, 1.2, 0.45};
  c.initial_speed = 0.0;
  c.kn = 2.568e6, c.kt = 2.0 / 7.0 * c.kn, c.gamma_n = 5.094e3, c.gamma_t = 0.5 * c.gamma_n, c.mu = particle_mu;
  c.skin = 0.01;
  c.reorder_every = reorder_every;
  c.seed = 7;
  WallConfig floor;
  floor.point = {0, 0.05, 0};
  floor.normal = {0, 1, 0};
  floor.mu = 0.3 * wall_mu_scale;
  WallConfig tilt;
  tilt.point = {0, 0.3, 0};
  tilt.normal = {-0.3420201433256687, 0.9396926207859084, 0};
  tilt.mu = 0.5 * wall_mu_scale;
  tilt.bounded = true;
  tilt.along = {0.9396926207859084, 0.3420201433256687, 0};
  tilt.s_lo = 0.0, tilt.s_hi = 0.7;
  WallConfig left, right;
  left.point = {0, 0, 0};
  left.normal = {1, 0, 0};
  right.point = {1.2, 0, 0};
  right.normal = {-1, 0, 0};
  left.mu = right.mu = 0.0;  // one frictionless wall kind in the mix
  c.walls = {floor, tilt, left, right};
  const auto walls = make_walls(c);
  EngineSettings settings = engine_settings(c);
  settings.pair_kernel = kernel;
  settings.contact_margin = contact_margin;
  Simulation sim(settings, to_device(insert_particles(c, walls)), walls);
  return sim;
}

}  // namespace kdem::test
