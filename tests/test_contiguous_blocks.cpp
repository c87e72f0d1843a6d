// The static schedule of contiguous blocks (kernels/kdem/contiguous_blocks.hpp) and its use by the
// pair sweep (slab_blocks_of_color, kernels/kdem/colored_sweep.hpp): every item in exactly one
// block, in order, and each block's cost within the largest item's cost of the mean, for costs as
// uneven as a hopper's slabs (empty below the exit and above the free surface).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numeric>
#include <vector>

#include "helpers.hpp"
#include "kdem/colored_sweep.hpp"
#include "kdem/random.hpp"

using namespace kdem;

namespace {

// Checks the blocks for items of the given costs; returns the blocks' costs.
std::vector<double> check_blocks(const std::vector<double>& cost) {
  const int n = static_cast<int>(cost.size());
  std::vector<double> before(n + 1, 0.0);
  std::partial_sum(cost.begin(), cost.end(), before.begin() + 1);
  const ContiguousBlocks blocks = cut_into_blocks(n, [&](int k) { return before[k]; });
  if (blocks.one_item_each) {  // a GPU backend: one item per iteration, as a plain range
    CHECK(blocks.count == n);
    for (int b = 0; b < blocks.count; ++b) CHECK((blocks.begin(b) == b && blocks.end(b) == b + 1));
    return {};
  }
  REQUIRE(blocks.count == ExecSpace().concurrency());
  REQUIRE(blocks.begin(0) == 0);
  REQUIRE(blocks.end(blocks.count - 1) == n);
  std::vector<double> block_cost(blocks.count, 0.0);
  for (int b = 0; b < blocks.count; ++b) {
    REQUIRE(blocks.begin(b) <= blocks.end(b));
    if (b > 0) REQUIRE(blocks.begin(b) == blocks.end(b - 1));
    for (int k = blocks.begin(b); k < blocks.end(b); ++k) block_cost[b] += cost[k];
  }
  const double mean = before[n] / blocks.count;
  const double largest = n > 0 ? *std::max_element(cost.begin(), cost.end()) : 0.0;
  for (double c : block_cost) CHECK(std::abs(c - mean) <= largest + 1e-9 * before[n]);
  return block_cost;
}

}  // namespace

TEST_CASE("contiguous blocks: uneven, equal, zero and too few items", "[blocks]") {
  std::vector<double> hopper;  // a wedge's slabs: empty below the exit, widening, empty above the fill
  for (int s = 0; s < 18; ++s) hopper.push_back(s < 5 ? 0.0 : (s < 15 ? 20.0 + 8.0 * (s - 5) : 0.0));
  check_blocks(hopper);
  check_blocks(std::vector<double>(18, 100.0));
  check_blocks(std::vector<double>(7, 0.0));  // nothing to balance: any cut is fine, but all items covered
  check_blocks({5.0});                        // fewer items than threads: empty blocks are fine
  check_blocks({});
  Rng rng(7);
  std::vector<double> random(200);
  for (double& c : random) c = rng.uniform(0.0, 50.0);
  check_blocks(random);
}

TEST_CASE("contiguous blocks: with equal items, two threads split them in halves", "[blocks]") {
  if (block_schedule_threads() != 2) return;  // the ctest registration with 2 threads
  std::vector<double> before(19);
  for (int k = 0; k <= 18; ++k) before[k] = 10.0 * k;
  const ContiguousBlocks blocks = cut_into_blocks(18, [&](int k) { return before[k]; });
  CHECK(blocks.first[1] == 9);
}

TEST_CASE("pair sweep: each color's slab runs hold about equal particle counts", "[blocks]") {
  // A wedge of particles along y (the slab axis: most cells), denser at the top, none at the bottom.
  Rng rng(11);
  std::vector<test::Sphere> s;
  for (int i = 0; i < 3000; ++i) {
    const double y = 6.0 * std::sqrt(rng.uniform(0.0, 1.0)) - 1.0;  // density growing with y
    if (y < 0.0) continue;
    s.push_back({{rng.uniform(-0.4, 0.4), y, rng.uniform(0.0, 0.5)}, {0, 0, 0}, {0, 0, 0}, 0.05});
  }
  Particles p = test::make_particles(s);
  Box box{};
  box.lo[0] = -0.5, box.hi[0] = 0.5;
  box.lo[1] = -1.0, box.hi[1] = 6.0;
  box.lo[2] = 0.0, box.hi[2] = 0.5;
  box.periodic[2] = true;
  CellList cells;
  cells.build(p, box, make_cell_grid(box, 0.12, 4L * p.n + 64));
  REQUIRE(cells.grid.slab_axis() == 1);
  const SlabColoring coloring = color_slabs(cells.grid.slabs(), false);
  auto start = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cells.cell_start);
  auto slabs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), coloring.slabs);
  const int per_slab = cells.grid.cells_per_slab();
  std::vector<long> scratch;
  std::vector<int> seen(cells.grid.slabs(), 0);
  for (int color = 0; color < coloring.colors(); ++color) {
    const int q0 = coloring.offsets[color], m = coloring.offsets[color + 1] - q0;
    std::vector<double> count(m);
    for (int k = 0; k < m; ++k) {
      const int slab = slabs(q0 + k);
      count[k] = static_cast<double>(start((slab + 1) * per_slab) - start(slab * per_slab));
    }
    check_blocks(count);  // the same cut as the sweep's, from the slabs' particle counts
    const ContiguousBlocks blocks = slab_blocks_of_color(cells, coloring, color, scratch);
    const ContiguousBlocks expected = [&] {
      std::vector<double> before(m + 1, 0.0);
      std::partial_sum(count.begin(), count.end(), before.begin() + 1);
      return cut_into_blocks(m, [&](int k) { return before[k]; });
    }();
    REQUIRE(blocks.count == expected.count);
    for (int b = 0; b < blocks.count; ++b) {
      CHECK(blocks.begin(b) == expected.begin(b));
      CHECK(blocks.end(b) == expected.end(b));
      for (int k = blocks.begin(b); k < blocks.end(b); ++k) ++seen[slabs(q0 + k)];
    }
  }
  for (int slab = 0; slab < cells.grid.slabs(); ++slab) CHECK(seen[slab] == 1);  // every slab swept once
}
