#pragma once
// Linked cells as a counting sort: count per cell, exclusive scan, fill by atomic slot, then sort
// each cell by particle index so that the result does not depend on thread scheduling.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "kdem/box.hpp"
#include "kdem/group_sort.hpp"
#include "kdem/particles.hpp"

namespace kdem {

struct CellGrid {
  int n[3] = {1, 1, 1};
  double size[3] = {1.0, 1.0, 1.0};
  double lo[3] = {0.0, 0.0, 0.0};
  // Cells are numbered with the axis of most cells slowest, so that a "slab" (one layer of cells
  // across that axis) is a contiguous range of cells: slabs are the unit of the colored pair sweep.
  int order[3] = {0, 1, 2};  // fastest, middle, slowest axis

  KOKKOS_INLINE_FUNCTION int total() const { return n[0] * n[1] * n[2]; }
  KOKKOS_INLINE_FUNCTION int index(int ix, int iy, int iz) const {
    const int c[3] = {ix, iy, iz};
    return (c[order[2]] * n[order[1]] + c[order[1]]) * n[order[0]] + c[order[0]];
  }
  KOKKOS_INLINE_FUNCTION int slab_axis() const { return order[2]; }
  KOKKOS_INLINE_FUNCTION int slabs() const { return n[order[2]]; }
  KOKKOS_INLINE_FUNCTION int cells_per_slab() const { return n[order[0]] * n[order[1]]; }

  // Cell coordinate along axis a. Positions outside a non-periodic box are clamped into the edge
  // cells: clamping is 1-Lipschitz, so neighbours still lie in adjacent cells.
  KOKKOS_INLINE_FUNCTION int coord(const Box& box, double x, int a) const {
    const double c = (box.wrap(x, a) - lo[a]) / size[a];
    int k = c < 0.0 ? 0 : (c >= n[a] ? n[a] - 1 : static_cast<int>(c));
    return k;
  }
};

// Cells no smaller than min_size, each periodic length divided evenly; the total count is capped near
// max_cells so a sparse or very large box cannot exhaust memory.
inline CellGrid make_cell_grid(const Box& box, double min_size, long max_cells) {
  if (!(min_size > 0.0)) throw std::invalid_argument("cell size must be positive");
  CellGrid g;
  double size = min_size;
  for (int attempt = 0; attempt < 64; ++attempt) {
    long total = 1;
    for (int a = 0; a < 3; ++a) {
      const double L = box.length(a);
      g.n[a] = std::max(1, static_cast<int>(std::floor(L / size)));
      g.n[a] = std::min(g.n[a], 1 << 20);
      g.size[a] = L / g.n[a];
      g.lo[a] = box.lo[a];
      total *= g.n[a];
    }
    if (total <= max_cells) {
      // Slowest axis: the one with most cells (ties: the highest axis, keeping z-slowest order).
      int slow = 2;
      for (int a = 1; a >= 0; --a)
        if (g.n[a] > g.n[slow]) slow = a;
      int k = 0;
      for (int a = 0; a < 3; ++a)
        if (a != slow) g.order[k++] = a;
      g.order[2] = slow;
      return g;
    }
    size *= std::cbrt(static_cast<double>(total) / max_cells) * 1.01;
  }
  throw std::runtime_error("cannot fit a cell grid into " + std::to_string(max_cells) + " cells");
}

struct CellList {
  CellGrid grid;
  IntView cell_of;     // cell of each particle
  IntView cell_start;  // first slot of each cell in `sorted`; size cells + 1
  IntView sorted;      // particle indices grouped by cell, ascending within a cell
  IntView cursor;      // scratch

  void build(const Particles& p, const Box& box, const CellGrid& g) {
    grid = g;
    const int ncell = g.total();
    if (static_cast<int>(cell_of.extent(0)) != p.n) {
      cell_of = IntView("cell_of", p.n);
      sorted = IntView("cell_sorted", p.n);
    }
    if (static_cast<int>(cell_start.extent(0)) != ncell + 1) {
      cell_start = IntView("cell_start", ncell + 1);
      cursor = IntView("cell_cursor", ncell);
    }
    Kokkos::deep_copy(cursor, 0);
    auto cell_of_ = cell_of;
    auto start_ = cell_start;
    auto cursor_ = cursor;
    auto sorted_ = sorted;
    auto x = p.x;
    const Box b = box;
    Kokkos::parallel_for(
        "kdem::cells::count", Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
          const int c = g.index(g.coord(b, x(i, 0), 0), g.coord(b, x(i, 1), 1), g.coord(b, x(i, 2), 2));
          cell_of_(i) = c;
          Kokkos::atomic_add(&cursor_(c), 1);
        });
    Kokkos::parallel_scan(
        "kdem::cells::scan", Kokkos::RangePolicy<ExecSpace>(0, ncell + 1),
        KOKKOS_LAMBDA(int c, int& running, bool final) {
          const int count = c < ncell ? cursor_(c) : 0;
          if (final) start_(c) = running;
          running += count;
        });
    Kokkos::deep_copy(cursor, 0);
    Kokkos::parallel_for(
        "kdem::cells::fill", Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i) {
          const int c = cell_of_(i);
          const int slot = Kokkos::atomic_fetch_add(&cursor_(c), 1);
          sorted_(start_(c) + slot) = i;
        });
    Kokkos::parallel_for(
        "kdem::cells::order", Kokkos::RangePolicy<ExecSpace>(0, ncell), KOKKOS_LAMBDA(int c) {
          sort_group(sorted_, start_(c), start_(c + 1), ByValue{});
        });
  }
};

}  // namespace kdem
