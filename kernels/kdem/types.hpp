#pragma once
// Execution and memory spaces, and the View types every kernel shares.
#include <Kokkos_Core.hpp>

// SIMD lanes (kdem/lanes.hpp) for the CPU pair sweep: x86-64 with GCC or Clang vector extensions, in
// builds whose default backend runs on the host (a CUDA, HIP or SYCL build runs kernels on the device).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(KOKKOS_ENABLE_CUDA) && \
    !defined(KOKKOS_ENABLE_HIP) && !defined(KOKKOS_ENABLE_SYCL)
#define KDEM_CPU_LANES 1
#else
#define KDEM_CPU_LANES 0
#endif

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
