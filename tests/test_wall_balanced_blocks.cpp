// The blocks of the wall-and-kick passes (kernels/kdem/wall_balanced_blocks.hpp): every chunk in
// exactly one block, in order, and blocks of equal estimated cost to within one chunk, whether the
// wall candidates are crowded at the start (a floor, a hopper's bottom) or there are no walls.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "kdem/wall_balanced_blocks.hpp"

using namespace kdem;

namespace {

WallCandidates candidates_of(const std::vector<int>& indices) {
  WallCandidates c;
  c.count = static_cast<int>(indices.size());
  c.particles = IntView("test_candidates", indices.size());
  auto h = Kokkos::create_mirror_view(c.particles);
  for (size_t k = 0; k < indices.size(); ++k) h(k) = indices[k];
  Kokkos::deep_copy(c.particles, h);
  return c;
}

// Checks the blocks cover [0, chunks) in order, and each block's cost is the mean to within the
// cost of the most expensive chunk.
void check_blocks(int n, int chunk_size, bool with_walls, const std::vector<int>& cand) {
  const int chunks = (n + chunk_size - 1) / chunk_size;
  const ChunkBlocks blocks = wall_balanced_blocks(n, chunk_size, with_walls, candidates_of(cand));
  if (blocks.one_chunk_each) {  // a GPU backend: one chunk per iteration, as a plain range
    CHECK(blocks.count == chunks);
    for (int b = 0; b < blocks.count; ++b) CHECK((blocks.begin(b) == b && blocks.end(b) == b + 1));
    return;
  }
  REQUIRE(blocks.count == ExecSpace().concurrency() * kWallBlocksPerThread);
  REQUIRE(blocks.begin(0) == 0);
  REQUIRE(blocks.end(blocks.count - 1) == chunks);
  std::vector<double> cost(blocks.count, 0.0);
  for (int b = 0; b < blocks.count; ++b) {
    REQUIRE(blocks.begin(b) <= blocks.end(b));
    if (b > 0) REQUIRE(blocks.begin(b) == blocks.end(b - 1));
    for (int c = blocks.begin(b); c < blocks.end(b); ++c)
      for (int i = c * chunk_size; i < std::min(n, (c + 1) * chunk_size); ++i) {
        const bool candidate = with_walls && std::find(cand.begin(), cand.end(), i) != cand.end();
        cost[b] += 1.0 + (candidate ? kWallCandidateExtraCost : 0.0);
      }
  }
  double total = 0.0;
  for (double c : cost) total += c;
  const double mean = total / blocks.count, chunk_max = chunk_size * (1.0 + kWallCandidateExtraCost);
  for (double c : cost) CHECK(std::abs(c - mean) <= chunk_max);
}

}  // namespace

TEST_CASE("wall passes: blocks of equal cost with the candidates crowded at the start", "[walls]") {
  std::vector<int> floor;
  for (int i = 0; i < 700; ++i) floor.push_back(i);  // the bottom layer of a bed, first in cell order
  check_blocks(3000, 32, true, floor);
  std::vector<int> sparse;
  for (int i = 5; i < 2990; i += 37) sparse.push_back(i);
  check_blocks(2990, 32, true, sparse);  // a short last chunk
}

TEST_CASE("wall passes: without walls the blocks hold equal particle counts", "[walls]") {
  std::vector<int> stale = {0, 1, 2, 3};  // candidates left from an earlier build are not read
  check_blocks(5000, 32, false, stale);
  check_blocks(20, 32, false, {});  // fewer chunks than threads: empty blocks are fine
}
