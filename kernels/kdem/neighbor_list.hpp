#pragma once
// Verlet list with a skin, built from linked cells. The list is "full": pair (i, j) appears in the
// rows of both i and j, so each thread writes only its own particle's force and no atomics are
// needed. Each row is sorted by the partner's global id, which makes the summation order of the
// force on a particle independent of thread count, particle order and rebuild timing.
//
// Tangential history lives in slots aligned with the rows. At a rebuild, each particle's old row
// (kept as partner ids) is merged with its new row to carry the history across.
#include <algorithm>

#include "kdem/cell_list.hpp"

namespace kdem {

struct NeighborList {
  double skin = 0.0;
  int capacity = 0;      // slots per row
  Int2View neighbors;    // (n, capacity) partner indices, valid for k < count(i)
  Int2View images;       // (n, capacity) periodic image of each pair (Box::image_code), fixed per build
  IntView count;         // partners per particle
  HistoryView history;   // (n, capacity, 3) shear displacement per slot; empty if frictionless
  Int2View partner_ids;  // (n, capacity) global id of each slot's partner; empty if frictionless
  IntView first_owned;   // first slot whose partner has a higher id: slots k >= first_owned(i)
                         // are the pairs particle i owns (rows are sorted by partner id)
  Vec3View x_at_build;   // positions at the last build, for the displacement criterion
  int builds = 0;
  int grow_events = 0;
};

namespace detail {

// The (up to three) cell coordinates adjacent to c along one axis, each once.
struct AxisStencil {
  int cells[3];
  int num;
};

KOKKOS_INLINE_FUNCTION AxisStencil axis_stencil(int c, int n, bool periodic) {
  AxisStencil s{{0, 0, 0}, 0};
  if (periodic && n < 3) {
    for (int k = 0; k < n; ++k) s.cells[s.num++] = k;
  } else {
    for (int o = -1; o <= 1; ++o) {
      int k = c + o;
      if (periodic) k = (k + n) % n;
      if (k >= 0 && k < n) s.cells[s.num++] = k;
    }
  }
  return s;
}

}  // namespace detail

// Fills the rows; returns the largest row length found (rows longer than `capacity` are truncated
// and must be refilled after growing).
inline int fill_neighbor_rows(const Particles& p, const Box& box, const CellList& cells, double skin,
                              Int2View neighbors, Int2View images, IntView count, int capacity) {
  auto x = p.x;
  auto radius = p.radius;
  auto id = p.id;
  auto cell_start = cells.cell_start;
  auto sorted = cells.sorted;
  const CellGrid g = cells.grid;
  const Box b = box;
  int max_count = 0;
  Kokkos::parallel_reduce(
      "kdem::neighbors::fill", Kokkos::RangePolicy<ExecSpace>(0, p.n),
      KOKKOS_LAMBDA(int i, int& local_max) {
        const Vec3 xi = load3(x, i);
        const double ri = radius(i);
        int c[3];
        for (int a = 0; a < 3; ++a) c[a] = g.coord(b, a == 0 ? xi.x : (a == 1 ? xi.y : xi.z), a);
        const detail::AxisStencil sx = detail::axis_stencil(c[0], g.n[0], b.periodic[0]);
        const detail::AxisStencil sy = detail::axis_stencil(c[1], g.n[1], b.periodic[1]);
        const detail::AxisStencil sz = detail::axis_stencil(c[2], g.n[2], b.periodic[2]);
        int found = 0;
        for (int kz = 0; kz < sz.num; ++kz)
          for (int ky = 0; ky < sy.num; ++ky)
            for (int kx = 0; kx < sx.num; ++kx) {
              const int cell = g.index(sx.cells[kx], sy.cells[ky], sz.cells[kz]);
              for (int s = cell_start(cell); s < cell_start(cell + 1); ++s) {
                const int j = sorted(s);
                if (j == i) continue;
                const Vec3 raw = xi - load3(x, j);
                const Vec3 d = b.minimum_image(raw);
                const double cut = ri + radius(j) + skin;
                if (dot(d, d) < cut * cut) {
                  if (found < capacity) {
                    neighbors(i, found) = j;
                    images(i, found) = b.image_code(raw);
                  }
                  ++found;
                }
              }
            }
        count(i) = found;
        if (found <= capacity) {
          // Insertion sort by partner id: rows are short (tens of entries).
          for (int a = 1; a < found; ++a) {
            const int key = neighbors(i, a);
            const int key_image = images(i, a);
            const int key_id = id(key);
            int k = a - 1;
            while (k >= 0 && id(neighbors(i, k)) > key_id) {
              neighbors(i, k + 1) = neighbors(i, k);
              images(i, k + 1) = images(i, k);
              --k;
            }
            neighbors(i, k + 1) = key;
            images(i, k + 1) = key_image;
          }
        }
        if (found > local_max) local_max = found;
      },
      Kokkos::Max<int>(max_count));
  return max_count;
}

// Rebuilds the list for the current positions, growing the rows when they overflow, and carries the
// tangential history over from the previous list (matched by partner id).
// `cells` must have been built for the current particle order and positions.
inline void build_neighbor_list(NeighborList& list, const Particles& p, const Box& box, const CellList& cells,
                                bool keep_history) {
  const int n = p.n;

  // The previous rows as partner ids with their history, in the current particle order (reordering
  // and deletion permute these rows together with the particles).
  Int2View old_ids;
  IntView old_count;
  HistoryView old_history;
  if (keep_history && list.partner_ids.extent(0) == static_cast<size_t>(n)) {
    old_ids = list.partner_ids;
    old_count = list.count;
    old_history = list.history;
  }

  if (list.capacity < 1) list.capacity = 16;
  list.count = IntView("neighbor_count", n);
  for (;;) {
    if (list.neighbors.extent(0) != static_cast<size_t>(n) ||
        list.neighbors.extent(1) != static_cast<size_t>(list.capacity)) {
      list.neighbors = Int2View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "neighbors"), n, list.capacity);
      list.images = Int2View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "neighbor_images"), n, list.capacity);
    }
    const int max_count =
        fill_neighbor_rows(p, box, cells, list.skin, list.neighbors, list.images, list.count, list.capacity);
    if (max_count <= list.capacity) break;
    list.capacity = max_count + max_count / 4 + 4;
    ++list.grow_events;
  }

  if (keep_history) {
    list.history = HistoryView("shear_history", n, list.capacity);
    list.partner_ids = Int2View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "partner_ids"), n, list.capacity);
    const bool carry = old_ids.extent(0) == static_cast<size_t>(n);
    auto nb = list.neighbors;
    auto cnt = list.count;
    auto id = p.id;
    auto hist = list.history;
    auto pids = list.partner_ids;
    Kokkos::parallel_for(
        "kdem::neighbors::carry_history", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
          int o = 0;
          const int on = carry ? old_count(i) : 0;
          for (int k = 0; k < cnt(i); ++k) {
            const int pid = id(nb(i, k));
            pids(i, k) = pid;
            // Both rows are sorted by partner id: a merge finds the old slot.
            while (o < on && old_ids(i, o) < pid) ++o;
            if (o < on && old_ids(i, o) == pid) {
              for (int c = 0; c < 3; ++c) hist(i, k, c) = old_history(i, o, c);
            }
          }
        });
  } else {
    list.history = HistoryView();
    list.partner_ids = Int2View();
  }

  list.first_owned = IntView(Kokkos::view_alloc(Kokkos::WithoutInitializing, "first_owned"), n);
  {
    auto nb = list.neighbors;
    auto cnt = list.count;
    auto id = p.id;
    auto first = list.first_owned;
    Kokkos::parallel_for(
        "kdem::neighbors::first_owned", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
          int k = 0;
          while (k < cnt(i) && id(nb(i, k)) < id(i)) ++k;
          first(i) = k;
        });
  }

  if (list.x_at_build.extent(0) != static_cast<size_t>(n))
    list.x_at_build = Vec3View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "x_at_build"), n);
  Kokkos::deep_copy(list.x_at_build, p.x);
  ++list.builds;
}

}  // namespace kdem
