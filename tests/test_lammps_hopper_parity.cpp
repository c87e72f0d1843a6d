// Parity with LAMMPS in a hopper in steady flow (golden dumps from scripts/make-hopper-parity-golden,
// tests/lammps/hopper_parity.in): a dense packing with long-lived sliding contacts draining through
// the orifice, its side walls kdem's bounded strips (HopperGeometry::make_walls) against LAMMPS's
// `region prism` plates, gate open. Where tests/data/parity/ checks the contact law in a dilute gas
// on one plane, this checks it where the hopper study needs it: in the flowing bed and at the
// orifice edges. LAMMPS itself is not needed.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "golden_scene.hpp"
#include "helpers.hpp"
#include "kdem/hopper_geometry.hpp"
#include "lammps_dump.hpp"
#include "test_data_dir.hpp"

using namespace kdem;
using namespace kdem::test;

TEST_CASE("LAMMPS hopper parity: a draining hopper agrees with LAMMPS, orifice edges included",
          "[lammps][parity][hopper]") {
  const PairKernel kernel = GENERATE(PairKernel::full_list, PairKernel::colored);
  const std::string dir = std::string(KDEM_TEST_DATA) + "/hopper_parity/";
  const GoldenScene scene(dir + "scene.toml");
  auto num = [&](const char* k) { return scene.number(k); };
  const HopperGeometry g(num("orifice_width"), num("wall_angle_deg") * M_PI / 180.0, num("height"), num("below_exit"),
                         num("thickness"));
  EngineSettings s;
  const auto lo = scene.vec3("box_lo"), hi = scene.vec3("box_hi");
  for (int a = 0; a < 3; ++a) {
    s.box.lo[a] = lo[a];
    s.box.hi[a] = hi[a];
    s.box.periodic[a] = a == 2;
  }
  s.contact = {num("kn"), num("kt"), num("gamma_n"), num("gamma_t"), num("mu")};
  s.gravity = {0.0, -num("gravity"), 0.0};
  s.dt = num("dt");
  s.skin = num("skin");
  s.reorder_every = 5;
  s.pair_kernel = kernel;
  std::vector<PlaneWall> walls = g.make_walls({num("kn"), num("kt"), num("gamma_n"), num("gamma_t"), num("mu_wall")});
  walls[HopperGeometry::kGate].active = 0;  // open

  const auto initial = read_dump(dir + "step_000000.csv");
  HostParticles h = make_host_particles(static_cast<int>(initial.size()));
  int i = 0;
  for (const auto& [id, r] : initial) {
    h.id(i) = id;
    h.radius(i) = r.radius;
    h.mass(i) = r.mass;
    for (int a = 0; a < 3; ++a) h.x(i, a) = r.x[a], h.v(i, a) = r.v[a], h.omega(i, a) = r.w[a];
    ++i;
  }
  Simulation sim(s, to_device(h), walls);
  sim.setup();
  std::printf("LAMMPS hopper parity, %s kernel, %d particles (max deviation / largest magnitude):\n"
              "  step   position      velocity      angular vel\n",
              kernel == PairKernel::colored ? "colored" : "full-list", h.n);
  for (const long step : scene.integers("dump_steps")) {
    if (step == 0) continue;
    sim.run(step - sim.step_count());
    char name[64];
    std::snprintf(name, sizeof name, "step_%06ld.csv", step);
    const Deviation d = compare(to_host(sim.particles()), read_dump(dir + name), s.box);
    std::printf("  %5ld  %.3e     %.3e     %.3e\n", step, d.x, d.v, d.w);
    INFO("step " << step << ": position " << d.x << ", velocity " << d.v << ", angular velocity " << d.w);
    // The same criteria as the plane-wall parity test: round-off only at first; then round-off grows
    // as the dense packing's chaos amplifies it (about e-fold every 150-250 steps here, measured:
    // 1e-12 at 200 steps, 2e-9 at 2000, 4e-3 at 5000), so beyond 2000 steps the deviation is
    // recorded, not checked. A different force law or edge contact would show at once, far above
    // round-off.
    if (step <= 200) {
      CHECK(d.x < 1e-10);
      CHECK(d.v < 1e-10);
      CHECK(d.w < 1e-10);
    } else if (step <= 2000) {
      CHECK(d.x < 1e-6);
      CHECK(d.v < 1e-6);
      CHECK(d.w < 1e-6);
    }
  }
}
