#pragma once
// The slabs of the colored pair sweep (pair_forces_colored.hpp) grouped into colors: slabs of one
// color are at least three apart, so that their threads never write the same particle.
#include <vector>

#include "kdem/types.hpp"

namespace kdem {

// Slabs grouped by color; color c holds slabs[offsets[c] .. offsets[c+1]).
struct SlabColoring {
  std::vector<int> offsets;
  IntView slabs;
  int colors() const { return static_cast<int>(offsets.size()) - 1; }
};

// Colors s % 3; on a periodic slab axis whose slab count is not a multiple of three, the last one
// or two slabs (which wrap next to the first ones) get a color of their own.
inline SlabColoring color_slabs(int nslabs, bool periodic) {
  const int regular = periodic ? nslabs - nslabs % 3 : nslabs;
  std::vector<std::vector<int>> groups(3);
  for (int s = 0; s < regular; ++s) groups[s % 3].push_back(s);
  for (int s = regular; s < nslabs; ++s) groups.push_back({s});
  SlabColoring c;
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
