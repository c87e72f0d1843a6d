#pragma once
// The particle store: struct-of-arrays Views, one entry per sphere.
#include <string>

#include "kdem/types.hpp"

namespace kdem {

struct Particles {
  int n = 0;
  IntView id;          // global id, stable for a particle's lifetime (history is keyed by it)
  Vec3View x;          // position [cm], never wrapped into the box (results do not depend on when)
  Vec3View v;          // velocity [cm/s]
  Vec3View omega;      // angular velocity [1/s]
  Vec3View f;          // force [dyn]
  Vec3View torque;     // torque [dyn cm]
  ScalarView radius;   // [cm]
  ScalarView mass;     // [g]

  Particles() = default;
  explicit Particles(int count) { allocate(count); }

  void allocate(int count) {
    n = count;
    id = IntView("id", count);
    x = Vec3View("x", count);
    v = Vec3View("v", count);
    omega = Vec3View("omega", count);
    f = Vec3View("f", count);
    torque = Vec3View("torque", count);
    radius = ScalarView("radius", count);
    mass = ScalarView("mass", count);
  }
};

// Host copy of the store, for insertion, output and tests.
struct HostParticles {
  int n = 0;
  IntView::HostMirror id;
  Vec3View::HostMirror x, v, omega, f, torque;
  ScalarView::HostMirror radius, mass;
};

// An independent host copy (a new allocation even where device memory is host memory).
template <class View>
typename View::HostMirror host_copy(const View& v) {
  auto h = Kokkos::create_mirror(v);
  Kokkos::deep_copy(h, v);
  return h;
}

inline HostParticles to_host(const Particles& p) {
  HostParticles h;
  h.n = p.n;
  h.id = host_copy(p.id);
  h.x = host_copy(p.x);
  h.v = host_copy(p.v);
  h.omega = host_copy(p.omega);
  h.f = host_copy(p.f);
  h.torque = host_copy(p.torque);
  h.radius = host_copy(p.radius);
  h.mass = host_copy(p.mass);
  return h;
}

inline HostParticles make_host_particles(int count) {
  Particles tmp(count);
  return to_host(tmp);
}

inline Particles to_device(const HostParticles& h) {
  Particles p(h.n);
  Kokkos::deep_copy(p.id, h.id);
  Kokkos::deep_copy(p.x, h.x);
  Kokkos::deep_copy(p.v, h.v);
  Kokkos::deep_copy(p.omega, h.omega);
  Kokkos::deep_copy(p.f, h.f);
  Kokkos::deep_copy(p.torque, h.torque);
  Kokkos::deep_copy(p.radius, h.radius);
  Kokkos::deep_copy(p.mass, h.mass);
  return p;
}

}  // namespace kdem
