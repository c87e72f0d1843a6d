// The colors of the colored sweep's slabs (kernels/kdem/slab_coloring.hpp): slabs of one color at
// least three apart, around the ring on a periodic axis, so their threads never write the same
// particle; and no color of a lone leftover slab where four colors fit the ring.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <vector>

#include "kdem/slab_coloring.hpp"

using namespace kdem;

TEST_CASE("slab colors: same-colored slabs at least three apart, every slab once", "[neighbor]") {
  for (int periodic = 0; periodic < 2; ++periodic)
    for (int n = 1; n <= 80; ++n) {
      INFO("slabs " << n << (periodic ? ", periodic" : ", open"));
      const SlabColoring c = color_slabs(n, periodic != 0);
      auto slabs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.slabs);
      REQUIRE(static_cast<int>(slabs.extent(0)) == n);
      std::vector<int> seen;
      for (int color = 0; color < c.colors(); ++color) {
        REQUIRE(c.offsets[color] < c.offsets[color + 1]);  // no empty color
        for (int p = c.offsets[color]; p < c.offsets[color + 1]; ++p) {
          seen.push_back(slabs(p));
          for (int q = c.offsets[color]; q < p; ++q) {
            const int d = std::abs(slabs(p) - slabs(q));
            REQUIRE((periodic ? std::min(d, n - d) : d) >= 3);
          }
        }
      }
      std::sort(seen.begin(), seen.end());
      for (int s = 0; s < n; ++s) REQUIRE(seen[s] == s);
      if (!periodic || n % 3 == 0) CHECK(c.colors() == std::min(n, 3));
    }
}

TEST_CASE("slab colors: a ring with a remainder gets no lone slab that one of two threads runs alone",
          "[neighbor]") {
  // The 3k benchmark bed has 20 slabs along its periodic z, the 63k bed 70. Rounds: slabs that one
  // of two threads runs one after another, with slabs of equal work.
  for (int n : {20, 70, 71, 100}) {
    INFO("slabs " << n);
    const SlabColoring c = color_slabs(n, true);
    REQUIRE(c.colors() == 4);
    int rounds = 0;
    for (int color = 0; color < 4; ++color) {
      const int size = c.offsets[color + 1] - c.offsets[color];
      CHECK(size >= 2);
      rounds += (size + 1) / 2;
    }
    // Fewer rounds than s % 3 with a color of its own for each leftover slab, and at most one more
    // than the count of slabs allows.
    const int regular = (n - n % 3) / 3;
    CHECK(rounds < 3 * ((regular + 1) / 2) + n % 3);
    CHECK(rounds <= (n + 1) / 2 + 1);
  }
}
