#pragma once
// The chunks of a pass that adds wall forces and kicks (integrate_walls.hpp, integrate_joined.hpp),
// cut into kWallBlocksPerThread blocks per CPU thread of equal estimated cost, which the pass hands
// out dynamically. A static schedule gives each thread an equal count of particles, but a wall
// candidate costs several times a particle in the open, and the cell order puts them together: the
// floor of a bed, or the narrow bottom of a hopper with its gate, lies in the first thread's share.
// There the first of two threads did 1.6 (hopper) to 1.75 (bed) times the second's work in this pass
// while the second waited (docs/performance.md, "Four slab colors on a periodic ring, and wall
// passes cut by cost"). Cut by cost into one block per thread, the hopper's first thread still did
// 1.4 times the second's (the estimate below is the bed's, and this VM's two cores at times differ
// in speed by 25 %): several blocks per thread, handed out dynamically, let the thread done first
// take the other's last blocks (docs/performance.md, "A gather in two passes").
//
// Only which thread does which chunk changes: every chunk is still done whole, in order, by one
// thread, and the particles of these passes are independent, so the bits are the same. On a GPU each
// block is one chunk of one particle, as before.
#include <algorithm>
#include <type_traits>

#include "kdem/types.hpp"
#include "kdem/walls.hpp"

namespace kdem {

// What a wall candidate costs in these passes beyond a particle without a wall near, in such
// particles. From the profile of the joined pass on the 3,000-particle bed (perf samples per thread,
// equal particle counts, then blocks cut with an extra cost of 3): 2.4.
constexpr double kWallCandidateExtraCost = 2.4;

// Blocks per CPU thread. Kokkos's dynamic schedule starts each thread on its own run of blocks, in
// order, and lets one that is done take blocks from the end of another's run.
constexpr int kWallBlocksPerThread = 8;

struct ChunkBlocks {
  static constexpr int kMaxBlocks = 256;
  int count = 0;                // blocks: iterations of the policy
  bool one_chunk_each = true;   // on a GPU, or with more threads than kMaxBlocks
  int first[kMaxBlocks + 1] = {};  // block b holds chunks [first[b], first[b + 1])

  KOKKOS_INLINE_FUNCTION int begin(int b) const { return one_chunk_each ? b : first[b]; }
  KOKKOS_INLINE_FUNCTION int end(int b) const { return one_chunk_each ? b + 1 : first[b + 1]; }
};

// n particles in chunks of chunk_size (the last may be short); with_walls false (the candidates are
// not read) cuts blocks of equal particle counts.
inline ChunkBlocks wall_balanced_blocks(int n, int chunk_size, bool with_walls, const WallCandidates& candidates) {
  const int chunks = (n + chunk_size - 1) / chunk_size;
  ChunkBlocks blocks;
  const bool host = std::is_same<ExecSpace::memory_space, Kokkos::HostSpace>::value;
  const int threads = host ? static_cast<int>(ExecSpace().concurrency()) : 1;
  const int count = threads * kWallBlocksPerThread;
  if (!host || threads < 1 || count > ChunkBlocks::kMaxBlocks) {
    blocks.count = chunks;
    return blocks;
  }
  const int* cand = candidates.particles.data();  // ascending particle indices, host memory
  const int ncand = with_walls ? candidates.count : 0;
  // Cost of the chunks before chunk c: its particles, plus the extra of its candidates.
  auto cost_before = [&](int c) {
    const int i = std::min(n, c * chunk_size);
    const long below = std::lower_bound(cand, cand + ncand, i) - cand;
    return static_cast<double>(i) + kWallCandidateExtraCost * static_cast<double>(below);
  };
  const double total = cost_before(chunks);
  blocks.one_chunk_each = false;
  blocks.count = count;
  blocks.first[0] = 0;
  for (int b = 1; b < count; ++b) {
    const double target = total * b / count;
    int lo = blocks.first[b - 1], hi = chunks;  // the first c with cost_before(c) >= target
    while (lo < hi) {
      const int mid = lo + (hi - lo) / 2;
      if (cost_before(mid) < target)
        lo = mid + 1;
      else
        hi = mid;
    }
    blocks.first[b] = lo;
  }
  blocks.first[count] = chunks;
  return blocks;
}

}  // namespace kdem
