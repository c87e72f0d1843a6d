// The colored CPU sweep's contact list (kernels/kdem/contact_list.hpp): a subset of the Verlet
// list's pairs that must hold every pair that touches until it is refreshed, and must never change
// a result. Checked on a pile falling from rest (Verlet rebuilds with reorders, contacts opening and
// closing), with margins from the engine's default down to one that refreshes the list every few
// steps.
#include <catch2/catch.hpp>
#include <cmath>
#include <set>
#include <utility>

#include "helpers.hpp"

using namespace kdem;

namespace {

// The owned pairs (owner, partner, image) that touch at the current positions.
std::set<std::pair<long, long>> touching_pairs(const Simulation& sim) {
  const HostParticles h = to_host(sim.particles());
  const NeighborList& l = sim.neighbor_list();
  auto offset = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), l.owned_offset);
  auto pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), l.owned_pairs);
  std::set<std::pair<long, long>> out;
  for (int i = 0; i < h.n; ++i)
    for (int e = offset(i); e < offset(i + 1); ++e) {
      const int j = pairs(e, 0);
      const Vec3 d = sim.settings().box.apply_image(
          {h.x(i, 0) - h.x(j, 0), h.x(i, 1) - h.x(j, 1), h.x(i, 2) - h.x(j, 2)}, pairs(e, 1));
      const double rs = h.radius(i) + h.radius(j);
      if (dot(d, d) < rs * rs) out.insert({i, e});
    }
  return out;
}

// The contact list's pairs as (owner, Verlet entry).
std::set<std::pair<long, long>> listed_pairs(const ContactList& c) {
  auto owner = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.owned_owner);
  auto entry = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.entry);
  std::set<std::pair<long, long>> out;
  for (int k = 0; k < c.pairs; ++k) out.insert({owner(k), entry(k)});
  return out;
}

}  // namespace

TEST_CASE("the contact list gives the bits of a sweep over the whole Verlet list", "[neighbor][history]") {
  const double margin = GENERATE(-1.0, 0.002, 0.0002);  // the default (skin / 8), and smaller ones
  INFO("contact margin " << margin << " cm (skin 0.01 cm)");
  Simulation without = test::frictional_pile(1, PairKernel::colored, 0.5, 1.0, 0.0);
  Simulation with = test::frictional_pile(1, PairKernel::colored, 0.5, 1.0, margin);
  Simulation stepped = test::frictional_pile(1, PairKernel::colored, 0.5, 1.0, margin);
  without.setup();
  with.setup();
  stepped.setup();
  for (Simulation* sim : {&without, &with, &stepped}) sim->run(40000);  // 40 ms: landing on the floor
  for (long steps : {1L, 2L, 97L, 1000L, 3L, 2897L, 3000L}) {
    without.run(steps);
    with.run(steps);
  }
  for (int k = 0; k < 7000; ++k) stepped.step();
  REQUIRE(touching_pairs(without).size() > 20);  // landing: contacts closing and opening
  REQUIRE(with.step_count() == without.step_count());
  REQUIRE(stepped.step_count() == without.step_count());
  INFO("neighbour builds " << without.neighbor_builds() << ", contact refreshes " << with.contact_list().refreshes);
  REQUIRE(without.neighbor_builds() > 3);  // rebuilds with reorders happened
  REQUIRE(with.neighbor_builds() == without.neighbor_builds());  // at the same steps: the same bits below
  REQUIRE(with.contact_list().refreshes > with.neighbor_builds());  // refreshed between Verlet builds too
  REQUIRE(without.contact_list().refreshes == 0);
  const HostParticles b = to_host(without.particles());
  double max_speed = 0.0;
  for (int i = 0; i < b.n; ++i)
    for (int c = 0; c < 3; ++c) max_speed = std::max(max_speed, std::fabs(b.v(i, c)));
  CHECK(max_speed > 1.0);  // still moving
  for (const Simulation* sim : {&with, &stepped}) {
    INFO((sim == &with ? "run()" : "step()"));
    const HostParticles a = to_host(sim->particles());
    REQUIRE(a.n == b.n);
    long differing = 0;
    for (int i = 0; i < a.n; ++i)
      for (int c = 0; c < 3; ++c)
        differing += a.x(i, c) != b.x(i, c) || a.v(i, c) != b.v(i, c) || a.omega(i, c) != b.omega(i, c) ||
                     a.f(i, c) != b.f(i, c) || a.torque(i, c) != b.torque(i, c);
    CHECK(differing == 0);
    CHECK(pair_history_by_ids(sim->neighbor_list(), sim->particles().id) ==
          pair_history_by_ids(without.neighbor_list(), without.particles().id));
  }
}

TEST_CASE("every pair that touches is in the contact list, step after step", "[neighbor][history]") {
  // A small margin, so that the list is refreshed often and its pairs are few: a pair left out that
  // closed before a refresh would show here.
  Simulation sim = test::frictional_pile(1, PairKernel::colored, 0.5, 1.0, 0.0002);
  sim.setup();
  sim.run(40000);  // landing on the floor
  long checked = 0, kept_fewer = 0;
  for (int k = 0; k < 3000; ++k) {
    sim.step();
    if (k % 7 != 0) continue;
    const ContactList& c = sim.contact_list();
    REQUIRE(c.current);  // the last forces were swept over it
    const auto listed = listed_pairs(c);
    for (const auto& pair : touching_pairs(sim)) {
      INFO("step " << sim.step_count() << ": owned pair " << pair.second << " of particle " << pair.first);
      REQUIRE(listed.count(pair) == 1);
      ++checked;
    }
    kept_fewer += c.pairs < static_cast<int>(sim.neighbor_list().owned_pairs.extent(0));
  }
  INFO(checked << " touching pairs checked");
  CHECK(checked > 1000);
  CHECK(kept_fewer > 100);  // the list did leave pairs out
}

TEST_CASE("a refresh deletes the history of the pairs it leaves out, and keeps the others'", "[neighbor][history]") {
  Simulation sim = test::frictional_pile(1, PairKernel::colored, 0.5, 1.0, 0.0);
  sim.setup();
  sim.run(45000);  // landed: contacts with history
  const NeighborList& l = sim.neighbor_list();
  const auto touching = touching_pairs(sim);
  REQUIRE(touching.size() > 20);
  // Every owned pair gets a history, as if each had once touched.
  auto history = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), l.history);
  for (size_t e = 0; e < history.extent(0); ++e)
    for (int c = 0; c < 3; ++c) history(e, c) = 1e-6 * (1 + c);
  Kokkos::deep_copy(l.history, history);
  ContactList contacts;
  refresh_contact_list(contacts, sim.particles(), sim.settings().box, l, 0.001);
  const auto listed = listed_pairs(contacts);
  for (const auto& pair : touching) REQUIRE(listed.count(pair) == 1);
  REQUIRE(listed.size() < l.owned_pairs.extent(0));
  auto after = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), l.history);
  auto offset = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), l.owned_offset);
  const int n = sim.particles().n;
  long kept = 0, deleted = 0;
  for (int i = 0; i < n; ++i)
    for (int e = offset(i); e < offset(i + 1); ++e) {
      const bool in_list = listed.count({i, e}) == 1;
      for (int c = 0; c < 3; ++c) REQUIRE(after(e, c) == (in_list ? 1e-6 * (1 + c) : 0.0));
      (in_list ? kept : deleted) += 1;
    }
  CHECK(kept == static_cast<long>(listed.size()));
  CHECK(deleted > 0);
}
