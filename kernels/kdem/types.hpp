#pragma once
// Execution and memory spaces, and the View types every kernel shares.
#include <Kokkos_Core.hpp>

namespace kdem {

using ExecSpace = Kokkos::DefaultExecutionSpace;
using MemSpace = ExecSpace::memory_space;

// Struct-of-arrays in the backend's default layout (coalesced on a GPU, rows on a CPU).
using Vec3View = Kokkos::View<double* [3], MemSpace>;
using ScalarView = Kokkos::View<double*, MemSpace>;
using IntView = Kokkos::View<int*, MemSpace>;
using Int2View = Kokkos::View<int**, MemSpace>;

// Contact history: (particle, neighbour slot or wall, component).
using HistoryView = Kokkos::View<double** [3], MemSpace>;

}  // namespace kdem
