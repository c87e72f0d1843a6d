// Detection of blown-up steps (kernels/kdem/health.hpp, Simulation::check_health): non-finite values,
// overlaps beyond max_overlap and particles leaving the box stop the run with an InstabilityError that
// names the step, the particle(s) and the value, and says what to change.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "helpers.hpp"

using namespace kdem;
using namespace kdem::test;

namespace {

// The binary collision time of two spheres of radius r (spec contact parameters).
double collision_time(double r) {
  const double m = sphere_mass(r, 2.5), meff = 0.5 * m;
  const HookeParams c = spec_contact(0.0);
  return M_PI / std::sqrt(c.kn / meff - 0.25 * c.gamma_n * c.gamma_n);
}

std::string instability(Simulation& sim, long steps) {
  try {
    sim.run(steps);
  } catch (const InstabilityError& e) {
    return e.what();
  }
  return "(no instability)";
}

}  // namespace

TEST_CASE("a resolved collision passes the checks; an unresolved one is stopped with its pair named", "[stability]") {
  const double r = 0.05, v = 100.0;  // 1 m/s head-on
  for (const double dt_fraction : {0.02, 0.8}) {
    EngineSettings s = open_box(1.0, spec_contact(0.0));
    s.dt = dt_fraction * collision_time(r);
    s.health_every = 1;
    Simulation sim(s, make_particles({{{-0.051, 0, 0}, {v, 0, 0}, {}, r}, {{0.051, 0, 0}, {-v, 0, 0}, {}, r}}), {});
    sim.setup();
    const std::string what = instability(sim, static_cast<long>(std::ceil(4.0 * collision_time(r) / s.dt)) + 10);
    INFO(what);
    if (dt_fraction < 0.1) {
      CHECK(what == "(no instability)");  // the peak overlap is v sqrt(meff / kn) = 3 % of r
    } else {
      CHECK_THAT(what, Catch::Contains("particles id 0 and id 1 overlap by") && Catch::Contains("max_overlap = 10 %") &&
                           Catch::Contains("lower [run].dt") && Catch::Contains("collision time"));
    }
  }
}

TEST_CASE("a non-finite value is stopped with the particle and its state named", "[stability]") {
  EngineSettings s = open_box(1.0, spec_contact(0.5), {0, -981, 0});
  s.health_every = 10;
  Particles p = make_particles({{{0, 0, 0}, {0, 0, 0}, {}, 0.05}, {{0.3, 0, 0}, {0, 0, 0}, {}, 0.05}});
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.v);
  v(1, 2) = std::numeric_limits<double>::quiet_NaN();
  Kokkos::deep_copy(p.v, v);
  Simulation sim(s, p, {});
  sim.setup();
  const std::string what = instability(sim, 10);
  INFO(what);
  CHECK_THAT(what, Catch::Contains("step 10") && Catch::Contains("particle id 1 has a non-finite state") &&
                       Catch::Contains("nan"));
}

TEST_CASE("a particle leaving a non-periodic box is stopped with its position", "[stability]") {
  EngineSettings s = open_box(0.5, spec_contact(0.0));
  s.health_every = 50;
  Simulation sim(s, make_particles({{{0.4, 0, 0}, {200.0, 0, 0}, {}, 0.05}}), {});  // 1 mm per 500 steps
  sim.setup();
  const std::string what = instability(sim, 2000);
  INFO(what);
  CHECK_THAT(what, Catch::Contains("particle id 0 left the box") && Catch::Contains("step 550"));
}

TEST_CASE("a sphere driven deep into a wall is stopped with the wall named", "[stability]") {
  const double r = 0.05;
  EngineSettings s = open_box(1.0, spec_contact(0.0));
  s.dt = 0.8 * collision_time(2.0 * r);  // a wall contact lasts sqrt(2) longer than a pair's: still unresolved
  s.health_every = 1;
  const PlaneWall floor = plane_wall({0, 0, 0}, {0, 1, 0}, spec_contact(0.0));
  Simulation sim(s, make_particles({{{0, 0.051, 0}, {0, -100.0, 0}, {}, r}}), {floor});
  sim.setup();
  const std::string what = instability(sim, 200);
  INFO(what);
  CHECK_THAT(what, Catch::Contains("particle id 0 overlaps wall 0 by"));
}
