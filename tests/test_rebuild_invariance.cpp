// Forces, torques and contact history do not depend on when the neighbour list was rebuilt or on the
// order of the particles in memory. With the full-list kernel the force sum runs over partners in id
// order, so results are bitwise identical; the colored kernel (the CPU default) sums in a geometric
// order fixed at each rebuild, so it agrees to round-off (1e-12 relative), with the history exact.
#include <catch2/catch.hpp>
#include <map>
#include <numeric>

#include "helpers.hpp"
#include "kdem/random.hpp"

using namespace kdem;

namespace {

// A dense frictional pile on a tilted wall and a floor, periodic in z, run until contacts and
// history are well developed.
Simulation make_pile(int reorder_every, PairKernel kernel) {
  SceneConfig c;
  c.dt = 1e-6;
  c.lo = {0, 0, 0};
  c.hi = {1.2, 1.2, 0.45};
  c.periodic = {false, false, true};
  c.gravity = {0, -981, 0};
  c.count = 300;
  c.diameter = 0.1;
  c.polydispersity = 0.1;
  c.density = 2.5;
  c.insert_lo = {0.0, 0.1, 0.0};
  c.insert_hi = {1.2, 1.2, 0.45};
  c.initial_speed = 0.0;
  c.kn = 2.568e6, c.kt = 2.0 / 7.0 * c.kn, c.gamma_n = 5.094e3, c.gamma_t = 0.5 * c.gamma_n, c.mu = 0.5;
  c.skin = 0.01;
  c.reorder_every = reorder_every;
  c.seed = 7;
  WallConfig floor;
  floor.point = {0, 0.05, 0};
  floor.normal = {0, 1, 0};
  floor.mu = 0.3;
  WallConfig tilt;
  tilt.point = {0, 0.3, 0};
  tilt.normal = {-0.3420201433256687, 0.9396926207859084, 0};
  tilt.mu = 0.5;
  tilt.bounded = true;
  tilt.along = {0.9396926207859084, 0.3420201433256687, 0};
  tilt.s_lo = 0.0, tilt.s_hi = 0.7;
  WallConfig left, right;
  left.point = {0, 0, 0};
  left.normal = {1, 0, 0};
  right.point = {1.2, 0, 0};
  right.normal = {-1, 0, 0};
  left.mu = right.mu = 0.0;  // one frictionless wall kind in the mix
  c.walls = {floor, tilt, left, right};
  const auto walls = make_walls(c);
  EngineSettings settings = engine_settings(c);
  settings.pair_kernel = kernel;
  Simulation sim(settings, to_device(insert_particles(c, walls)), walls);
  return sim;
}

struct State {
  std::map<int, std::array<double, 12>> by_id;        // x, v, omega, f/torque... keyed by id
  std::map<std::pair<int, int>, std::array<double, 3>> history;  // touching pairs (id_i, id_j)
  std::map<std::pair<int, int>, std::array<double, 3>> wall_history;
};

State capture(const Simulation& sim) {
  State s;
  HostParticles h = to_host(sim.particles());
  for (int i = 0; i < h.n; ++i)
    s.by_id[h.id(i)] = {h.x(i, 0), h.x(i, 1), h.x(i, 2), h.v(i, 0), h.v(i, 1), h.v(i, 2),
                        h.f(i, 0), h.f(i, 1), h.f(i, 2), h.torque(i, 0), h.torque(i, 1), h.torque(i, 2)};
  const NeighborList& l = sim.neighbor_list();
  auto cnt = host_copy(l.count);
  auto pid = host_copy(l.partner_ids);
  auto hist = host_copy(l.history);
  for (int i = 0; i < h.n; ++i)
    for (int k = 0; k < cnt(i); ++k)
      if (hist(i, k, 0) != 0 || hist(i, k, 1) != 0 || hist(i, k, 2) != 0)
        s.history[{h.id(i), pid(i, k)}] = {hist(i, k, 0), hist(i, k, 1), hist(i, k, 2)};
  auto wh = host_copy(sim.wall_history());
  for (int i = 0; i < h.n; ++i)
    for (size_t w = 0; w < wh.extent(1); ++w)
      if (wh(i, w, 0) != 0 || wh(i, w, 1) != 0 || wh(i, w, 2) != 0)
        s.wall_history[{h.id(i), static_cast<int>(w)}] = {wh(i, w, 0), wh(i, w, 1), wh(i, w, 2)};
  return s;
}

void require_identical(const State& a, const State& b, bool bitwise = true) {
  REQUIRE(a.by_id.size() == b.by_id.size());
  double max_rel = 0;
  for (const auto& [id, va] : a.by_id) {
    const auto& vb = b.by_id.at(id);
    for (int k = 0; k < 12; ++k) {
      const double scale = std::max(std::fabs(va[k]), 1e-300);
      max_rel = std::max(max_rel, std::fabs(va[k] - vb[k]) / scale);
    }
  }
  INFO("largest relative difference " << max_rel);
  CHECK(max_rel <= 1e-12);
  if (bitwise) CHECK(a.by_id == b.by_id);
  CHECK(a.history == b.history);
  CHECK(a.wall_history == b.wall_history);
}

}  // namespace

// Evaluating forces may rescale the history of sliding contacts (the Coulomb cap, as in LAMMPS), so
// a re-evaluation is compared with a first evaluation from the same state: each variant runs its own
// identical (deterministic) pile to that state.
Simulation developed_pile(PairKernel kernel) {
  Simulation sim = make_pile(0, kernel);
  sim.setup();
  sim.run(60000);  // 0.06 s: the pile has landed and is compacting
  return sim;
}

TEST_CASE("forces and history survive a forced rebuild and a random permutation", "[neighbor][history]") {
  const PairKernel kernel = GENERATE(PairKernel::full_list, PairKernel::colored);
  const bool bitwise = kernel == PairKernel::full_list;
  INFO((bitwise ? "full-list kernel" : "colored kernel"));
  Simulation ref = developed_pile(kernel);
  ref.evaluate_forces();
  const State before = capture(ref);
  // A developed contact network (the colored kernel keeps each contact's history once).
  REQUIRE(before.history.size() > (bitwise ? 100u : 50u));
  REQUIRE(before.wall_history.size() > 5);

  SECTION("forced rebuild") {
    Simulation sim = developed_pile(kernel);
    sim.rebuild_neighbors(false);
    sim.evaluate_forces();
    require_identical(before, capture(sim), bitwise);
  }
  SECTION("random permutation of particle order") {
    Simulation sim = developed_pile(kernel);
    Rng rng(99);
    std::vector<int> order(sim.particles().n);
    std::iota(order.begin(), order.end(), 0);
    for (size_t k = order.size() - 1; k > 0; --k) std::swap(order[k], order[static_cast<size_t>(rng.uniform() * (k + 1))]);
    IntView perm("perm", order.size());
    auto hp = Kokkos::create_mirror_view(perm);
    for (size_t k = 0; k < order.size(); ++k) hp(k) = order[k];
    Kokkos::deep_copy(perm, hp);
    sim.permute(perm);
    sim.evaluate_forces();
    require_identical(before, capture(sim), bitwise);
  }
}

TEST_CASE("full-list trajectories do not depend on spatial reordering or rebuild timing", "[neighbor][history]") {
  Simulation plain = make_pile(0, PairKernel::full_list);
  Simulation sorted = make_pile(1, PairKernel::full_list);  // reorder at every rebuild
  plain.setup();
  sorted.setup();
  for (int k = 0; k < 10; ++k) {
    plain.run(100);
    sorted.run(100);
    // Extra rebuilds in one of them only.
    sorted.rebuild_neighbors(k % 2 == 0);
  }
  require_identical(capture(plain), capture(sorted));
}
