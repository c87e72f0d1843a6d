// A saved engine state, restored into a fresh Simulation (through an HDF5 file), continues bitwise
// as the original run does: same particle order, positions, velocities, forces, pair and wall
// history, and the same neighbour rebuilds (their timing is part of the state).
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>

#include "helpers.hpp"
#include "kdem/engine_checkpoint.hpp"

using namespace kdem;

namespace {

// Every per-particle array in index order, the histories and the counters, as one comparable value.
struct Flat {
  std::vector<double> reals;
  std::vector<long> ints;
  bool operator==(const Flat& o) const { return reals == o.reals && ints == o.ints; }
};

Flat flatten(const Simulation& sim) {
  const EngineState s = sim.save_state();
  Flat f;
  const HostParticles& p = s.particles;
  for (int i = 0; i < p.n; ++i) {
    f.ints.push_back(p.id(i));
    f.reals.push_back(p.radius(i));
    f.reals.push_back(p.mass(i));
    for (int a = 0; a < 3; ++a)
      for (const auto* v : {&p.x, &p.v, &p.omega, &p.f, &p.torque}) f.reals.push_back((*v)(i, a));
  }
  f.reals.insert(f.reals.end(), s.x_at_build.begin(), s.x_at_build.end());
  f.reals.insert(f.reals.end(), s.history.begin(), s.history.end());
  f.reals.insert(f.reals.end(), s.wall_history.begin(), s.wall_history.end());
  f.ints.insert(f.ints.end(), s.count.begin(), s.count.end());
  f.ints.insert(f.ints.end(), s.partner_ids.begin(), s.partner_ids.end());
  f.ints.insert(f.ints.end(), s.wall_active.begin(), s.wall_active.end());
  f.ints.push_back(s.step);
  f.ints.push_back(s.builds);
  f.ints.push_back(s.capacity);
  return f;
}

std::string first_difference(const Flat& a, const Flat& b) {
  if (a.reals.size() != b.reals.size() || a.ints.size() != b.ints.size()) return "sizes differ";
  for (size_t k = 0; k < a.reals.size(); ++k)
    if (a.reals[k] != b.reals[k])
      return "real " + std::to_string(k) + " of " + std::to_string(a.reals.size()) + ": " + std::to_string(a.reals[k]) +
             " vs " + std::to_string(b.reals[k]);
  for (size_t k = 0; k < a.ints.size(); ++k)
    if (a.ints[k] != b.ints[k]) return "int " + std::to_string(k) + " of " + std::to_string(a.ints.size());
  return "none";
}

}  // namespace

TEST_CASE("a restored engine state continues bitwise, through an HDF5 round trip", "[engine][checkpoint]") {
  const PairKernel kernel = GENERATE(PairKernel::full_list, PairKernel::colored);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("kdem_engine_state_" + std::to_string(static_cast<int>(kernel)) + ".h5"))
          .string();

  // reorder_every = 3: spatial sorts happen between the save and the end, so the particle order
  // after them must come out the same as well.
  Simulation original = test::frictional_pile(3, kernel);
  original.setup();
  original.run(30000);                 // landing: contacts, sliding and wall history
  original.set_wall_active(1, false);  // a wall switched off is part of the state
  original.run(2000);
  {
    H5Output h5(path);
    write_engine_state(h5, "/engine", original.save_state());
  }
  const long builds_at_save = original.neighbor_list().builds;
  original.run(8000);
  REQUIRE(original.neighbor_list().builds > builds_at_save + 2);  // rebuilds happened after the save

  Simulation resumed = test::frictional_pile(3, kernel);  // a fresh engine with the initial state
  {
    const H5Output h5(path, H5Mode::read);
    resumed.restore_state(read_engine_state(h5, "/engine"));
  }
  REQUIRE(resumed.step_count() == 32000);
  REQUIRE(resumed.walls()[1].active == 0);
  resumed.run(8000);
  CHECK(resumed.step_count() == original.step_count());
  CHECK(resumed.neighbor_list().builds == original.neighbor_list().builds);
  const Flat fr = flatten(resumed), fo = flatten(original);
  INFO("kernel " << (kernel == PairKernel::colored ? "colored" : "full_list") << ": " << first_difference(fr, fo));
  CHECK(fr == fo);
  std::filesystem::remove(path);
}

TEST_CASE("a state that does not fit the simulation is refused with a reason", "[engine][checkpoint]") {
  Simulation a = test::frictional_pile(0, PairKernel::full_list);
  a.setup();
  a.run(100);
  EngineState s = a.save_state();
  Simulation b = test::frictional_pile(0, PairKernel::full_list);
  EngineState fewer_walls = s;
  fewer_walls.walls = 2;
  fewer_walls.wall_active.resize(2);
  CHECK_THROWS_WITH(b.restore_state(fewer_walls), Catch::Contains("walls"));
  EngineState no_history = s;
  no_history.count.clear();
  CHECK_THROWS_WITH(b.restore_state(no_history), Catch::Contains("pair history"));
  EngineState short_history = s;
  short_history.history.pop_back();
  CHECK_THROWS_WITH(b.restore_state(short_history), Catch::Contains("pair history"));
}
