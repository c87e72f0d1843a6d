// A sphere on an inclined frictional wall: it rolls without slipping, a = 5/7 g sin(theta), when
// mu >= (2/7) tan(theta), and slides, a = g (sin(theta) - mu cos(theta)), when mu is smaller.
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace kdem;

namespace {

struct SlopeMotion {
  double acceleration;  // least-squares slope of the downhill speed over the second half
  double slip_speed;    // |v - omega r| along the slope at the end (0 when rolling)
  double speed;         // downhill speed at the end
};

// particle_mu is the particles' own friction, which a lone sphere never uses: only the wall's
// friction acts. It selects which kernels run (no particle friction: no pair history or torque).
SlopeMotion run_on_slope(double theta_deg, double mu, double particle_mu,
                         PairKernel kernel = PairKernel::automatic) {
  const double th = theta_deg * M_PI / 180.0, g = 981.0, r = 0.05;
  const HookeParams c = test::spec_contact(mu);
  EngineSettings s = test::open_box(10.0, test::spec_contact(particle_mu), {0.0, -g, 0.0});
  s.pair_kernel = kernel;
  const Vec3 n = {-std::sin(th), std::cos(th), 0.0};
  const Vec3 downhill = {-std::cos(th), -std::sin(th), 0.0};
  const double m = sphere_mass(r, 2.5);
  const double overlap = m * g * std::cos(th) / c.kn;  // static normal equilibrium
  Particles p = test::make_particles({test::Sphere{(r - overlap) * n, {0, 0, 0}, {0, 0, 0}, r}});
  Simulation sim(s, p, {test::plane_wall({0, 0, 0}, n, c)});
  sim.setup();
  const int steps = 20000, every = 10;
  std::vector<double> t, u;
  double slip = 0, speed = 0;
  for (int k = 1; k <= steps; ++k) {
    sim.step();
    if (k % every) continue;
    HostParticles h = to_host(sim.particles());
    const Vec3 v = {h.v(0, 0), h.v(0, 1), h.v(0, 2)};
    speed = dot(v, downhill);
    // Rolling downhill: the contact point (at -r n) is at rest, v + omega x (-r n) = 0.
    const Vec3 w = {h.omega(0, 0), h.omega(0, 1), h.omega(0, 2)};
    slip = std::fabs(dot(v + cross(w, -r * n), downhill));
    if (k > steps / 2) {
      t.push_back(sim.time());
      u.push_back(speed);
    }
  }
  double tm = 0, um = 0;
  for (size_t k = 0; k < t.size(); ++k) tm += t[k], um += u[k];
  tm /= t.size(), um /= t.size();
  double stt = 0, stu = 0;
  for (size_t k = 0; k < t.size(); ++k) stt += (t[k] - tm) * (t[k] - tm), stu += (t[k] - tm) * (u[k] - um);
  return {stu / stt, slip, speed};
}

}  // namespace

// The tangential spring is undamped (gamma_t = 0), so the static friction force rings at about
// omega0 = sqrt(kn/m) ~ 4.4e4 rad/s with a speed amplitude ~ (2/7) g sin(theta) / omega0 ~ 3e-3 cm/s,
// against a speed gain of ~7 cm/s over the 0.02 s run: the fitted acceleration is good to 1e-3.
TEST_CASE("sphere rolls down a frictional incline with a = 5/7 g sin(theta)", "[physics][friction][incline]") {
  const double th = 30.0, g = 981.0;
  REQUIRE(0.5 > 2.0 / 7.0 * std::tan(th * M_PI / 180.0));
  const SlopeMotion m = run_on_slope(th, 0.5, 0.5);
  INFO("a = " << m.acceleration << " slip speed " << m.slip_speed << " speed " << m.speed);
  CHECK(m.acceleration == Approx(5.0 / 7.0 * g * std::sin(th * M_PI / 180.0)).epsilon(1e-3));
  CHECK(m.slip_speed < 1e-3 * m.speed);
}

TEST_CASE("sphere slides down an incline with a = g (sin(theta) - mu cos(theta))", "[physics][friction][incline]") {
  const double th = 30.0, g = 981.0, mu = 0.05;
  REQUIRE(mu < 2.0 / 7.0 * std::tan(th * M_PI / 180.0));
  const SlopeMotion m = run_on_slope(th, mu, mu);
  const double t = th * M_PI / 180.0;
  INFO("a = " << m.acceleration << " slip speed " << m.slip_speed << " speed " << m.speed);
  CHECK(m.acceleration == Approx(g * (std::sin(t) - mu * std::cos(t))).epsilon(1e-3));
  CHECK(m.slip_speed > 0.1 * m.speed);
}

// A frictional wall under frictionless particles: the engine then has no pair friction but must
// still integrate rotation and start each step's torque from zero, or the wall's torque piles up.
TEST_CASE("sphere rolls down a frictional incline under frictionless particle contacts", "[physics][friction][incline]") {
  const double th = 30.0, g = 981.0;
  const PairKernel kernel = GENERATE(PairKernel::colored, PairKernel::full_list);
  const SlopeMotion m = run_on_slope(th, 0.5, 0.0, kernel);
  INFO("kernel " << (kernel == PairKernel::colored ? "colored" : "full_list"));
  INFO("a = " << m.acceleration << " slip speed " << m.slip_speed << " speed " << m.speed);
  CHECK(m.acceleration == Approx(5.0 / 7.0 * g * std::sin(th * M_PI / 180.0)).epsilon(1e-3));
  CHECK(m.slip_speed < 1e-3 * m.speed);
}
