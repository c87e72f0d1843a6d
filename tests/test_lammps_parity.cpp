// Parity with LAMMPS gran/hooke/history + wall/gran/region + nve/sphere on a small polydisperse
// scene (gravity, friction with tangential damping, a tilted frictional wall, periodic z), from
// golden dumps made by scripts/make-parity-golden (tests/lammps/parity.in). LAMMPS itself is not needed.
#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "helpers.hpp"

using namespace kdem;

namespace {

const std::string kDir = std::string(KDEM_TEST_DATA) + "/parity/";

struct Row {
  double radius, mass, x[3], v[3], w[3];
};

std::map<int, Row> read_dump(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::string line;
  std::getline(in, line);
  REQUIRE(line == "id,radius,mass,x,y,z,vx,vy,vz,wx,wy,wz");
  std::map<int, Row> rows;
  while (std::getline(in, line)) {
    int id;
    Row r;
    const int got = std::sscanf(line.c_str(), "%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &id, &r.radius, &r.mass,
                                &r.x[0], &r.x[1], &r.x[2], &r.v[0], &r.v[1], &r.v[2], &r.w[0], &r.w[1], &r.w[2]);
    REQUIRE(got == 12);
    rows[id] = r;
  }
  return rows;
}

std::array<double, 3> vec(const toml::table& t, const char* key) {
  const toml::array& a = *t[key].as_array();
  return {a[0].value<double>().value(), a[1].value<double>().value(), a[2].value<double>().value()};
}

struct Deviation {
  double x, v, w;  // max |kdem - LAMMPS| over particles and components, over the field's largest magnitude
};

Deviation compare(const HostParticles& h, const std::map<int, Row>& ref, const Box& box) {
  double dx = 0, dv = 0, dw = 0, sx = 0, sv = 0, sw = 0;
  REQUIRE(static_cast<size_t>(h.n) == ref.size());
  for (int i = 0; i < h.n; ++i) {
    const Row& r = ref.at(h.id(i));
    Vec3 d = {h.x(i, 0) - r.x[0], h.x(i, 1) - r.x[1], h.x(i, 2) - r.x[2]};
    d = box.minimum_image(d);  // LAMMPS wraps z at its rebuilds, kdem never does
    const double dd[3] = {d.x, d.y, d.z};
    for (int a = 0; a < 3; ++a) {
      dx = std::max(dx, std::fabs(dd[a]));
      dv = std::max(dv, std::fabs(h.v(i, a) - r.v[a]));
      dw = std::max(dw, std::fabs(h.omega(i, a) - r.w[a]));
      sx = std::max(sx, std::fabs(r.x[a]));
      sv = std::max(sv, std::fabs(r.v[a]));
      sw = std::max(sw, std::fabs(r.w[a]));
    }
  }
  return {dx / sx, dv / sv, dw / sw};
}

}  // namespace

TEST_CASE("LAMMPS parity: trajectories agree to 1e-10 after 200 steps, < 1e-6 after 2000", "[lammps][parity]") {
  // Both pair kernels (they differ from each other, as from LAMMPS, only in summation order).
  const PairKernel kernel = GENERATE(PairKernel::full_list, PairKernel::colored);
  const toml::table scene = toml::parse_file(kDir + "scene.toml");
  EngineSettings s;
  const auto lo = vec(scene, "box_lo"), hi = vec(scene, "box_hi");
  const toml::array& per = *scene["periodic"].as_array();
  for (int a = 0; a < 3; ++a) {
    s.box.lo[a] = lo[a];
    s.box.hi[a] = hi[a];
    s.box.periodic[a] = per[a].value<bool>().value();
  }
  auto num = [&](const char* k) { return scene[k].value<double>().value(); };
  s.contact = {num("kn"), num("kt"), num("gamma_n"), num("gamma_t"), num("mu")};
  const auto g = vec(scene, "gravity");
  s.gravity = {g[0], g[1], g[2]};
  s.dt = num("dt");
  s.skin = num("skin");
  s.reorder_every = 5;  // reordering must not matter either
  s.pair_kernel = kernel;
  PlaneWall wall{};
  const auto wp = vec(scene, "wall_point"), wn = vec(scene, "wall_normal_unit");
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
