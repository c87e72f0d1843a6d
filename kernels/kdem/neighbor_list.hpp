#pragma once
// Verlet list with a skin, built from linked cells. The list is "full": pair (i, j) appears in the
// rows of both i and j, so each thread writes only its own particle's force and no atomics are
// needed. Each row is sorted by the partner's global id, which makes the summation order of the
// force on a particle independent of thread count, particle order and rebuild timing.
//
// Tangential history is stored once per pair, packed by rows (kernels/kdem/pair_history.hpp). At a
// rebuild, each particle's old row (kept as partner ids) is merged with its new row to carry the
// history of its owned pairs across.
#include <algorithm>

#include "kdem/cell_list.hpp"
#include "kdem/pair_history.hpp"

namespace kdem {

struct NeighborList {
  double skin = 0.0;
  int capacity = 0;      // slots per row
  Int2View neighbors;    // (n, capacity) partner indices, valid for k < count(i)
  Int2View images;       // (n, capacity) periodic image of each pair (Box::image_code), fixed per build
  IntView count;         // partners per particle
  Int2View partner_ids;  // (n, capacity) global id of each slot's partner; empty if frictionless
  IntView first_owned;   // first slot whose partner has a higher id: slots k >= first_owned(i)
                         // are the pairs particle i owns (rows are sorted by partner id)
  // The owned slots packed by rows (pair_history.hpp): row i's owned slot k is entry
  // owned_offset(i) + k - first_owned(i). The colored CPU sweep reads only these, as dense streams.
  IntView owned_offset;    // (n + 1) first entry of row i's owned slots
  Int2View owned_pairs;    // (entries, 2) partner index and periodic image of each owned slot
  IntView owned_owner;     // (entries) the particle that owns each owned slot: with it the CPU sweep runs
                           // the slots of consecutive particles as one loop (pair_forces_batched.hpp)
  // Shear history, once per pair (empty if frictionless).
  Vec3View history;        // (entries) shear displacement in the owner's orientation
  Int2View history_index;  // (n, capacity) the entry of each slot's pair, from either side
  Vec3View history_next;   // the full-list kernel's second buffer (allocated by it)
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
        const Box::Images box_images = b.images();  // in registers (Box::Images)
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
                const Vec3 d = box_images.minimum_image(raw);
                const double cut = ri + radius(j) + skin;
                if (dot(d, d) < cut * cut) {
                  if (found < capacity) {
                    neighbors(i, found) = j;
                    images(i, found) = box_images.image_code(raw);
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
  IntView old_count, old_first, old_offset;
  Vec3View old_history;
  if (keep_history && list.partner_ids.extent(0) == static_cast<size_t>(n) &&
      list.owned_offset.extent(0) == static_cast<size_t>(n) + 1) {
    old_ids = list.partner_ids;
    old_count = list.count;
    old_first = list.first_owned;
    old_offset = list.owned_offset;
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

  list.owned_offset = owned_slot_offsets(list.first_owned, list.count);
  const int entries = last_entry(list.owned_offset);
  list.owned_pairs = Int2View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "owned_pairs"), entries, 2);
  list.owned_owner = IntView(Kokkos::view_alloc(Kokkos::WithoutInitializing, "owned_owner"), entries);
  {
    auto nb = list.neighbors;
    auto images = list.images;
    auto cnt = list.count;
    auto first = list.first_owned;
    auto offset = list.owned_offset;
    auto pairs = list.owned_pairs;
    auto owner = list.owned_owner;
    Kokkos::parallel_for(
        "kdem::neighbors::owned_pairs", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
          for (int k = first(i); k < cnt(i); ++k) {
            const int e = owned_entry(offset, first, i, k);
            pairs(e, 0) = nb(i, k);
            pairs(e, 1) = images(i, k);
            owner(e) = i;
          }
        });
  }

  if (keep_history) {
    list.history = Vec3View("shear_history", entries);
    list.history_next = Vec3View();
    list.partner_ids = Int2View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "partner_ids"), n, list.capacity);
    list.history_index = Int2View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "history_index"), n, list.capacity);
    const bool carry = old_ids.extent(0) == static_cast<size_t>(n);
    auto nb = list.neighbors;
    auto cnt = list.count;
    auto first = list.first_owned;
    auto offset = list.owned_offset;
    auto id = p.id;
    auto hist = list.history;
    auto pids = list.partner_ids;
    Kokkos::parallel_for(
        "kdem::neighbors::carry_history", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
          for (int k = 0; k < cnt(i); ++k) pids(i, k) = id(nb(i, k));
          if (!carry) return;
          // Both rows are sorted by partner id: a merge of the owned parts finds the old slot.
          int o = old_first(i);
          const int on = old_count(i);
          for (int k = first(i); k < cnt(i); ++k) {
            const int pid = pids(i, k);
            while (o < on && old_ids(i, o) < pid) ++o;
            if (o < on && old_ids(i, o) == pid) {
              const int from = owned_entry(old_offset, old_first, i, o), to = owned_entry(offset, first, i, k);
              for (int c = 0; c < 3; ++c) hist(to, c) = old_history(from, c);
            }
          }
        });
    auto index = list.history_index;
    Kokkos::parallel_for(
        "kdem::neighbors::history_index", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
          for (int k = 0; k < cnt(i); ++k) {
            if (k >= first(i)) {
              index(i, k) = owned_entry(offset, first, i, k);
            } else {  // the partner owns the pair: its slot for i
              const int j = nb(i, k);
              const int s = find_slot(nb, cnt, id, j, id(i));
              index(i, k) = s >= first(j) ? owned_entry(offset, first, j, s) : -1;  // -1 cannot happen: the list is symmetric
            }
          }
        });
  } else {
    list.history = Vec3View();
    list.history_next = Vec3View();
    list.history_index = Int2View();
    list.partner_ids = Int2View();
  }

  if (list.x_at_build.extent(0) != static_cast<size_t>(n))
    list.x_at_build = Vec3View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "x_at_build"), n);
  Kokkos::deep_copy(list.x_at_build, p.x);
  ++list.builds;
}

// Moves the rows that carry history to the next build (partner ids, counts, owned history) with the
// particles: new row k = old row order(k), or an empty row where order(k) < 0 (an inserted particle).
// The neighbour indices are stale afterwards: the caller rebuilds.
inline void gather_history_rows(NeighborList& list, const IntView& order) {
  const int n = static_cast<int>(order.extent(0));
  const int cap = list.capacity;
  Int2View ids(Kokkos::view_alloc(Kokkos::WithoutInitializing, "partner_ids"), n, cap);
  IntView count("neighbor_count", n), first("first_owned", n);
  auto old_ids = list.partner_ids;
  auto old_count = list.count;
  auto old_first = list.first_owned;
  auto old_offset = list.owned_offset;
  auto old_history = list.history;
  Kokkos::parallel_for(
      "kdem::history::gather_rows", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int k) {
        const int from = order(k);
        if (from < 0) return;
        count(k) = old_count(from);
        first(k) = old_first(from);
        for (int a = 0; a < count(k); ++a) ids(k, a) = old_ids(from, a);
      });
  IntView offset = owned_slot_offsets(first, count);
  Vec3View history("shear_history", last_entry(offset));
  Kokkos::parallel_for(
      "kdem::history::gather_entries", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int k) {
        const int from = order(k);
        if (from < 0) return;
        for (int d = 0; d < count(k) - first(k); ++d)
          for (int c = 0; c < 3; ++c) history(offset(k) + d, c) = old_history(old_offset(from) + d, c);
      });
  list.partner_ids = ids;
  list.count = count;
  list.first_owned = first;
  list.owned_offset = offset;
  list.history = history;
  list.history_next = Vec3View();
  list.history_index = Int2View();
  list.owned_pairs = Int2View();
  list.owned_owner = IntView();
  list.neighbors = Int2View();
}

}  // namespace kdem
