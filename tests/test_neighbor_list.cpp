// The Verlet list against an O(N^2) brute-force list, with periodic images, polydispersity and a
// deliberately tiny initial capacity so the grow-and-refill path runs.
#include <algorithm>
#include <catch2/catch.hpp>
#include <set>

#include "helpers.hpp"
#include "kdem/neighbor_list.hpp"
#include "kdem/random.hpp"

using namespace kdem;

namespace {

struct Case {
  int n;
  double box;
  std::array<bool, 3> periodic;
  double skin;
};

void check_case(const Case& c, uint64_t seed) {
  Rng rng(seed);
  std::vector<test::Sphere> s;
  for (int i = 0; i < c.n; ++i) {
    // Some particles slightly outside the box on non-periodic axes, to exercise clamping,
    // and positions beyond the periodic box, which are never wrapped in storage.
    Vec3 x = {rng.uniform(-0.55, 0.55) * c.box, rng.uniform(-0.5, 0.5) * c.box, rng.uniform(-0.5, 0.5) * c.box};
    if (c.periodic[0]) x.x += c.box * std::floor(rng.uniform(-2, 2));
    s.push_back({x, {0, 0, 0}, {0, 0, 0}, rng.uniform(0.045, 0.055)});
  }
  Particles p = test::make_particles(s);
  Box box{};
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = -0.5 * c.box;
    box.hi[a] = 0.5 * c.box;
    box.periodic[a] = c.periodic[a];
  }
  const double cutoff = 2 * 0.055 + c.skin;
  CellList cells;
  cells.build(p, box, make_cell_grid(box, cutoff, 4L * c.n + 64));
  NeighborList list;
  list.skin = c.skin;
  list.capacity = 1;  // forces growth
  build_neighbor_list(list, p, box, cells, true);
  CHECK(list.grow_events >= 1);

  auto nb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.neighbors);
  auto cnt = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.count);
  auto pid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.partner_ids);
  auto img = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.images);
  long pairs = 0;
  for (int i = 0; i < c.n; ++i) {
    std::vector<int> brute;
    for (int j = 0; j < c.n; ++j) {
      if (j == i) continue;
      const Vec3 d = box.minimum_image(s[i].x - s[j].x);
      const double cut = s[i].radius + s[j].radius + c.skin;
      if (dot(d, d) < cut * cut) brute.push_back(j);
    }
    // Element by element: on a GPU the mirror keeps the device's column-major layout.
    std::vector<int> got;
    for (int k = 0; k < cnt(i); ++k) got.push_back(nb(i, k));
    // Rows are sorted by partner id (ids equal indices here) and carry the ids alongside.
    REQUIRE(std::is_sorted(got.begin(), got.end()));
    for (int k = 0; k < cnt(i); ++k) {
      REQUIRE(pid(i, k) == got[k]);
      // The stored pair image reproduces the minimum image bit for bit.
      const Vec3 raw = s[i].x - s[got[k]].x;
      const Vec3 a = box.apply_image(raw, img(i, k)), b = box.minimum_image(raw);
      REQUIRE((a.x == b.x && a.y == b.y && a.z == b.z));
    }
    REQUIRE(got == brute);
    pairs += brute.size();
  }
  CHECK(pairs > 0);
}

}  // namespace

TEST_CASE("neighbour list equals brute force: open box", "[neighbor]") {
  check_case({600, 1.2, {false, false, false}, 0.02}, 1);
}

TEST_CASE("neighbour list equals brute force: periodic on every axis", "[neighbor]") {
  check_case({800, 1.0, {true, true, true}, 0.015}, 2);
}

TEST_CASE("neighbour list equals brute force: thin periodic layer (fewer than 3 cells)", "[neighbor]") {
  // 0.3 cm periodic along all axes with a 0.13 cm cutoff: 2 cells per axis, so a naive 27-cell
  // stencil would visit the same cell twice.
  check_case({120, 0.3, {true, true, true}, 0.02}, 3);
}

TEST_CASE("neighbour list equals brute force: mixed periodicity", "[neighbor]") {
  check_case({700, 1.1, {true, false, true}, 0.03}, 4);
}
