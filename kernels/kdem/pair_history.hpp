#pragma once
// Tangential contact history, stored once per pair in its owner's orientation (the owner is the
// member with the lower id, which keeps it across rebuilds and reorderings), packed row after row:
// row i's owned slots k in [first_owned(i), count(i)) live at history(owned_offset(i) + k -
// first_owned(i)). The partner's copy is exactly the negation (the contact law is antisymmetric), so
// it is not stored.
//
// Why packed: the CPU pair sweep visits the owned slots of consecutive particles, so their history
// is read and written as one dense stream. Rows of a fixed capacity (n x capacity x 3) left two
// thirds of every history cache line unused and made the history loads the largest stall of the
// frictional pair kernel (1.45x slower on the 63,000-sphere bed, docs/performance.md).
//
// The full-list kernel, which evaluates each pair from both sides in parallel, reads the owner's
// entry through history_index (the pair's entry for either member's slot) from one buffer and
// writes the owner's update into a second one (history_next), then swaps them: both sides see the
// same old value, and the results are bitwise those of a list that stored both copies.
#include <array>
#include <map>
#include <utility>

#include "kdem/particles.hpp"

namespace kdem {

struct NeighborList;

// Slot of `row` whose partner has global id `partner_id` (rows are sorted by partner id); -1 if none.
KOKKOS_INLINE_FUNCTION int find_slot(const Int2View& nb, const IntView& count, const IntView& id, int row,
                                     int partner_id) {
  int lo = 0, hi = count(row) - 1;
  while (lo <= hi) {
    const int mid = (lo + hi) / 2;
    const int m = id(nb(row, mid));
    if (m == partner_id) return mid;
    if (m < partner_id) lo = mid + 1;
    else hi = mid - 1;
  }
  return -1;
}

// The packed entry of row i's owned slot k (k >= first_owned(i)); the Views may be host mirrors.
template <class OffsetView, class FirstView>
KOKKOS_INLINE_FUNCTION int owned_entry(const OffsetView& offset, const FirstView& first_owned, int i, int k) {
  return offset(i) + k - first_owned(i);
}

// offset(i) = owned slots of the rows before i; offset(n) = all of them.
inline IntView owned_slot_offsets(const IntView& first_owned, const IntView& count) {
  const int n = static_cast<int>(count.extent(0));
  IntView offset(Kokkos::view_alloc(Kokkos::WithoutInitializing, "owned_offset"), n + 1);
  Kokkos::parallel_scan(
      "kdem::history::offsets", Kokkos::RangePolicy<ExecSpace>(0, n + 1),
      KOKKOS_LAMBDA(int i, int& running, bool final) {
        if (final) offset(i) = running;
        if (i < n) running += count(i) - first_owned(i);
      });
  return offset;
}

inline int last_entry(const IntView& v) {
  int value = 0;
  Kokkos::deep_copy(value, Kokkos::subview(v, v.extent(0) - 1));
  return value;
}

// The stored history as (owner id, partner id) -> shear, on the host: for tests and diagnostics.
using PairHistoryMap = std::map<std::pair<int, int>, std::array<double, 3>>;

template <class List>
PairHistoryMap pair_history_by_ids(const List& l, const IntView& id) {
  PairHistoryMap out;
  if (l.partner_ids.extent(0) == 0) return out;  // frictionless: no history
  auto h_id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), id);
  auto cnt = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), l.count);
  auto fo = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), l.first_owned);
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), l.owned_offset);
  auto pid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), l.partner_ids);
  auto hist = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), l.history);
  for (size_t i = 0; i < cnt.extent(0); ++i)
    for (int k = fo(i); k < cnt(i); ++k) {
      const int e = owned_entry(off, fo, i, k);
      if (hist(e, 0) != 0.0 || hist(e, 1) != 0.0 || hist(e, 2) != 0.0)
        out[{h_id(i), pid(i, k)}] = {hist(e, 0), hist(e, 1), hist(e, 2)};
    }
  return out;
}

}  // namespace kdem
