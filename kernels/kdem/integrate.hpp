#pragma once
// Velocity Verlet for translation and rotation of solid spheres (I = 0.4 m r^2), in the operation
// order of LAMMPS `fix nve/sphere` so that both codes round alike.
#include <type_traits>

#include "kdem/particles.hpp"
#include "kdem/vec3.hpp"

namespace kdem {

constexpr double kSphereInertia = 0.4;

// A half kick: v and omega by half a step of the current force and torque. Shared so both half
// steps, and the second one fused with the walls (integrate_walls.hpp), kick alike.
template <bool Rotation>
struct HalfKick {
  Vec3View v, f, omega, torque;
  ScalarView radius, mass;
  double dtf, dtfrotate;

  HalfKick(const Particles& p, double dt)
      : v(p.v), f(p.f), omega(p.omega), torque(p.torque), radius(p.radius), mass(p.mass), dtf(0.5 * dt),
        dtfrotate(0.5 * dt / kSphereInertia) {}

  // The kick's two factors, dt / 2m and dt / 2I (I / 0.4 = r r m, multiplied in this order).
  KOKKOS_INLINE_FUNCTION double dtfm(int i) const { return dtf / mass(i); }
  KOKKOS_INLINE_FUNCTION double dtirotate(int i) const { return dtfrotate / (radius(i) * radius(i) * mass(i)); }

  // Through locals: stored axis by axis into the views, v (or omega) might alias f (or the torque)
  // for all the compiler knows, so it reloaded each after every store. The same roundings (no
  // contraction into fused multiply-adds, CMakeLists.txt), so the same bits.
  KOKKOS_INLINE_FUNCTION void kick(int i, double dtfm_i, double dtirotate_i) const {
    store3(v, i, load3(v, i) + dtfm_i * load3(f, i));
    if (Rotation) store3(omega, i, load3(omega, i) + dtirotate_i * load3(torque, i));
  }
  // Two half kicks with the same force (the end of one step and the start of the next, in the
  // joined pass of integrate_joined.hpp): the roundings of kick() twice. Returns the new v.
  KOKKOS_INLINE_FUNCTION Vec3 kick_twice(int i, double dtfm_i, double dtirotate_i) const {
    const Vec3 fi = load3(f, i);
    const Vec3 vi = (load3(v, i) + dtfm_i * fi) + dtfm_i * fi;
    store3(v, i, vi);
    if (Rotation) {
      const Vec3 ti = load3(torque, i);
      store3(omega, i, (load3(omega, i) + dtirotate_i * ti) + dtirotate_i * ti);
    }
    return vi;
  }
};

// The particles [begin, end) of one chunk, with their kick factors computed up front in loops of
// their own. One particle at a time, each kick waits on its two divisions; a chunk's divisions
// vectorize, and both half steps ran 15-35 % faster on the CPU (docs/performance.md, "The
// same-image shortcut and chunked half kicks"). On a GPU a chunk is one particle, so that
// consecutive threads still kick consecutive particles. The factors are the same expressions, so
// the same bits.
template <bool Rotation>
struct KickChunk {
  static constexpr int kSize = std::is_same<ExecSpace::memory_space, Kokkos::HostSpace>::value ? 32 : 1;
  static int count(int n) { return (n + kSize - 1) / kSize; }

  int begin, end;
  double dtfm[kSize], dtirotate[kSize];

  KOKKOS_INLINE_FUNCTION KickChunk(const HalfKick<Rotation>& k, int chunk, int n)
      : begin(chunk * kSize), end(chunk * kSize + kSize < n ? chunk * kSize + kSize : n) {
    for (int i = begin; i < end; ++i) dtfm[i - begin] = k.dtfm(i);
    if (Rotation)
      for (int i = begin; i < end; ++i) dtirotate[i - begin] = k.dtirotate(i);
  }
  KOKKOS_INLINE_FUNCTION void kick(const HalfKick<Rotation>& k, int i) const {
    k.kick(i, dtfm[i - begin], Rotation ? dtirotate[i - begin] : 0.0);
  }
};

// What the drift measures its displacement from: the positions at the last neighbour build
// (verlet) and, where contact_scale > 0, those at the contact list's refresh (contact_list.hpp). The
// measure is the largest of |x - verlet|^2 and contact_scale |x - contacts|^2: the engine scales the
// second so that either crossing its limit crosses the Verlet limit, and tells which from there. With
// contact_scale 0 it is |x - verlet|^2 alone.
struct DisplacementRefs {
  Vec3View verlet, contacts;
  double contact_scale = 0.0;
  DisplacementRefs(const Vec3View& verlet_ref) : verlet(verlet_ref) {}  // NOLINT: the common case
  DisplacementRefs(const Vec3View& verlet_ref, const Vec3View& contact_ref, double scale)
      : verlet(verlet_ref), contacts(contact_ref), contact_scale(scale) {}
};

// The drift after a first half kick, the displacement measure (DisplacementRefs), and the reset
// f = m g, torque = 0 that starts the next force evaluation. Shared by initial_integrate and the
// joined pass (integrate_joined.hpp), so both give the same bits.
template <bool Rotation>
struct DriftAndReset {
  Vec3View x, x_ref, contact_ref, f, torque;
  ScalarView mass;
  double dt, contact_scale;
  Vec3 g;

  DriftAndReset(const Particles& p, double step, const DisplacementRefs& refs, const Vec3& gravity)
      : x(p.x), x_ref(refs.verlet), contact_ref(refs.contacts), f(p.f), torque(p.torque), mass(p.mass), dt(step),
        contact_scale(refs.contact_scale), g(gravity) {}

  // Moves particle i by dt v_i (its kicked velocity, in a local: see HalfKick::kick).
  KOKKOS_INLINE_FUNCTION double drift(int i, const Vec3& v_i) const {
    const Vec3 xi = load3(x, i) + dt * v_i;
    store3(x, i, xi);
    const Vec3 d = xi - load3(x_ref, i);
    double measure = d.x * d.x + d.y * d.y + d.z * d.z;
    if (contact_scale > 0.0) {
      const Vec3 dc = xi - load3(contact_ref, i);
      const double scaled = contact_scale * (dc.x * dc.x + dc.y * dc.y + dc.z * dc.z);
      measure = scaled > measure ? scaled : measure;
    }
    return measure;
  }
  KOKKOS_INLINE_FUNCTION void reset(int i) const {
    store3(f, i, mass(i) * g);
    if (Rotation) store3(torque, i, {0.0, 0.0, 0.0});
  }
};

// The largest squared displacement since x_ref, with the drift's arithmetic (the same value).
inline double max_displacement_sq(const Particles& p, const Vec3View& x_ref) {
  auto x = p.x;
  double result = 0.0;
  Kokkos::parallel_reduce(
      "kdem::max_displacement", Kokkos::RangePolicy<ExecSpace>(0, p.n),
      KOKKOS_LAMBDA(int i, double& local_max) {
        const Vec3 d = load3(x, i) - load3(x_ref, i);
        const double d2 = d.x * d.x + d.y * d.y + d.z * d.z;
        if (d2 > local_max) local_max = d2;
      },
      Kokkos::Max<double>(result));
  return result;
}

// First half kick and drift. Returns the largest squared displacement since x_ref (the positions
// at the last neighbour build), fused in so the rebuild check costs no extra pass over memory.
// With ResetForces, each particle's force then restarts at m g (and, with Rotation, its torque at
// zero), which is where the colored pair sweep starts adding contacts: this saves that sweep its
// own reset pass. The values are those of reset_forces_to_gravity, bit for bit.
template <bool Rotation, bool ResetForces = false>
double initial_integrate(const Particles& p, double dt, const DisplacementRefs& x_ref,
                         const Vec3& gravity = {0.0, 0.0, 0.0}) {
  const HalfKick<Rotation> kick(p, dt);  // kick, then drift: the bits of doing them axis by axis
  const DriftAndReset<Rotation> drift(p, dt, x_ref, gravity);
  const int n = p.n;
  auto v = p.v;
  double max_disp_sq = 0.0;
  Kokkos::parallel_reduce(
      ResetForces ? "kdem::initial_integrate+reset_forces" : "kdem::initial_integrate",
      Kokkos::RangePolicy<ExecSpace>(0, KickChunk<Rotation>::count(n)),
      KOKKOS_LAMBDA(int c, double& local_max) {
        const KickChunk<Rotation> chunk(kick, c, n);
        // The chunk's largest displacement in a local: local_max is a reference, which the stores
        // below might alias, so GCC reloaded and compared it in memory for every particle.
        double chunk_max = local_max;
        for (int i = chunk.begin; i < chunk.end; ++i) {
          chunk.kick(kick, i);
          const double d2 = drift.drift(i, load3(v, i));
          if (ResetForces) drift.reset(i);
          if (d2 > chunk_max) chunk_max = d2;
        }
        local_max = chunk_max;
      },
      Kokkos::Max<double>(max_disp_sq));
  return max_disp_sq;
}

// Second half kick, with the forces at the new positions.
template <bool Rotation>
void final_integrate(const Particles& p, double dt) {
  const HalfKick<Rotation> kick(p, dt);
  const int n = p.n;
  Kokkos::parallel_for(
      "kdem::final_integrate", Kokkos::RangePolicy<ExecSpace>(0, KickChunk<Rotation>::count(n)), KOKKOS_LAMBDA(int c) {
        const KickChunk<Rotation> chunk(kick, c, n);
        for (int i = chunk.begin; i < chunk.end; ++i) chunk.kick(kick, i);
      });
}

}  // namespace kdem
