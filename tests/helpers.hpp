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

}  // namespace kdem::test
