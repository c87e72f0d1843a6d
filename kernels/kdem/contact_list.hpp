#pragma once
// The owned pairs of the Verlet list that can touch before the list's particles have moved some
// further distance: the pairs the colored CPU sweep evaluates. The Verlet list keeps every pair
// within the skin, so that it stays valid until a particle has moved half the skin; in a settled bed
// hardly anything moves, and 40 % of its pairs (skin 0.01 cm, 0.1 cm spheres) are apart by more than
// they will close for many steps, yet the sweep tests each of them every step.
//
// This list is refreshed from the Verlet list, not from the cells, and keeps each pair's entry there:
// the shear history stays in the Verlet list's storage, which every other reader uses. Its pairs are
// a subsequence of the Verlet list's in the same order, so the touching pairs are evaluated in the
// same order, and the forces, torques and histories have the same bits as a sweep over the whole
// Verlet list (tests/test_contact_list.cpp).
//
// When a pair may be left out. A refresh keeps the pairs whose gap (separation minus the radius sum)
// is below the margin, and records the positions (x_ref). Until some particle has moved half the
// margin from there, no gap of a pair left out can close: the pairs that touch are all in the list.
// The engine measures that displacement in the same pass as the Verlet list's (DisplacementRefs,
// integrate.hpp) and refreshes the list, from the Verlet list, once it exceeds half the margin.
//
// A pair left out has its history deleted at the refresh, as the sweep deletes an open pair's
// (every pair left out is open).
#include "kdem/box.hpp"
#include "kdem/neighbor_list.hpp"
#include "kdem/particles.hpp"

namespace kdem {

// The engine's default margin is the skin over this (EngineSettings::contact_margin).
constexpr double kContactMarginPerSkin = 8.0;

struct ContactList {
  IntView owned_offset;  // (n + 1) first kept pair of row i
  Int2View owned_pairs;  // (kept, 2) partner index and periodic image, as in the Verlet list
  IntView owned_owner;   // (kept) the owner of each kept pair
  IntView entry;         // (kept) its entry in the Verlet list (the index of its history)
  Kokkos::View<unsigned char*, MemSpace> kept_entry;  // (Verlet entries) whether each is kept: the count's
                                                      // test, read back by the fill
  Vec3View x_ref;        // the positions at the refresh
  int pairs = 0;         // kept
  bool current = false;  // refreshed since the last Verlet build, and no particle moved half the margin
  int refreshes = 0;
};

// Whether owned pair e of row i is kept: its gap is below the margin (a NaN position keeps it, for
// the health check to see).
struct KeptPair {
  Vec3View x;
  ScalarView radius;
  Int2View pairs;
  Box box;
  double margin;
  KOKKOS_INLINE_FUNCTION bool operator()(int i, int e) const {
    const int j = pairs(e, 0);
    const Vec3 del = box.apply_image(load3(x, i) - load3(x, j), pairs(e, 1));
    const double reach = radius(i) + radius(j) + margin;
    return !(dot(del, del) >= reach * reach);
  }
};

// Keeps the owned pairs of `list` whose gap is below `margin`, and deletes the history of the others.
inline void refresh_contact_list(ContactList& c, const Particles& p, const Box& box, const NeighborList& list,
                                 double margin) {
  const int n = p.n;
  const KeptPair kept{p.x, p.radius, list.owned_pairs, box, margin};
  auto offset = list.owned_offset;
  auto pairs = list.owned_pairs;
  auto history = list.history;
  auto x = p.x;
  const bool with_history = history.extent(0) > 0;
  IntView row_count(Kokkos::view_alloc(Kokkos::WithoutInitializing, "contact_row_count"), n);
  // The test's outcome for each Verlet entry, so that the fill below reads it instead of testing
  // every pair again: in a profile of the CPU hopper replica the fill's samples fell from 1.2 % of
  // the run's to 0.8 %.
  const size_t verlet_entries = pairs.extent(0);
  if (c.kept_entry.extent(0) < verlet_entries)
    c.kept_entry = Kokkos::View<unsigned char*, MemSpace>(Kokkos::view_alloc(Kokkos::WithoutInitializing, "contact_kept"),
                                                          verlet_entries + verlet_entries / 4);
  auto keep = c.kept_entry;
  Kokkos::parallel_for(
      "kdem::contacts::count", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
        int kept_here = 0;
        for (int e = offset(i); e < offset(i + 1); ++e) {
          const bool k_e = kept(i, e);
          keep(e) = k_e ? 1 : 0;
          kept_here += k_e ? 1 : 0;
          if (!k_e && with_history) {
            for (int k = 0; k < 3; ++k) history(e, k) = 0.0;
          }
        }
        row_count(i) = kept_here;
      });
  if (c.owned_offset.extent(0) != static_cast<size_t>(n) + 1) {
    c.owned_offset = IntView(Kokkos::view_alloc(Kokkos::WithoutInitializing, "contact_offset"), n + 1);
    c.x_ref = Vec3View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "contact_x_ref"), n);
  }
  auto row_offset = c.owned_offset;
  Kokkos::parallel_scan(
      "kdem::contacts::offsets", Kokkos::RangePolicy<ExecSpace>(0, n + 1),
      KOKKOS_LAMBDA(int i, int& running, bool final) {
        if (final) row_offset(i) = running;
        if (i < n) running += row_count(i);
      });
  const int total = last_entry(row_offset);
  if (c.owned_pairs.extent(1) != 2 || c.entry.extent(0) < static_cast<size_t>(total)) {
    c.owned_pairs = Int2View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "contact_pairs"), total, 2);
    c.owned_owner = IntView(Kokkos::view_alloc(Kokkos::WithoutInitializing, "contact_owner"), total);
    c.entry = IntView(Kokkos::view_alloc(Kokkos::WithoutInitializing, "contact_entry"), total);
  }
  auto out_pairs = c.owned_pairs;
  auto out_owner = c.owned_owner;
  auto out_entry = c.entry;
  auto x_ref = c.x_ref;
  Kokkos::parallel_for(
      "kdem::contacts::fill", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
        int k = row_offset(i);
        for (int e = offset(i); e < offset(i + 1); ++e) {
          if (!keep(e)) continue;
          out_pairs(k, 0) = pairs(e, 0);
          out_pairs(k, 1) = pairs(e, 1);
          out_owner(k) = i;
          out_entry(k) = e;
          ++k;
        }
        for (int a = 0; a < 3; ++a) x_ref(i, a) = x(i, a);
      });
  c.pairs = total;
  c.current = true;
  ++c.refreshes;
}

}  // namespace kdem
