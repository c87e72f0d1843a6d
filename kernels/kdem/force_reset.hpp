#pragma once
// The colored sweeps add each contact's force and reaction into f and torque as they go, so they
// start from the forces without contacts: f = m g, torque = 0 (with friction; without it torque is
// never read).
#include "kdem/particles.hpp"
#include "kdem/vec3.hpp"

namespace kdem {

// Whether a colored sweep resets f and torque itself, or finds them reset already (the first half
// step does it in the same pass when the engine steps: initial_integrate<..., true>).
enum class ForceStart { reset, already_reset };

template <bool Friction>
void reset_forces_to_gravity(const Particles& p, const Vec3& gravity) {
  auto f = p.f;
  auto torque = p.torque;
  auto mass = p.mass;
  const Vec3 g = gravity;
  Kokkos::parallel_for(
      "kdem::reset_forces_to_gravity", Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
        store3(f, i, mass(i) * g);
        if (Friction) store3(torque, i, {0.0, 0.0, 0.0});
      });
}

}  // namespace kdem
