// Parity with LAMMPS gran/hooke/history + wall/gran/region + nve/sphere on a small polydisperse
// scene (gravity, friction with tangential damping, a tilted frictional wall, periodic z), from
// golden dumps made by scripts/make-parity-golden (tests/lammps/parity.in). LAMMPS itself is not needed.
#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "golden_scene.hpp"
#include "helpers.hpp"
#include "lammps_dump.hpp"
#include "test_data_dir.hpp"

using namespace kdem;

using namespace kdem::test;

namespace {

const std::string kDir = std::string(KDEM_TEST_DATA) + "/parity/";

}  // namespace

TEST_CASE("LAMMPS parity: trajectories agree to 1e-10 after 200 steps, < 1e-6 after 2000", "[lammps][parity]") {
  // Both pair kernels (they differ from each other, as from LAMMPS, only in summation order).
  const PairKernel kernel = GENERATE(PairKernel::full_list, PairKernel::colored);
  const GoldenScene scene(kDir + "scene.toml");
  EngineSettings s;
  const auto lo = scene.vec3("box_lo"), hi = scene.vec3("box_hi");
  const auto per = scene.flags3("periodic");
  for (int a = 0; a < 3; ++a) {
    s.box.lo[a] = lo[a];
    s.box.hi[a] = hi[a];
    s.box.periodic[a] = per[a];
  }
  auto num = [&](const char* k) { return scene.number(k); };
  s.contact = {num("kn"), num("kt"), num("gamma_n"), num("gamma_t"), num("mu")};
  const auto g = scene.vec3("gravity");
  s.gravity = {g[0], g[1], g[2]};
  s.dt = num("dt");
  s.skin = num("skin");
  s.reorder_every = 5;  // reordering must not matter either
  s.pair_kernel = kernel;
  PlaneWall wall{};
  const auto wp = scene.vec3("wall_point"), wn = scene.vec3("wall_normal_unit");
  wall.point = {wp[0], wp[1], wp[2]};
  wall.normal = {wn[0], wn[1], wn[2]};
  wall.contact = {num("kn_wall"), num("kt_wall"), num("gamma_n_wall"), num("gamma_t_wall"), num("mu_wall")};
  wall.active = 1;

  const auto initial = read_dump(kDir + "step_000000.csv");
  HostParticles h = make_host_particles(static_cast<int>(initial.size()));
  int i = 0;
  for (const auto& [id, r] : initial) {
    h.id(i) = id;
    h.radius(i) = r.radius;
    h.mass(i) = r.mass;  // LAMMPS's own rmass, to the last bit
    for (int a = 0; a < 3; ++a) h.x(i, a) = r.x[a], h.v(i, a) = r.v[a], h.omega(i, a) = r.w[a];
    ++i;
  }
  Simulation sim(s, to_device(h), {wall});
  sim.setup();
  std::printf("LAMMPS parity, %s kernel (max deviation / largest magnitude):\n  step   position      velocity      angular vel\n",
              kernel == PairKernel::colored ? "colored" : "full-list");
  for (long step : {200L, 500L, 1000L, 2000L}) {
    sim.run(step - sim.step_count());
    char name[64];
    std::snprintf(name, sizeof name, "step_%06ld.csv", step);
    const Deviation d = compare(to_host(sim.particles()), read_dump(kDir + name), s.box);
    std::printf("  %5ld  %.3e     %.3e     %.3e\n", step, d.x, d.v, d.w);
    INFO("step " << step << ": position " << d.x << ", velocity " << d.v << ", angular velocity " << d.w);
    const double tol = step <= 200 ? 1e-10 : 1e-6;
    CHECK(d.x < tol);
    CHECK(d.v < tol);
    CHECK(d.w < tol);
  }
}
