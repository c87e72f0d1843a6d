// The colored sweep's schedule (kernels/kdem/sweep_schedule.hpp, contiguous_shares.hpp): shares cut
// at the prefix sums nearest equal, moved only where that pays more than the margin, and a plan that
// gives every slab of every color to its domain's thread once, with the slabs within two of another
// domain last.
#include <catch2/catch.hpp>
#include <numeric>
#include <vector>

#include "kdem/slab_coloring.hpp"
#include "kdem/sweep_schedule.hpp"

using namespace kdem;

TEST_CASE("contiguous shares: cut where the prefix sums are nearest equal", "[schedule]") {
  const std::vector<double> even(12, 1.0);
  CHECK(ContiguousShares::balanced(even.data(), 12, 3) == std::vector<int>{0, 4, 8, 12});
  // All the cost in the first quarter: the cut lies inside it.
  std::vector<double> front(12, 0.0);
  for (int i = 0; i < 3; ++i) front[i] = 10.0;
  // Half the total (15) lies as far from 10 (after item 0) as from 20 (after item 1): the lower.
  CHECK(ContiguousShares::balanced(front.data(), 12, 2) == std::vector<int>{0, 1, 12});
  front[2] = 20.0;  // half of 40 is the sum after item 1
  CHECK(ContiguousShares::balanced(front.data(), 12, 2) == std::vector<int>{0, 2, 12});
  // More threads than items: some shares are empty, the bounds never decrease.
  const std::vector<double> two = {1.0, 1.0};
  const std::vector<int> b = ContiguousShares::balanced(two.data(), 2, 4);
  CHECK(b.front() == 0);
  CHECK(b.back() == 2);
  for (size_t t = 1; t < b.size(); ++t) CHECK(b[t] >= b[t - 1]);
  CHECK(ContiguousShares::balanced(nullptr, 0, 2) == std::vector<int>{0, 0, 0});
}

TEST_CASE("contiguous shares: move only where the largest share gains more than the margin", "[schedule]") {
  ContiguousShares shares;
  std::vector<double> cost(10, 1.0);
  shares.cut(cost.data(), 10, 2);
  REQUIRE(shares.bounds == std::vector<int>{0, 5, 10});
  cost[0] = 1.05;  // the best cut is the same: nothing moves
  CHECK(!shares.rebalance(cost.data(), 0.02));
  cost.assign(10, 1.0);
  cost[0] = cost[1] = 1.5;  // 6 | 5: moving one item gives 5 | 6, the largest 6 either way
  CHECK(!shares.rebalance(cost.data(), 0.02));
  CHECK(shares.bounds == std::vector<int>{0, 5, 10});
  cost[0] = cost[1] = 3.0;  // 10 | 5 against 8 | 7 (cut after item 3): gains 2 of a mean share of 7.5
  CHECK(shares.rebalance(cost.data(), 0.02));
  CHECK(shares.bounds == std::vector<int>{0, 3, 10});
  CHECK(!shares.rebalance(cost.data(), 0.5));  // unchanged costs: already balanced
}

TEST_CASE("sweep schedule: every slab of every color once, on its domain's thread, edges last", "[schedule]") {
  for (int periodic = 0; periodic < 2; ++periodic)
    for (int nslabs : {1, 2, 5, 13, 40})
      for (int threads : {1, 2, 3}) {
        INFO(nslabs << " slabs, " << threads << " threads" << (periodic ? ", periodic" : ", open"));
        const SlabColoring coloring = color_slabs(nslabs, periodic != 0);
        auto order = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), coloring.slabs);
        std::vector<int> cell_start(nslabs + 1);
        for (int s = 0; s <= nslabs; ++s) cell_start[s] = 10 * s;
        SweepSchedule schedule;
        schedule.prepare(cell_start.data(), 1, coloring.offsets, order.data(), periodic != 0, threads, 7);
        // Measured costs heavy at the start: the domains move towards it, step after step.
        const std::vector<int> before = schedule.domains.bounds;
        for (int sweep = 0; sweep < 4 * SweepSchedule::kMeasureEvery; ++sweep) {
          schedule.prepare(cell_start.data(), 1, coloring.offsets, order.data(), periodic != 0, threads, 7);
          for (int s = 0; s < nslabs; ++s) schedule.slab_ticks[s] = s < nslabs / 4 ? 10.0 : 1.0;
          for (int t = 0; t < threads; ++t)
            schedule.run_ticks[t * SweepSchedule::kStride] = schedule.runs.end(t) - schedule.runs.begin(t);
          schedule.finish(coloring.offsets, order.data());
        }
        if (threads == 2 && nslabs >= 13) CHECK(schedule.domains.bounds[1] < before[1]);
        std::vector<int> seen(nslabs, 0);
        for (int t = 0; t < threads; ++t)
          for (int c = 0; c < coloring.colors(); ++c) {
            const int k = t * coloring.colors() + c;
            REQUIRE(schedule.first[k] <= schedule.boundary[k]);
            REQUIRE(schedule.boundary[k] <= schedule.first[k + 1]);
            for (int q = schedule.first[k]; q < schedule.first[k + 1]; ++q) {
              const int s = schedule.plan[q];
              ++seen[s];
              CHECK(schedule.owner[s] == t);
              CHECK(schedule.near_other_domain(s, t) == (q >= schedule.boundary[k]));
              bool of_color = false;
              for (int p = coloring.offsets[c]; p < coloring.offsets[c + 1]; ++p) of_color |= order(p) == s;
              CHECK(of_color);
            }
          }
        for (int s = 0; s < nslabs; ++s) CHECK(seen[s] == 1);
        // The runs of the pass after the colors cover its items once, in order.
        REQUIRE(schedule.runs.bounds.front() == 0);
        REQUIRE(schedule.runs.bounds.back() == 7);
        // Fewer items (particles removed): the runs scale to the new count.
        schedule.prepare(cell_start.data(), 1, coloring.offsets, order.data(), periodic != 0, threads, 3);
        CHECK(schedule.runs.bounds.back() == 3);
        for (int t = 0; t < threads; ++t) CHECK(schedule.runs.begin(t) <= schedule.runs.end(t));
      }
}

// A thread taken off its CPU in mid-slab (a VM's host does that for a millisecond or more) makes one
// slab's measurement hundreds of times its cost; the cut must not hand that thread nothing else.
TEST_CASE("sweep schedule: one slab measured far too long moves the domains little", "[schedule]") {
  const int nslabs = 40;
  const SlabColoring coloring = color_slabs(nslabs, true);
  auto order = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), coloring.slabs);
  std::vector<int> cell_start(nslabs + 1);
  for (int s = 0; s <= nslabs; ++s) cell_start[s] = 10 * s;
  SweepSchedule schedule;
  auto sweep_with = [&](double spike) {
    for (int k = 0; k < SweepSchedule::kMeasureEvery; ++k) {
      schedule.prepare(cell_start.data(), 1, coloring.offsets, order.data(), true, 2, 0);
      for (int s = 0; s < nslabs; ++s) schedule.slab_ticks[s] = s == 5 ? spike : 100.0;
      schedule.finish(coloring.offsets, order.data());
    }
  };
  for (int k = 0; k < 4; ++k) sweep_with(100.0);  // even costs: the cut at the middle
  REQUIRE(schedule.domains.bounds[1] == 20);
  sweep_with(100.0 * 1000);  // slab 5: a millisecond where it takes a microsecond
  // Counted as at most twice its cost, the spike moves the cut by a slab at most, not to slab 6.
  CHECK(schedule.domains.bounds[1] >= 19);
  for (int k = 0; k < 4; ++k) sweep_with(100.0);
  CHECK(schedule.domains.bounds[1] >= 19);
  CHECK(schedule.domains.bounds[1] <= 21);
}
