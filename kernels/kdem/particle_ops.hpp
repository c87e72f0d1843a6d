#pragma once
// Gathers that reorder or compact every per-particle array: new row k = old row order(k).
// Used for spatial sorting (order = particles by cell) and deletion (order = the kept particles).
#include "kdem/particles.hpp"

namespace kdem {

template <class T>
T gather_rows(const T& old, const IntView& order) {
  const int n = static_cast<int>(order.extent(0));
  T out;
  if constexpr (T::rank == 1) {
    out = T(Kokkos::view_alloc(Kokkos::WithoutInitializing, old.label()), n);
    Kokkos::parallel_for(
        "kdem::gather1", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int k) { out(k) = old(order(k)); });
  } else if constexpr (T::rank == 2) {
    const int m = static_cast<int>(old.extent(1));
    if constexpr (T::rank_dynamic == 1)
      out = T(Kokkos::view_alloc(Kokkos::WithoutInitializing, old.label()), n);
    else
      out = T(Kokkos::view_alloc(Kokkos::WithoutInitializing, old.label()), n, m);
    Kokkos::parallel_for(
        "kdem::gather2", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int k) {
          for (int a = 0; a < m; ++a) out(k, a) = old(order(k), a);
        });
  } else {
    static_assert(T::rank == 3, "gather_rows handles rank 1-3 Views");
    const int m = static_cast<int>(old.extent(1));
    const int c = static_cast<int>(old.extent(2));
    out = T(Kokkos::view_alloc(Kokkos::WithoutInitializing, old.label()), n, m);
    Kokkos::parallel_for(
        "kdem::gather3", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int k) {
          for (int a = 0; a < m; ++a)
            for (int b = 0; b < c; ++b) out(k, a, b) = old(order(k), a, b);
        });
  }
  return out;
}

inline void gather_particles(Particles& p, const IntView& order) {
  p.id = gather_rows(p.id, order);
  p.x = gather_rows(p.x, order);
  p.v = gather_rows(p.v, order);
  p.omega = gather_rows(p.omega, order);
  p.f = gather_rows(p.f, order);
  p.torque = gather_rows(p.torque, order);
  p.radius = gather_rows(p.radius, order);
  p.mass = gather_rows(p.mass, order);
  p.n = static_cast<int>(order.extent(0));
}

// Indices of the particles with keep(i) != 0, in ascending order.
inline IntView kept_indices(const IntView& keep) {
  const int n = static_cast<int>(keep.extent(0));
  int kept = 0;
  Kokkos::parallel_reduce(
      "kdem::count_kept", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(int i, int& s) { s += keep(i) ? 1 : 0; }, kept);
  IntView order("kept_order", kept);
  Kokkos::parallel_scan(
      "kdem::kept_scan", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i, int& running, bool final) {
        if (keep(i)) {
          if (final) order(running) = i;
          running += 1;
        }
      });
  return order;
}

}  // namespace kdem
