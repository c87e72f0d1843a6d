// Engine features beyond the contact law: insertion and deletion keep every other particle's state
// and history, a frictionless scene carries no history, and walls switch on and off.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unistd.h>

#include "helpers.hpp"
#include "kdem/hopper_config.hpp"
#include "kdem/interrupt.hpp"
#include "kdem/runner.hpp"
#include "test_data_dir.hpp"

using namespace kdem;
using test::Sphere;

namespace {

// A small frictional heap on a floor, developed enough to have contact history.
Simulation heap(double mu, PairKernel kernel = PairKernel::automatic) {
  SceneConfig c;
  c.lo = {0, 0, 0};
  c.hi = {0.8, 1.0, 0.4};
  c.periodic = {true, false, true};
  c.gravity = {0, -981, 0};
  c.count = 120;
  c.insert_lo = {0, 0.02, 0};
  c.insert_hi = c.hi;
  c.kn = 2.568e6, c.kt = 2.0 / 7.0 * c.kn, c.gamma_n = 5.094e3, c.mu = mu;
  c.skin = 0.01;
  c.initial_speed = 0.0;
  WallConfig floor;
  floor.point = {0, 0, 0};
  floor.normal = {0, 1, 0};
  floor.mu = mu;
  c.walls = {floor};
  const auto walls = make_walls(c);
  EngineSettings s = engine_settings(c);
  s.pair_kernel = kernel;
  Simulation sim(s, to_device(insert_particles(c, walls)), walls);
  sim.setup();
  sim.run(80000);  // 0.08 s: landed and piling up
  return sim;
}

PairHistoryMap contact_history(const Simulation& sim) {
  return pair_history_by_ids(sim.neighbor_list(), sim.particles().id);
}

}  // namespace

TEST_CASE("deleting particles keeps the others' state and the history of contacts between them", "[engine]") {
  Simulation sim = heap(0.5);
  const auto before = contact_history(sim);
  REQUIRE(before.size() > 20);
  HostParticles h0 = to_host(sim.particles());
  // Delete every particle with an odd id.
  IntView keep("keep", h0.n);
  auto hk = Kokkos::create_mirror_view(keep);
  std::set<int> removed;
  for (int i = 0; i < h0.n; ++i) {
    hk(i) = h0.id(i) % 2 == 0;
    if (!hk(i)) removed.insert(h0.id(i));
  }
  Kokkos::deep_copy(keep, hk);
  sim.remove_particles(keep);
  HostParticles h1 = to_host(sim.particles());
  REQUIRE(h1.n == h0.n - static_cast<int>(removed.size()));
  std::map<int, int> row0;
  for (int i = 0; i < h0.n; ++i) row0[h0.id(i)] = i;
  for (int i = 0; i < h1.n; ++i) {
    const int r = row0.at(h1.id(i));
    REQUIRE(removed.count(h1.id(i)) == 0);
    for (int a = 0; a < 3; ++a) {
      CHECK(h1.x(i, a) == h0.x(r, a));
      CHECK(h1.v(i, a) == h0.v(r, a));
      CHECK(h1.omega(i, a) == h0.omega(r, a));
    }
  }
  // Every contact between two survivors keeps its history exactly; none refers to a removed particle.
  const auto after = contact_history(sim);
  size_t kept = 0;
  for (const auto& [key, value] : before)
    if (!removed.count(key.first) && !removed.count(key.second)) {
      ++kept;
      REQUIRE(after.count(key) == 1);
      CHECK(after.at(key) == value);
    }
  CHECK(after.size() == kept);
  sim.run(100);  // and it runs on
}

TEST_CASE("inserting particles keeps existing history; new particles start without it", "[engine]") {
  Simulation sim = heap(0.5);
  const auto before = contact_history(sim);
  HostParticles add = make_host_particles(2);
  for (int k = 0; k < 2; ++k) {
    add.id(k) = 1000 + k;
    add.radius(k) = 0.05;
    add.mass(k) = sphere_mass(0.05, 2.5);
    add.x(k, 0) = 0.2 + 0.3 * k, add.x(k, 1) = 0.95, add.x(k, 2) = 0.2;
  }
  sim.insert_particles(add);
  REQUIRE(sim.particles().n == 122);
  CHECK(contact_history(sim) == before);
  sim.run(100);
}

TEST_CASE("particles inserted into an empty scene with a frictional wall get wall history rows", "[engine][walls]") {
  const HookeParams c = test::spec_contact(0.5);
  EngineSettings s = test::open_box(2.0, c, {0, -981, 0});
  const std::vector<PlaneWall> floor = {test::plane_wall({0, 0, 0}, {0, 1, 0}, c)};
  Simulation sim(s, to_device(make_host_particles(0)), floor);
  sim.setup();
  REQUIRE(sim.wall_friction());
  // Ten spheres sliding along the floor, so their wall contacts build up shear history.
  auto sliders = [](int first_id) {
    HostParticles add = make_host_particles(10);
    for (int k = 0; k < 10; ++k) {
      add.id(k) = first_id + k;
      add.radius(k) = 0.05;
      add.mass(k) = sphere_mass(0.05, 2.5);
      add.x(k, 0) = -0.9 + 0.15 * k, add.x(k, 1) = 0.0499, add.x(k, 2) = 0.0;
      add.v(k, 0) = 10.0;
    }
    return add;
  };
  for (int round = 0; round < 2; ++round) {
    INFO("round " << round);
    sim.insert_particles(sliders(100 * round));
    REQUIRE(sim.particles().n == 10);
    REQUIRE(sim.wall_history().extent(0) == 10);
    sim.run(20);  // within the first impact (a contact lasts about 40 steps)
    auto h = host_copy(sim.wall_history());
    double sliding_history = 0.0;
    for (int i = 0; i < 10; ++i) sliding_history += std::fabs(h(i, 0, 0));
    CHECK(sliding_history > 0.0);
    CHECK(std::isfinite(sliding_history));
    // Remove them all: the next round inserts into an empty scene again.
    IntView keep("keep", 10);
    Kokkos::deep_copy(keep, 0);
    sim.remove_particles(keep);
    REQUIRE(sim.particles().n == 0);
    sim.run(10);
  }
}

TEST_CASE("a frictionless scene allocates no history and does no rotational work", "[engine]") {
  Simulation sim = heap(0.0);
  CHECK_FALSE(sim.friction());
  CHECK_FALSE(sim.wall_friction());
  CHECK(sim.neighbor_list().history.extent(0) == 0);
  CHECK(sim.wall_history().extent(0) == 0);
  auto w = host_copy(sim.particles().omega);
  double max_w = 0;
  for (size_t i = 0; i < w.extent(0); ++i)
    for (int a = 0; a < 3; ++a) max_w = std::max(max_w, std::fabs(w(i, a)));
  CHECK(max_w == 0.0);  // no torque ever acts
}

TEST_CASE("forcing the colored pair kernel on a device backend is warned about, and only there", "[engine]") {
  const bool host = Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible;
  const std::string w = pair_kernel_backend_warning(PairKernel::colored);
  CHECK(w.empty() == host);
  if (!host) CHECK(w.find("pair_kernel") != std::string::npos);
  CHECK(pair_kernel_backend_warning(PairKernel::automatic).empty());
  CHECK(pair_kernel_backend_warning(PairKernel::full_list).empty());
}

TEST_CASE("a gate wall holds a sphere while on and lets it fall when switched off", "[engine][walls]") {
  const HookeParams c = test::spec_contact(0.5);
  EngineSettings s = test::open_box(2.0, c, {0, -981, 0});
  // A bounded gate: the strip x in [-0.5, 0.5] of the plane y = 0.
  PlaneWall gate = test::plane_wall({0, 0, 0}, {0, 1, 0}, c);
  gate.bounded = 1;
  gate.along = {1, 0, 0};
  gate.s_lo = -0.5, gate.s_hi = 0.5;
  const double m = sphere_mass(0.05, 2.5), rest = 0.05 - m * 981 / c.kn;  // static overlap m g / kn
  Simulation sim(s, test::make_particles({Sphere{{0, rest, 0}, {0, 0, 0}, {0, 0, 0}, 0.05}}), {gate});
  sim.setup();
  sim.run(20000);  // 0.02 s resting on the closed gate
  HostParticles h = to_host(sim.particles());
  CHECK(h.x(0, 1) == Approx(rest).epsilon(1e-9));
  sim.set_wall_active(0, false);
  CHECK(sim.wall_history().extent(0) == 1);
  sim.run(20000);  // free fall for 0.02 s
  h = to_host(sim.particles());
  // Free fall from rest; the first half kick after opening still carries the gate's last force
  // (velocity Verlet uses the force of the previous evaluation): at most g dt of difference.
  CHECK(h.v(0, 1) == Approx(-981 * 0.02).margin(981 * 1e-6));
  // Past the end of the strip a sphere misses the gate: the wall ends where its extent says.
  Simulation edge(s, test::make_particles({Sphere{{0.6, rest, 0}, {0, 0, 0}, {0, 0, 0}, 0.05}}), {gate});
  edge.setup();
  edge.run(20000);
  CHECK(to_host(edge.particles()).x(0, 1) < 0.0);
}

// step() fuses the force reset into the first half step and the wall pass into the second; run()
// also joins each step's second half to the next step's first; with profiling on, every kernel runs
// on its own (to time it). All three must give the same bits, over steps with neighbour rebuilds
// and spatial reorders, for each combination of particle and wall friction (they select different
// fused kernels) and both pair kernels.
TEST_CASE("the fused passes of a step, and steps joined by run(), give the bits of the kernels run one by one",
          "[engine][walls]") {
  struct Friction {
    double particle_mu, wall_mu_scale;
  };
  const Friction fr = GENERATE(Friction{0.5, 1.0}, Friction{0.0, 1.0}, Friction{0.5, 0.0}, Friction{0.0, 0.0});
  const PairKernel kernel = GENERATE(PairKernel::colored, PairKernel::full_list);
  INFO("particle mu " << fr.particle_mu << ", wall mu x " << fr.wall_mu_scale << ", "
                      << (kernel == PairKernel::colored ? "colored" : "full list"));
  Simulation fused = test::frictional_pile(1, kernel, fr.particle_mu, fr.wall_mu_scale);
  Simulation one_by_one = test::frictional_pile(1, kernel, fr.particle_mu, fr.wall_mu_scale);
  Simulation joined = test::frictional_pile(1, kernel, fr.particle_mu, fr.wall_mu_scale);
  one_by_one.set_profiling(true);
  fused.setup();
  one_by_one.setup();
  joined.setup();
  const long builds_before = fused.neighbor_builds();
  for (int k = 0; k < 7000; ++k) {  // 7 ms of falling from rest: four rebuilds
    fused.step();
    one_by_one.step();
  }
  // Runs of uneven lengths, across health checks (every 100 steps) and neighbour builds.
  for (long steps : {1L, 2L, 97L, 1000L, 3L, 2897L, 3000L}) joined.run(steps);
  REQUIRE(joined.step_count() == fused.step_count());
  INFO("neighbour builds " << builds_before << " -> " << fused.neighbor_builds());
  REQUIRE(fused.neighbor_builds() > builds_before + 2);  // rebuilds (with reorders) happened
  REQUIRE(fused.neighbor_builds() == one_by_one.neighbor_builds());
  REQUIRE(joined.neighbor_builds() == one_by_one.neighbor_builds());
  const HostParticles b = to_host(one_by_one.particles());
  double max_speed = 0.0;
  for (int i = 0; i < b.n; ++i)
    for (int c = 0; c < 3; ++c) max_speed = std::max(max_speed, std::fabs(b.v(i, c)));
  CHECK(max_speed > 1.0);  // the pile is still moving: the comparison sees dynamics
  for (const Simulation* sim : {&fused, &joined}) {
    INFO((sim == &fused ? "step() after step()" : "run()"));
    const HostParticles a = to_host(sim->particles());
    REQUIRE(a.n == b.n);
    long differing = 0;
    for (int i = 0; i < a.n; ++i) {
      for (int c = 0; c < 3; ++c) {
        differing += a.x(i, c) != b.x(i, c) || a.v(i, c) != b.v(i, c) || a.omega(i, c) != b.omega(i, c) ||
                     a.f(i, c) != b.f(i, c) || a.torque(i, c) != b.torque(i, c);
      }
    }
    CHECK(differing == 0);
  }
}

TEST_CASE("a box run stopped by Ctrl-C writes its files as of that step, marked incomplete", "[engine][cli]") {
  namespace fs = std::filesystem;
  const SceneConfig c = parse_scene_config(read_config_file(std::string(KDEM_TEST_DATA) + "/../cli/determinism.toml"),
                                           "determinism.toml");
  REQUIRE(c.steps > 1);
  RunOptions o;
  o.out_dir = (fs::temp_directory_path() / ("kdem-interrupt-" + std::to_string(getpid()))).string();
  o.progress = false;
  fs::remove_all(o.out_dir);
  request_interrupt();  // as if Ctrl-C arrived during the first step
  const RunResult r = run_scene(c, o);
  clear_interrupt();
  CHECK(r.interrupted);
  CHECK(r.steps == 1);
  auto text = [&](const char* name) {
    std::ifstream in(fs::path(o.out_dir) / name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  const std::string run = text("run.json");
  CHECK_THAT(run, Catch::Contains("\"complete\": false") && Catch::Contains("\"interrupted\": true") &&
                      Catch::Contains("\"steps\": 1,") && Catch::Contains("\"steps_planned\": " + std::to_string(c.steps)));
  // thermo.csv: the header, step 0 and the step it stopped at.
  const std::string thermo = text("thermo.csv");
  CHECK(std::count(thermo.begin(), thermo.end(), '\n') == 3);
  CHECK_THAT(thermo, Catch::Contains("\n1,"));
  CHECK(fs::file_size(fs::path(o.out_dir) / "particles_final.csv") > 0);
  // Uninterrupted, the same run says it is complete.
  SceneConfig shorter = c;
  shorter.steps = 3;
  const RunResult full = run_scene(shorter, o);
  CHECK_FALSE(full.interrupted);
  CHECK(full.steps == 3);
  CHECK_THAT(text("run.json"), Catch::Contains("\"complete\": true"));
  fs::remove_all(o.out_dir);
}
