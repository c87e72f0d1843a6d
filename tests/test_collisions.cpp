// Binary collisions against the analytic damped oscillator and the sticking/sliding limits of the
// tangential spring with a Coulomb cap (spec parameters, dt = 1e-6 s).
#include <catch2/catch.hpp>
#include <cmath>

#include "analytic_contact.hpp"
#include "helpers.hpp"
#include "kdem/runner.hpp"

using namespace kdem;
using test::Sphere;

namespace {

constexpr double kR = 0.05;  // radius [cm]: d_p = 0.1 cm
const double kMass = sphere_mass(kR, 2.5);

struct Impact {
  double contact_time = 0;   // from the interpolated zero crossings of the overlap
  Vec3 v_after{}, omega_after{};
  double ke_before = 0, ke_after = 0;
};

// Runs until the overlap (given by `overlap(host)`) has opened again after a contact.
template <class Overlap>
Impact run_impact(Simulation& sim, Overlap overlap, long max_steps = 20000) {
  Impact out;
  sim.setup();
  HostParticles h = to_host(sim.particles());
  out.ke_before = host_kinetic_energy(h);
  double prev = overlap(h), t_start = -1;
  for (long k = 0; k < max_steps; ++k) {
    sim.step();
    h = to_host(sim.particles());
    const double now = overlap(h);
    const double t = sim.time();
    if (prev <= 0 && now > 0) t_start = t - sim.settings().dt * now / (now - prev);
    if (prev > 0 && now <= 0 && t_start >= 0) {
      out.contact_time = t - sim.settings().dt * now / (now - prev) - t_start;
      // Two more steps so that the last half kick with contact force is done.
      sim.step();
      h = to_host(sim.particles());
      out.v_after = {h.v(0, 0), h.v(0, 1), h.v(0, 2)};
      out.omega_after = {h.omega(0, 0), h.omega(0, 1), h.omega(0, 2)};
      out.ke_after = host_kinetic_energy(h);
      return out;
    }
    prev = now;
  }
  FAIL("contact did not end");
  return out;
}

// One sphere falling onto the floor y = 0 with velocity (u0, -vn, 0), no spin, no gravity.
Impact wall_impact(double vn, double u0, double mu, double omega_z = 0.0, double gap = -1) {
  if (gap < 0) gap = vn * 1e-6 * 20.5;  // contact 20.5 steps ahead: little travel before it
  const HookeParams c = test::spec_contact(mu);
  EngineSettings s = test::open_box(1.0, c);
  Particles p = test::make_particles({Sphere{{0, kR + gap, 0}, {u0, -vn, 0}, {0, 0, omega_z}, kR}});
  Simulation sim(s, p, {test::plane_wall({0, 0, 0}, {0, 1, 0}, c)});
  return run_impact(sim, [](const HostParticles& h) { return kR - h.x(0, 1); });
}

// Two equal spheres approaching along x with relative normal speed vn and relative tangential
// speed u0 (along y, split between them), no spin.
Impact pair_impact(double vn, double u0, double mu, double gap = -1) {
  if (gap < 0) gap = vn * 1e-6 * 20.5;  // contact 20.5 steps ahead: little tangential travel before it
  const HookeParams c = test::spec_contact(mu);
  EngineSettings s = test::open_box(1.0, c);
  Particles p = test::make_particles({Sphere{{-kR - gap / 2, 0, 0}, {vn / 2, u0 / 2, 0}, {0, 0, 0}, kR},
                                      Sphere{{kR + gap / 2, 0, 0}, {-vn / 2, -u0 / 2, 0}, {0, 0, 0}, kR}});
  Simulation sim(s, p, {});
  return run_impact(sim, [](const HostParticles& h) {
    const double dx = h.x(1, 0) - h.x(0, 0), dy = h.x(1, 1) - h.x(0, 1), dz = h.x(1, 2) - h.x(0, 2);
    return 2 * kR - std::sqrt(dx * dx + dy * dy + dz * dz);
  });
}

}  // namespace

// The contact starts at a random point within a time step. The explicit scheme samples the dashpot
// at the first and last contact steps, so e depends on that phase by up to about gamma_n dt (the
// dashpot impulse of one step relative to the approach momentum); averaged over the phase it must
// match the analytic value to 1e-3.
TEST_CASE("head-on collision of equal spheres: restitution and contact time", "[physics][collision]") {
  const double dt = 1e-6, gamma_n = 5.094e3;
  const test::DampedContact ref{2.568e6, gamma_n, 0.5 * kMass};
  // The spec's numbers: e = 0.88 and a collision time of about 5.0e-5 s.
  REQUIRE(ref.restitution() == Approx(0.88).margin(1e-3));
  REQUIRE(ref.duration() == Approx(5.0e-5).epsilon(0.01));
  for (double vn : {1.0, 10.0, 100.0}) {
    double e_sum = 0;
    const int phases = 16;
    for (int k = 0; k < phases; ++k) {
      const double phase = (k + 0.5) / phases;
      const Impact r = pair_impact(vn, 0.0, 0.5, vn * dt * (20 + phase));
      const double e = -r.v_after.x * 2 / vn;  // sphere 0 moved at +vn/2 before
      INFO("v_n = " << vn << " phase " << phase << ": e = " << e << ", t_c = " << r.contact_time);
      CHECK(std::fabs(e - ref.restitution()) <= gamma_n * dt);
      CHECK(r.contact_time == Approx(ref.duration()).epsilon(0.01));
      e_sum += e;
    }
    INFO("v_n = " << vn << ": mean e over phases = " << e_sum / phases << ", analytic " << ref.restitution());
    CHECK(e_sum / phases == Approx(ref.restitution()).margin(1e-3));
  }
}

TEST_CASE("sphere-wall normal impact: restitution with m_eff = m", "[physics][collision]") {
  const double dt = 1e-6, gamma_n = 5.094e3, vn = 20.0;
  const test::DampedContact ref{2.568e6, gamma_n, kMass};
  double e_sum = 0;
  const int phases = 16;
  for (int k = 0; k < phases; ++k) {
    const Impact r = wall_impact(vn, 0.0, 0.5, 0.0, vn * dt * (20 + (k + 0.5) / phases));
    CHECK(std::fabs(r.v_after.y / vn - ref.restitution()) <= gamma_n * dt);
    CHECK(r.contact_time == Approx(ref.duration()).epsilon(0.01));
    e_sum += r.v_after.y / vn;
  }
  CHECK(e_sum / phases == Approx(ref.restitution()).margin(1e-3));
}

// Tangential motion of the contact point u: with kt = 2/7 kn and I = 2/5 m r^2, u oscillates at the
// normal frequency omega0 while the contact sticks, u(t) = u0 cos(omega0 t); while it slides the
// Coulomb force changes u by -(7/2) mu |F_n| / m_eff per unit time.
TEST_CASE("oblique impacts: sticking and sliding regimes", "[physics][friction]") {
  struct Regime {
    const char* name;
    bool pair;
    double vn, u0_over_vn, mu;
  };
  // Sticking needs (2/7) u0/v_n well below mu; sliding throughout needs u0 > (7/2) mu (1 + e) v_n.
  // For pairs the line of centres turns by about u0 t_c / (2 r) during the contact, which tilts the
  // normal force into the tangential direction; relative to the friction force that is
  // u0 t_c / (2 r mu). Slow impacts keep it below 1e-4: the fixed-normal analysis then holds.
  for (const Regime g : {Regime{"wall, sticking", false, 10.0, 0.5, 0.5}, Regime{"wall, sliding", false, 10.0, 10.0, 0.1},
                         Regime{"pair, sticking", true, 0.1, 0.5, 0.5}, Regime{"pair, sliding", true, 0.1, 2.0, 0.1}}) {
    const double vn = g.vn, u0 = g.u0_over_vn * vn;
    const double meff = g.pair ? 0.5 * kMass : kMass;
    const test::DampedContact ref{2.568e6, 5.094e3, meff};
    const Impact r = g.pair ? pair_impact(vn, u0, g.mu) : wall_impact(vn, u0, g.mu);
    // Tangential velocity of the contact point after the impact (sphere 0; pairs are symmetric).
    double u_end, dv_t;
    if (g.pair) {
      u_end = 2 * r.v_after.y + 2 * kR * r.omega_after.z;  // u = v0y - v1y + r (w0z + w1z), symmetric pair
      dv_t = r.v_after.y - u0 / 2;
    } else {
      u_end = r.v_after.x + kR * r.omega_after.z;
      dv_t = r.v_after.x - u0;
    }
    double u_ref;
    if (g.mu == 0.5)
      u_ref = u0 * std::cos(ref.omega0() * ref.duration());
    else
      u_ref = u0 - 3.5 * g.mu * ref.abs_normal_impulse_per_mass(vn);
    // The impulse J = m_t (u_end - u0) with m_t = (2/7) m_eff moves the centre by J / m.
    const double dv_ref = 2.0 / 7.0 * meff * (u_ref - u0) / kMass;
    INFO(g.name << ": u_end = " << u_end << " (analytic " << u_ref << "), dv_t = " << dv_t << " (analytic " << dv_ref
                << ")");
    // Explicit integration at omega0 dt = 0.06 (wall) / 0.09 (pair): the impulse is resolved to
    // O((omega0 dt)^2), well inside 1 % of the change.
    CHECK(u_end == Approx(u_ref).margin(0.01 * std::fabs(u_ref - u0)));
    CHECK(dv_t == Approx(dv_ref).margin(0.01 * std::fabs(dv_ref)));
  }
}

TEST_CASE("grazing frictional wall impacts never gain kinetic energy", "[physics][friction]") {
  for (double angle_deg : {60.0, 75.0, 85.0, 88.0, 89.0, 89.5, 89.9}) {
    for (double spin : {0.0, 200.0, -200.0}) {
      const double speed = 20.0, a = angle_deg * M_PI / 180.0;
      const Impact r = wall_impact(speed * std::cos(a), speed * std::sin(a), 0.5, spin);
      INFO("angle " << angle_deg << " spin " << spin << ": KE " << r.ke_before << " -> " << r.ke_after);
      CHECK(r.ke_after <= r.ke_before * (1.0 + 1e-12));
    }
  }
}
