#pragma once
// The colored pair sweep (compute_pair_forces_colored_scalar, pair_forces_colored.hpp) with the
// contact law evaluated lanes::W contacts at a time, for CPU backends. Each slab's thread gathers its
// touching pairs into a batch (structure of arrays, so lanes load with vector instructions),
// evaluates the batch on SIMD lanes, then applies the results in the scalar sweep's order: the same
// additions in the same order, so the forces, torques and histories have the scalar sweep's bits
// (tests/test_pair_batched.cpp).
//
// The batch is gathered in one pass or in two, with the same bits (batch_gather.hpp).
#include "kdem/types.hpp"

#if KDEM_CPU_LANES
#include <stdexcept>
#include <type_traits>

#include "kdem/batch_gather.hpp"
#include "kdem/cell_list.hpp"
#include "kdem/colored_sweep.hpp"
#include "kdem/contact_list.hpp"
#include "kdem/contact_hooke_history_lanes.hpp"
#include "kdem/force_reset.hpp"
#include "kdem/neighbor_list.hpp"
#include "kdem/pair_slot.hpp"
#include "kdem/slab_coloring.hpp"

namespace kdem {

// Touching pairs of consecutive rows, waiting to be evaluated, and the rows they came from.
struct ContactBatch {
  static constexpr int kPairs = 128;  // a multiple of lanes::W
  static constexpr int kRows = 64;  // one pass only: the two-pass apply finds rows by their owners
  // Per pair: inputs of the contact law, then (in place) its outputs. The law's rsq is computed
  // again from dx, dy, dz on lanes (the same expression, so the same bits) rather than stored.
  alignas(64) double dx[kPairs], dy[kPairs], dz[kPairs], radsum[kPairs];
  alignas(64) double vx[kPairs], vy[kPairs], vz[kPairs];  // v_rel
  alignas(64) double wx[kPairs], wy[kPairs], wz[kPairs];  // w_sum
  alignas(64) double mi[kPairs], mj[kPairs];
  alignas(64) double sx[kPairs], sy[kPairs], sz[kPairs];  // shear in, shear out
  alignas(64) double fx[kPairs], fy[kPairs], fz[kPairs];  // force on the owner
  alignas(64) double lx[kPairs], ly[kPairs], lz[kPairs];  // torque lever
  int slot[kPairs], partner[kPairs], owner[kPairs];
  int pairs = 0;
  // Per row (one pass): the owner, where its pairs end, and whether the row ends in this batch.
  int row_owner[kRows], row_end[kRows];
  bool row_done[kRows];
  int rows = 0;
};

namespace batched_detail {

// The addresses of the arrays the sweep reads and writes, unaliased (no two name the same array), in
// the layouts of their views (a Vec3View is 3 doubles per particle, row after row; an owned pair
// is its partner index, then its image). Through the views captured in the closure GCC reloaded
// each array's address and stride after every store into the batch; through these it keeps them in
// registers (docs/performance.md: "The sweep's arrays through plain pointers").
static_assert(std::is_same<Vec3View::array_layout, Kokkos::LayoutRight>::value,
              "SweepArrays indexes a Vec3View as 3 consecutive doubles per particle");
struct SweepArrays {
  const double* __restrict x;
  const double* __restrict v;
  const double* __restrict omega;
  double* __restrict f;
  double* __restrict torque;
  const double* __restrict mass;
  const double* __restrict radius;
  const int* __restrict owned_offset;
  const int* __restrict pairs;  // partner index, periodic image
  const int* __restrict owner;  // of each owned pair
  double* __restrict history;
  const int* __restrict entry;  // of each pair's history; null: the pair's own index
  const int* __restrict sorted;
};

inline SweepArrays sweep_arrays(const Particles& p, const NeighborList& list, const CellList& cells) {
  if (list.owned_pairs.extent(0) > 0 && (list.owned_pairs.extent(1) != 2 || !list.owned_pairs.span_is_contiguous()))
    throw std::logic_error("pair sweep: the owned pairs are not a contiguous (entries, 2) array");
  if (list.owned_owner.extent(0) != list.owned_pairs.extent(0))
    throw std::logic_error("pair sweep: the owned pairs' owners are missing (the list was not built)");
  SweepArrays a;
  a.x = p.x.data();
  a.v = p.v.data();
  a.omega = p.omega.data();
  a.f = p.f.data();
  a.torque = p.torque.data();
  a.mass = p.mass.data();
  a.radius = p.radius.data();
  a.owned_offset = list.owned_offset.data();
  a.pairs = list.owned_pairs.data();
  a.owner = list.owned_owner.data();
  a.history = list.history.data();  // null without friction: then never read
  a.entry = nullptr;
  a.sorted = cells.sorted.data();
  return a;
}

// The same, for the pairs of a contact list (contact_list.hpp): its pairs, with their histories in
// the Verlet list's storage.
inline SweepArrays sweep_arrays(const Particles& p, const NeighborList& list, const ContactList& contacts,
                                const CellList& cells) {
  SweepArrays a = sweep_arrays(p, list, cells);
  if (contacts.owned_offset.extent(0) != static_cast<size_t>(p.n) + 1 || contacts.owned_pairs.extent(1) != 2 ||
      !contacts.owned_pairs.span_is_contiguous())
    throw std::logic_error("pair sweep: the contact list is not built for these particles");
  a.owned_offset = contacts.owned_offset.data();
  a.pairs = contacts.owned_pairs.data();
  a.owner = contacts.owned_owner.data();
  a.entry = contacts.entry.data();
  return a;
}

inline Vec3 get3(const double* a, int i) { return {a[3 * i], a[3 * i + 1], a[3 * i + 2]}; }
inline void set3(double* a, int i, const Vec3& u) {
  a[3 * i] = u.x;
  a[3 * i + 1] = u.y;
  a[3 * i + 2] = u.z;
}

// A row's sums into its owner's force and torque (torque_i = -r_i T, contact_hooke_history.hpp).
template <bool Friction>
inline void commit_row_sums(double* __restrict f, double* __restrict torque, const double* __restrict radius, int i,
                            const Vec3& row_f, const Vec3& row_lever) {
  set3(f, i, get3(f, i) + row_f);
  if (Friction) set3(torque, i, get3(torque, i) - radius[i] * row_lever);
}

// A pair's slot, partner and separation, into the batch's place k.
inline void put_separation(ContactBatch& b, int k, int e, int j, const Vec3& del, double radsum) {
  b.slot[k] = e;
  b.partner[k] = j;
  b.dx[k] = del.x;
  b.dy[k] = del.y;
  b.dz[k] = del.z;
  b.radsum[k] = radsum;
}

// How many slots ahead the two-pass sweep's first pass asks for a partner's position and radius.
constexpr int kPartnerLookahead = 16;

// The second pass of the two-pass gather: the touching pairs' relative velocity, spin sum and masses,
// in a loop whose trip count is the batch's (their shear came with the first pass).
template <bool Friction>
inline void gather_kinematics(ContactBatch& b, const SweepArrays& a) {
  for (int k = 0; k < b.pairs; ++k) {
    const int i = b.owner[k], j = b.partner[k];
    b.mi[k] = a.mass[i];
    b.mj[k] = a.mass[j];
    const Vec3 vr = get3(a.v, i) - get3(a.v, j);
    b.vx[k] = vr.x;
    b.vy[k] = vr.y;
    b.vz[k] = vr.z;
    if (Friction) {
      const Vec3 ws = a.radius[i] * get3(a.omega, i) + a.radius[j] * get3(a.omega, j);
      b.wx[k] = ws.x;
      b.wy[k] = ws.y;
      b.wz[k] = ws.z;
    }
  }
}

// Evaluates every pair in the batch (padded to whole lanes with copies of the last pair).
template <bool Friction>
inline void evaluate(ContactBatch& b, const HookeParams& hp, double dt, bool update_history) {
  using namespace lanes;
  const int n = b.pairs;
  const int padded = (n + W - 1) / W * W;
  for (int k = n; k < padded; ++k) {
    double* cols[] = {b.dx, b.dy, b.dz, b.radsum, b.vx, b.vy, b.vz, b.wx, b.wy, b.wz,
                      b.mi, b.mj, b.sx, b.sy, b.sz};
    for (double* c : cols) c[k] = c[n - 1];
  }
  for (int k = 0; k < padded; k += W) {
    const V3 del = {load(b.dx, k), load(b.dy, k), load(b.dz, k)};
    const D mi = load(b.mi, k), mj = load(b.mj, k);
    const D meff = mi * mj / (mi + mj);
    const V3 v_rel = {load(b.vx, k), load(b.vy, k), load(b.vz, k)};
    V3 w_sum = {D{}, D{}, D{}}, shear = {D{}, D{}, D{}};
    if (Friction) {
      w_sum = {load(b.wx, k), load(b.wy, k), load(b.wz, k)};
      shear = {load(b.sx, k), load(b.sy, k), load(b.sz, k)};
    }
    const ContactForces cf = lanes::hooke_history_contact<Friction>(hp, del, dot(del, del), load(b.radsum, k),
                                                                    v_rel, w_sum, meff, dt, update_history, shear);
    lanes::store_results<Friction>(b, k, cf, shear);
  }
}

}  // namespace batched_detail

namespace batched_detail {

// Adds the touching pairs it evaluates to *touched (if not null); then runs `after` in the sweep's
// parallel region and returns its result (for_each_slab_by_color_then).
template <bool Friction, bool TwoPass, class PassAfter>
double sweep(const Particles& p, const Box& box, const NeighborList& list, const ContactList* contacts,
             const CellList& cells, const SlabColoring& coloring, const HookeParams& hp, double dt,
             bool update_history, long* touched, const PassAfter& after) {
  const SweepArrays a = contacts != nullptr ? sweep_arrays(p, list, *contacts, cells) : sweep_arrays(p, list, cells);
  const Box bx = box;
  const HookeParams contact = hp;

  return for_each_slab_by_color_then(
      Friction ? "kdem::pair_forces_batched<friction>" : "kdem::pair_forces_batched<frictionless>", cells, coloring,
      KOKKOS_LAMBDA(int begin, int end) {
        ContactBatch b;
        // The sums of the row being applied; a row may span two batches.
        Vec3 fi = {0.0, 0.0, 0.0}, lever_i = {0.0, 0.0, 0.0};
        long slab_touching = 0;
        // Two passes: the owner of the row being applied (-1: none yet), whose sums are committed
        // once a touching pair of another owner comes, or at the slab's end.
        int row_owner = -1;
        auto flush = [&]() {
          slab_touching += b.pairs;
          if constexpr (TwoPass) {
            // The rows are found from the owners of the touching pairs: the first pass writes no
            // row records (three stores and a load of the row's end per slot it visits). A row's
            // pairs come in order, so the row commits where the scalar sweep's does, with the same
            // bits; a row without a touching pair commits nothing, where the records added zero
            // sums (a change only to a -0.0 component, which forces and torques never hold: see
            // the first pass). The law's rsq is no longer stored either. Alternating binaries on
            // the untiled 60k bed, 3 rounds: the sweep 1.431-1.436 against 1.486-1.504 ms, 10
            // steps in one run 1.686-1.689 against 1.728-1.773 ms per step (docs/performance.md).
            if (b.pairs == 0) return;
            gather_kinematics<Friction>(b, a);
            evaluate<Friction>(b, contact, dt, update_history);
            // The apply's arrays in locals, taken after the law: GCC does not inline this lambda, and
            // through the slab's closure each row's commit loaded its array's address along a chain of
            // three loads. Taken before the law, they did not help. 1000-step runs of the untiled 60k
            // bed, alternating: 3.56-3.57e7 particle-steps/s so, 3.45-3.50e7 without (3 rounds);
            // 3.47-3.51e7 taken before the law (4 rounds) (docs/performance.md).
            double* __restrict const f = a.f;
            double* __restrict const torque = a.torque;
            double* __restrict const history = a.history;
            const double* __restrict const radius = a.radius;
            // The row's sums in registers, as below. The pair's part is written out here and below:
            // shared through a lambda that took the sums by reference, a 1000-step run of the 60k bed
            // ran 5 % slower (3 rounds alternating).
            Vec3 row_f = fi, row_lever = lever_i;
            int owner = row_owner;
            for (int k = 0; k < b.pairs; ++k) {
              const int i = b.owner[k], j = b.partner[k];
              if (i != owner) {
                if (owner >= 0) commit_row_sums<Friction>(f, torque, radius, owner, row_f, row_lever);
                row_f = {0.0, 0.0, 0.0};
                row_lever = {0.0, 0.0, 0.0};
                owner = i;
              }
              if (Friction) set3(history, b.slot[k], {b.sx[k], b.sy[k], b.sz[k]});
              const Vec3 fk = {b.fx[k], b.fy[k], b.fz[k]};
              row_f += fk;
              set3(f, j, get3(f, j) - fk);
              if (Friction) {
                const Vec3 lk = {b.lx[k], b.ly[k], b.lz[k]};
                row_lever += lk;
                set3(torque, j, get3(torque, j) - radius[j] * lk);
              }
            }
            fi = row_f;
            lever_i = row_lever;
            row_owner = owner;
            b.pairs = 0;
            return;
          }
          if (b.pairs > 0) evaluate<Friction>(b, contact, dt, update_history);
          // This apply (the CPU hopper's) keeps the closure's arrays: with them in locals as above, a
          // hopper replica ran 35.5-35.7 s against 34.6-34.8 s (3 rounds, alternating).
          // The row's sums in locals for the loop, so that they stay in registers (through the
          // lambda's reference GCC kept them in memory, a chain of store-to-load forwards per pair).
          Vec3 row_f = fi, row_lever = lever_i;
          int k = 0;
          for (int r = 0; r < b.rows; ++r) {
            const int i = b.row_owner[r];
            for (; k < b.row_end[r]; ++k) {
              const int e = b.slot[k], j = b.partner[k];
              if (Friction) set3(a.history, e, {b.sx[k], b.sy[k], b.sz[k]});
              const Vec3 fk = {b.fx[k], b.fy[k], b.fz[k]};
              row_f += fk;
              set3(a.f, j, get3(a.f, j) - fk);
              if (Friction) {
                const Vec3 lk = {b.lx[k], b.ly[k], b.lz[k]};
                row_lever += lk;
                set3(a.torque, j, get3(a.torque, j) - a.radius[j] * lk);
              }
            }
            if (b.row_done[r]) {
              commit_row_sums<Friction>(a.f, a.torque, a.radius, i, row_f, row_lever);
              row_f = {0.0, 0.0, 0.0};
              row_lever = {0.0, 0.0, 0.0};
            }
          }
          fi = row_f;
          lever_i = row_lever;
          b.pairs = 0;
          b.rows = 0;
        };
        auto close_row = [&](int i, bool done) {
          b.row_owner[b.rows] = i;
          b.row_end[b.rows] = b.pairs;
          b.row_done[b.rows] = done;
          ++b.rows;
        };

        // The one-pass gather asks for no later pairs' partners: that once bought 15-35 %, but with the
        // history and pairs packed and the batch evaluated on 8 lanes the sweep ran 2-7 % faster without
        // it, on the untiled and tiled 60k beds and on the 3k bed alike (eighth session,
        // docs/performance.md). The two-pass gather's first pass, since it became one loop over a
        // slab's slots, is faster with it (below).
        if constexpr (TwoPass) {
          // The slab's particles in runs of consecutive indices, and each run's owned slots in one
          // loop (each slot's owner from the list): after a spatial sort a slab is one run, and
          // particles that changed cells since break it into more. The loop per particle over its 3-4
          // owned slots ended in a branch that its trip count made hard to predict; in one loop the
          // two-pass sweep of the untiled 60k bed ran 2-6 % faster (in-process A/B,
          // docs/performance.md). The one-pass gather, which branches on every pair anyway, ran 2-5 %
          // slower so, and keeps its loop per particle below.
          // The slots are visited in the order of the loop per particle, so the touching pairs come
          // in the same order, and the bits are the same. A particle with no touching pair has no
          // row here (the flush finds rows from the pairs' owners), where the loop per particle
          // added its row's zero sums to its force and torque: that changes nothing unless a
          // component is -0.0, which the gravity reset (m g: zero components +0.0) and sums of
          // contact forces never make.
          for (int s = begin; s < end;) {
            int run_end = s + 1;
            while (run_end < end && a.sorted[run_end] == a.sorted[run_end - 1] + 1) ++run_end;
            const int e_begin = a.owned_offset[a.sorted[s]];
            const int e_end = a.owned_offset[a.sorted[run_end - 1] + 1];
            s = run_end;
            // The run's slots, with the batch's count in a local and the history's index taken
            // without a test per slot: with b.pairs and the test, GCC kept the slot index in memory
            // (an add to the stack per slot, on the loop's chain) and stored the count at every slot.
            // 1000-step runs of the untiled 60k bed, alternating, 4 rounds: 3.47-3.52e7 against
            // 3.36-3.45e7 particle-steps/s (docs/performance.md).
            auto sweep_slots = [&](auto with_entry) {
              int npairs = b.pairs;
              for (int e = e_begin; e < e_end; ++e) {
                if (npairs == ContactBatch::kPairs) {  // full: a row may go on in the next batch
                  b.pairs = npairs;
                  flush();
                  npairs = b.pairs;
                }
                const int i = a.owner[e];
                const int j = a.pairs[2 * e];
                // The position and radius of the partner kPartnerLookahead slots on, which this pass
                // reads then. This pass waits on the partners' lines more than on its instructions: the
                // same pass written on AVX-512 lanes (gathers, compressed stores) ran 8-10 % slower than
                // this loop, and only level with it once it prefetched the partners too. A row's
                // partners lie up to a slab (about 950 particles) before or after it. In in-process A/Bs
                // on the untiled 60k bed the two-pass sweep's median ran 0.5-4 % faster in 8 of 8
                // rounds, and 10 steps in one run 2-4 % in 3 of 3 (docs/performance.md).
                if (e + kPartnerLookahead < e_end) {
                  const int ahead = a.pairs[2 * (e + kPartnerLookahead)];
                  __builtin_prefetch(a.x + 3 * ahead);
                  __builtin_prefetch(a.radius + ahead);
                }
                // The partner's lines that the second pass and the apply read and write, asked for a
                // batch ahead of them. In an in-process A/B on the untiled 60k bed the sweep's median
                // ran 4-6 % faster and a 10-step run's 4-5 % in 4 of 4 rounds, the best times level
                // (docs/performance.md).
                __builtin_prefetch(a.v + 3 * j);
                __builtin_prefetch(a.mass + j);
                __builtin_prefetch(a.f + 3 * j, 1);
                if (Friction) {
                  __builtin_prefetch(a.omega + 3 * j);
                  __builtin_prefetch(a.torque + 3 * j, 1);
                }
                const Vec3 del = bx.apply_image(get3(a.x, i) - get3(a.x, j), a.pairs[2 * e + 1]);
                const double rsq = dot(del, del);
                const double radsum = a.radius[i] + a.radius[j];
                // Written whether or not the pair touches; kept (the batch advanced) only if it does.
                const int h = decltype(with_entry)::value ? a.entry[e] : e;  // the pair's history
                const int k = npairs;
                put_separation(b, k, h, j, del, radsum);
                b.owner[k] = i;
                if (Friction) {
                  // The pair's history moves into the batch and its slot is cleared: the apply writes a
                  // touching pair's advanced shear back, and an open pair's history stays deleted. The
                  // loop per particle deletes only a history that is not zero, so the bits differ only
                  // where an open pair's history is -0.0 (the law's updates of a history that starts at
                  // +0.0 make -0.0 only through an underflow in the Coulomb cap), and both are no
                  // history to the law. Without a list of the open pairs, a test of each one's history
                  // after the apply, and the shear's gather in the second pass, the two-pass sweep ran
                  // 6-8 % faster (in-process A/B, docs/performance.md). Tried again without the test
                  // (the open pairs listed, their histories cleared at the flush, the touching pairs'
                  // read in the second pass): the sweep level, 10 steps in one run 2-4 % slower.
                  const Vec3 shear = get3(a.history, h);
                  b.sx[k] = shear.x;
                  b.sy[k] = shear.y;
                  b.sz[k] = shear.z;
                  set3(a.history, h, {0.0, 0.0, 0.0});
                }
                const bool touching = !(rsq >= radsum * radsum);  // as the one-pass test: NaN counts as touching
                npairs = k + static_cast<int>(touching);
              }
              b.pairs = npairs;
            };
            if (a.entry != nullptr)
              sweep_slots(std::true_type{});
            else
              sweep_slots(std::false_type{});
          }
        } else {
          for (int s = begin; s < end; ++s) {
            const int i = a.sorted[s];
            const Vec3 xi = get3(a.x, i);
            const double ri = a.radius[i];
            const Vec3 vi = get3(a.v, i);
            const double mi = a.mass[i];
            const Vec3 wi = Friction ? ri * get3(a.omega, i) : Vec3{0.0, 0.0, 0.0};
            const int e_end = a.owned_offset[i + 1];
            for (int e = a.owned_offset[i]; e < e_end; ++e) {
              const int j = a.pairs[2 * e];
              const Vec3 del = bx.apply_image(xi - get3(a.x, j), a.pairs[2 * e + 1]);
              const double rsq = dot(del, del);
              const double rj = a.radius[j];
              const double radsum = ri + rj;
              const int h = a.entry != nullptr ? a.entry[e] : e;  // the pair's history
              if (rsq >= radsum * radsum) {
                if (Friction && PairSlotEvaluator::nonzero(get3(a.history, h))) set3(a.history, h, {0.0, 0.0, 0.0});
                continue;
              }
              if (b.pairs == ContactBatch::kPairs) {  // full in mid-row: the row goes on in the next batch
                close_row(i, false);
                flush();
              }
              const int k = b.pairs++;
              put_separation(b, k, h, j, del, radsum);
              b.mi[k] = mi;
              b.mj[k] = a.mass[j];
              const Vec3 vr = vi - get3(a.v, j);
              b.vx[k] = vr.x;
              b.vy[k] = vr.y;
              b.vz[k] = vr.z;
              if (Friction) {
                const Vec3 ws = wi + rj * get3(a.omega, j);
                b.wx[k] = ws.x;
                b.wy[k] = ws.y;
                b.wz[k] = ws.z;
                const Vec3 shear = get3(a.history, h);
                b.sx[k] = shear.x;
                b.sy[k] = shear.y;
                b.sz[k] = shear.z;
              }
            }
            close_row(i, true);
            if (b.rows == ContactBatch::kRows) flush();
          }
        }
        flush();
        if (TwoPass && row_owner >= 0)  // the slab's last row
          commit_row_sums<Friction>(a.f, a.torque, a.radius, row_owner, fi, lever_i);
        if (touched != nullptr) Kokkos::atomic_add(touched, slab_touching);  // once per slab
      },
      after);
}

}  // namespace batched_detail

// Overwrites f (and, with friction, torque) with the pair contact forces plus m g, as
// compute_pair_forces_colored_scalar. The batch is gathered as `gather` picks (batch_gather.hpp),
// and the sweep's touching share recorded in it; without one, in one pass. Then runs `after` in the
// sweep's parallel region once every slab is swept, and returns its result
// (for_each_slab_by_color_then, colored_sweep.hpp).
template <bool Friction, class PassAfter>
double compute_pair_forces_colored_batched_then(const Particles& p, const Box& box, const NeighborList& list,
                                                const CellList& cells, const SlabColoring& coloring,
                                                const HookeParams& hp, const Vec3& gravity, double dt,
                                                bool update_history, ForceStart start, GatherChoice* gather,
                                                const ContactList* contacts, const PassAfter& after) {
  if (start == ForceStart::reset) reset_forces_to_gravity<Friction>(p, gravity);
  long* touched = gather != nullptr ? gather->touched.data() : nullptr;
  const double result =
      gather != nullptr && gather->pick() == BatchGather::two_pass
          ? batched_detail::sweep<Friction, true>(p, box, list, contacts, cells, coloring, hp, dt, update_history,
                                                  touched, after)
          : batched_detail::sweep<Friction, false>(p, box, list, contacts, cells, coloring, hp, dt, update_history,
                                                   touched, after);
  if (gather != nullptr) {
    Kokkos::fence();  // the count is complete (the host backends' parallel_for returns when done, but say so)
    gather->record(p.n, contacts != nullptr ? contacts->pairs : static_cast<long>(list.owned_pairs.extent(0)));
  }
  return result;
}

// Without a contact list (contacts null) the sweep runs over all of the Verlet list's owned pairs.
template <bool Friction>
void compute_pair_forces_colored_batched(const Particles& p, const Box& box, const NeighborList& list,
                                         const CellList& cells, const SlabColoring& coloring, const HookeParams& hp,
                                         const Vec3& gravity, double dt, bool update_history,
                                         ForceStart start = ForceStart::reset, GatherChoice* gather = nullptr,
                                         const ContactList* contacts = nullptr) {
  compute_pair_forces_colored_batched_then<Friction>(p, box, list, cells, coloring, hp, gravity, dt, update_history,
                                                     start, gather, contacts, colored_sweep_detail::NoPassAfter{});
}

}  // namespace kdem
#endif
