#pragma once
// The chunks of a pass that adds wall forces and kicks (integrate_walls.hpp, integrate_joined.hpp),
// cut into one block per CPU thread of equal estimated cost. A static schedule gives each thread an
// equal count of particles, but a wall candidate costs several times a particle in the open, and
// the cell order puts them together: the floor of a bed, or the narrow bottom of a hopper with its
// gate, lies in the first thread's share. There the first of two threads did 1.6 (hopper) to 1.75
// (bed) times the second's work in this pass while the second waited (docs/performance.md, "Four
// slab colors on a periodic ring, and wall passes cut by cost").
//
// Only which thread does which chunk changes: every chunk is still done whole, in order, by one
// thread, and the particles of these passes are independent, so the bits are the same. On a GPU each
// block is one chunk of one particle, as before.
#include <algorithm>

#include "kdem/contiguous_blocks.hpp"
#include "kdem/types.hpp"
#include "kdem/walls.hpp"

namespace kdem {

// What a wall candidate costs in these passes beyond a particle without a wall near, in such
// particles. From the profile of the joined pass on the 3,000-particle bed (perf samples per thread,
// equal particle counts, then blocks cut with an extra cost of 3): 2.4.
constexpr double kWallCandidateExtraCost = 2.4;

// n particles in chunks of chunk_size (the last may be short), cut into blocks of chunks
// (contiguous_blocks.hpp); with_walls false (the candidates are not read) cuts blocks of equal
// particle counts.
inline ContiguousBlocks wall_balanced_blocks(int n, int chunk_size, bool with_walls, const WallCandidates& candidates) {
  const int chunks = (n + chunk_size - 1) / chunk_size;
  const int* cand = candidates.particles.data();  // ascending particle indices, host memory where read
  const int ncand = with_walls ? candidates.count : 0;
  // Cost of the chunks before chunk c: its particles, plus the extra of its candidates.
  return cut_into_blocks(chunks, [&](int c) {
    const int i = std::min(n, c * chunk_size);
    const long below = std::lower_bound(cand, cand + ncand, i) - cand;
    return static_cast<double>(i) + kWallCandidateExtraCost * static_cast<double>(below);
  });
}

}  // namespace kdem
