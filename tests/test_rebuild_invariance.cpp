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
  s.history = pair_history_by_ids(sim.neighbor_list(), sim.particles().id);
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
  Simulation sim = test::frictional_pile(0, kernel);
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
  // A developed contact network (each contact's history is stored once, by its owner).
  REQUIRE(before.history.size() > 50u);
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
  Simulation plain = test::frictional_pile(0, PairKernel::full_list);
  Simulation sorted = test::frictional_pile(1, PairKernel::full_list);  // reorder at every rebuild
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

// Different rebuild intervals come from different skins: the same configuration, with its history,
// gives the same forces whatever the skin (bitwise with the full-list kernel, whose rows are summed
// in partner-id order and whose extra, non-touching partners add nothing; to round-off with the
// colored kernel, whose order follows the cells).
TEST_CASE("forces on a fixed configuration do not depend on the skin (the rebuild interval)", "[neighbor][history]") {
  const PairKernel kernel = GENERATE(PairKernel::full_list, PairKernel::colored);
  Simulation developed = developed_pile(kernel);
  const EngineState state = developed.save_state();
  std::vector<State> results;
  for (const double skin : {0.002, 0.01, 0.04}) {
    Simulation sim = test::frictional_pile(0, kernel);
    EngineSettings s = sim.settings();
    s.skin = skin;
    Simulation other(s, test::frictional_pile(0, kernel).particles(), sim.walls());
    other.restore_state(state);
    other.evaluate_forces();
    results.push_back(capture(other));
  }
  for (size_t k = 1; k < results.size(); ++k) require_identical(results[0], results[k], kernel == PairKernel::full_list);
}
