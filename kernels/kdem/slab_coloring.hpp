#pragma once
// The slabs of the colored pair sweep (pair_forces_colored.hpp) grouped into colors: slabs of one
// color are at least three apart, so that their threads never write the same particle.
#include <memory>
#include <vector>

#include "kdem/sweep_schedule.hpp"
#include "kdem/types.hpp"

namespace kdem {

// Slabs grouped by color; color c holds slabs[offsets[c] .. offsets[c+1]).
// On a host backend the sweep's schedule (sweep_schedule.hpp) is kept with the coloring, from one
// sweep to the next; copies of a coloring share it, so that one sweeps at a time.
struct SlabColoring {
  std::vector<int> offsets;
  IntView slabs;
  bool periodic = false;  // the slab axis: slab 0 lies beside the last
  std::shared_ptr<SweepSchedule> schedule = std::make_shared<SweepSchedule>();
  int colors() const { return static_cast<int>(offsets.size()) - 1; }
};

// The color of each slab. Slabs of one color are at least three apart (around the ring, on a
// periodic axis), so that the writes of one slab's thread (to its own slab and the two beside it)
// never meet another's. An open axis, or a ring of a multiple of three: s % 3. On any other ring, s % 3
// leaves one or two slabs over, and a color each for them is a parallel region that one thread runs
// while the others wait (2 of the 3,000-particle bed's 5 regions per sweep). Blocks "0 1 2 3" and
// "0 1 2" around the ring (4a + 3b = nslabs) need no leftover; of the choices of a, and of the
// leftovers, the one taken has the fewest rounds of slabs over kColoringThreads threads (slabs taken
// as equal), counting half a round per color for its region's start and end.
//
// The coloring fixes the order in which a particle's contact forces from the slabs beside its own
// are added, and so the bits of every result. It is therefore chosen for a fixed thread count, not
// for the threads of the run: chosen for the run's threads, a ring of 20 slabs got other colors on
// one thread than on two, and a pour's particle snapshots differed between 1 and 2 threads in the
// last digits (tests/cli/determinism_periodic.toml). With any other thread count the schedule is
// as correct, only less even. Two: the CPUs of this project's development and CI machines.
constexpr int kColoringThreads = 2;
namespace slab_coloring_detail {

inline double schedule_cost(const std::vector<int>& color_sizes, int threads) {
  double rounds = 0.0;
  for (int m : color_sizes) rounds += (m + threads - 1) / threads + 0.5;
  return rounds;
}

}  // namespace slab_coloring_detail

inline std::vector<int> slab_colors(int nslabs, bool periodic) {
  const int threads = kColoringThreads;
  std::vector<int> color(nslabs);
  const int r = nslabs % 3;
  if (!periodic || r == 0 || nslabs < 3) {
    for (int s = 0; s < nslabs; ++s) color[s] = s % 3;  // a ring of 1 or 2: a color each, too
    return color;
  }
  // The leftovers: s % 3 for the first nslabs - r slabs, then a color for each of the last r.
  const int regular = (nslabs - r) / 3;
  int best_fours = -1;
  double best = slab_coloring_detail::schedule_cost(r == 1 ? std::vector<int>{regular, regular, regular, 1}
                                                            : std::vector<int>{regular, regular, regular, 1, 1},
                                                    threads);
  for (int fours = r; 4 * fours <= nslabs; fours += 3) {  // 4a = nslabs (mod 3): a = r (mod 3)
    const int per_color = fours + (nslabs - 4 * fours) / 3;
    const double cost = slab_coloring_detail::schedule_cost({per_color, per_color, per_color, fours}, threads);
    if (cost <= best) best = cost, best_fours = fours;  // ties: more blocks of four, more even colors
  }
  if (best_fours < 0) {
    for (int s = 0; s < nslabs; ++s) color[s] = s < nslabs - r ? s % 3 : 3 + (s - (nslabs - r));
    return color;
  }
  const int blocks = best_fours + (nslabs - 4 * best_fours) / 3;
  int s = 0;
  for (int k = 0; k < blocks; ++k) {
    // Block k has four slabs where the running share of fours steps up (fours spread evenly).
    const bool four = static_cast<long>(k + 1) * best_fours / blocks > static_cast<long>(k) * best_fours / blocks;
    for (int q = 0; q < (four ? 4 : 3); ++q) color[s++] = q;
  }
  return color;
}

inline SlabColoring color_slabs(int nslabs, bool periodic) {
  const std::vector<int> color = slab_colors(nslabs, periodic);
  std::vector<std::vector<int>> groups;
  for (int s = 0; s < nslabs; ++s) {
    if (color[s] >= static_cast<int>(groups.size())) groups.resize(color[s] + 1);
    groups[color[s]].push_back(s);
  }
  SlabColoring c;
  c.periodic = periodic;
  std::vector<int> host_slabs;
  c.offsets.push_back(0);
  for (const auto& g : groups) {
    if (g.empty()) continue;
    host_slabs.insert(host_slabs.end(), g.begin(), g.end());
    c.offsets.push_back(static_cast<int>(host_slabs.size()));
  }
  c.slabs = IntView("slab_colors", host_slabs.size());
  auto h = Kokkos::create_mirror_view(c.slabs);
  for (size_t k = 0; k < host_slabs.size(); ++k) h(k) = host_slabs[k];
  Kokkos::deep_copy(c.slabs, h);
  return c;
}

}  // namespace kdem
