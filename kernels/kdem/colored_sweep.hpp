#pragma once
// The schedule of the colored pair sweeps (pair_forces_colored.hpp, pair_forces_batched.hpp):
// color after color, the slabs of one color in parallel, handed out dynamically (slabs differ in
// work), and each slab's particles serially in the cell order of the last neighbour build. Which
// slab runs on which thread never changes a result: slabs of one color share no particle.
//
// On a host backend all colors run in one parallel region: one team of all the host threads. On the
// 2-core development machine three empty dynamic regions (a RangePolicy each) cost 11-12 us, one
// team region with three colors about 4 us; at 3,000 particles (the CPU hopper) a step's sweep
// takes 50-100 us (docs/performance.md). Each thread keeps a domain of slabs, cut by measured cost,
// with no barrier between the colors (TeamOfDomains, sweep_schedule.hpp). Before, each color's slabs
// were shared out anew, with a team barrier between colors and a thread done early taking the
// others' last slabs, whose lines then came from the other core: a CPU hopper step took 94.5 us
// against 79.0 us so, and 10 steps of the 60k bed 1-6 % longer (docs/performance.md). On a device
// backend, and where the host has more threads than one team may hold, each color is a parallel
// region of its own.
#include <atomic>
#include <thread>
#include <type_traits>

#include "kdem/cell_list.hpp"
#include "kdem/slab_coloring.hpp"
#include "kdem/sweep_schedule.hpp"

namespace kdem {

namespace colored_sweep_detail {

// The team's barrier before the pass after the colors (it was the barrier between the colors, of
// which the measurements below speak; the waits at a domain's edge spin alike). Kokkos's
// team_barrier yields after a few spins and then sleeps; with another process busy on one of the
// cores, a thread that gave its core away likely came back a scheduler tick later, and 10 steps of the 3,000-particle bed took 14 times as long as with a
// region per color. This one spins (as libgomp's barrier at the end of a region does) and yields
// only after 2^16 spins (not timed). With more threads than the machine has CPUs, though, a
// spinning thread holds the CPU that the thread it waits for needs: there (as libgomp does too) it
// yields after 2^8 spins. 10 steps of the 3,000-particle bed with 3 or 4 threads on the 2-core
// development machine took 6.2-6.4 ms per step with the long spin, 0.24-0.28 ms with the short one,
// and 0.12 ms with 2 threads (docs/performance.md). Host memory, host threads only.
struct SpinBarrier {
  alignas(64) std::atomic<int> arrived{0};
  alignas(64) std::atomic<int> generation{0};
  int threads = 1;
  long spins_before_yield = 1L << 16;

  // The spin for `threads` threads on this machine. The CPU count is read once per process: glibc
  // reads it from /sys/devices/system/cpu/online at each call, and read at each sweep that took 3 %
  // of a CPU hopper replica's samples, on the thread that runs the step's serial parts while the
  // others wait (docs/performance.md).
  void set_threads(int n) {
    threads = n;
    static const unsigned cpus = std::thread::hardware_concurrency();  // 0: unknown
    spins_before_yield = cpus > 0 && static_cast<unsigned>(n) > cpus ? 1L << 8 : 1L << 16;
  }

  void wait() {
    const int gen = generation.load(std::memory_order_acquire);
    if (arrived.fetch_add(1, std::memory_order_acq_rel) == threads - 1) {
      arrived.store(0, std::memory_order_relaxed);
      generation.store(gen + 1, std::memory_order_release);
      return;
    }
    for (long spins = 0; generation.load(std::memory_order_acquire) == gen; ++spins) {
      if (spins > spins_before_yield) std::this_thread::yield();
      spin_pause();
    }
  }
};

// No pass after the colors (for_each_slab_by_color).
struct NoPassAfter {
  KOKKOS_INLINE_FUNCTION int count() const { return 0; }
  KOKKOS_INLINE_FUNCTION double operator()(int, double running_max) const { return running_max; }
};

// The colors of `coloring` in one team of host threads, each on a domain of consecutive slabs that
// stays its own from sweep to sweep, without barriers between the colors (sweep_schedule.hpp); then
// the pass after the colors, each thread on its run of the items, once every slab is swept. A thread
// that finishes a color early goes on with the inside of its domain while the others finish theirs;
// it waits only at its domain's edge, and the domains are cut so that the threads' sweeps take about
// as long.
template <class SlabSweep, class PassAfter>
struct TeamOfDomains {
  using Policy = Kokkos::TeamPolicy<ExecSpace>;
  using Member = typename Policy::member_type;
  static constexpr int kStride = SweepSchedule::kStride;
  static constexpr int kMaxThreads = 64;  // the caller keeps `maxima` on its stack

  const int* cell_start;  // host memory, as all of the below
  int per_slab;
  SweepSchedule* schedule;
  SlabSweep sweep;
  PassAfter after;
  double* maxima;  // each thread's largest result of `after`, kStride apart
  SpinBarrier* barrier;
  bool measure;

  void sweep_slab(int s) const {
    const int begin = cell_start[s * per_slab], end = cell_start[(s + 1) * per_slab];
    if (!measure) {
      sweep(begin, end);
      return;
    }
    const unsigned long long t0 = schedule_ticks();
    sweep(begin, end);
    schedule->slab_ticks[s] = static_cast<double>(schedule_ticks() - t0);
  }

  // Until every other thread whose domain lies within two slabs of s has swept `colors` colors.
  void wait_near(int s, int t, int colors) const {
    for (int d = -2; d <= 2; ++d) {
      const int q = schedule->neighbour_slab(s, d);
      if (q < 0) continue;
      const int u = schedule->owner[q];
      if (u != t) schedule->progress[u].wait_for(colors, barrier->spins_before_yield);
    }
  }

  void operator()(const Member& m) const {
    const int t = m.team_rank();
    const int colors = schedule->colors;
    const int* plan = schedule->plan.data();
    const int* first = schedule->first.data();
    const int* boundary = schedule->boundary.data();
    for (int c = 0; c < colors; ++c) {
      const int k = t * colors + c;
      for (int q = first[k]; q < boundary[k]; ++q) sweep_slab(plan[q]);
      for (int q = boundary[k]; q < first[k + 1]; ++q) {
        if (c > 0) wait_near(plan[q], t, c);
        sweep_slab(plan[q]);
      }
      schedule->progress[t].colors_done.store(c + 1, std::memory_order_release);
    }
    if (after.count() == 0) return;
    barrier->wait();  // every slab is swept
    const unsigned long long t0 = measure ? schedule_ticks() : 0;
    double running_max = 0.0;
    for (int b = schedule->runs.begin(t); b < schedule->runs.end(t); ++b) running_max = after(b, running_max);
    maxima[t * kStride] = running_max;
    if (measure) schedule->run_ticks[t * kStride] = static_cast<double>(schedule_ticks() - t0);
  }
};

}  // namespace colored_sweep_detail

// Calls sweep(begin, end) once for every slab, where [begin, end) are the slab's positions in
// cells.sorted (its particles are cells.sorted(s) for s in that range, in that order); then, once
// every slab is swept, after(b, running_max) for every b in [0, after.count()), in any order and on
// any thread. Returns the largest of 0 and the values after() returned (each call gets the largest
// so far of its thread). On a host backend the pass after the colors runs in the colors' parallel
// region, which saves one region per step where the seam of two steps follows the sweep
// (Simulation::run).
template <class SlabSweep, class PassAfter>
double for_each_slab_by_color_then(const char* label, const CellList& cells, const SlabColoring& coloring,
                                   const SlabSweep& sweep, const PassAfter& after) {
  auto cell_start = cells.cell_start;
  auto slabs = coloring.slabs;
  const int per_slab = cells.grid.cells_per_slab();
  if constexpr (std::is_same<ExecSpace, Kokkos::DefaultHostExecutionSpace>::value) {
    using Team = colored_sweep_detail::TeamOfDomains<SlabSweep, PassAfter>;
    const int threads = static_cast<int>(ExecSpace().concurrency());
    const typename Team::Policy probe(1, 1);
    SweepSchedule& schedule = *coloring.schedule;
    const int* slabs_h = slabs.data();  // host memory
    if (threads <= Team::kMaxThreads) {
      schedule.prepare(cell_start.data(), per_slab, coloring.offsets, slabs_h, coloring.periodic, threads,
                       after.count());
      double maxima[Team::kStride * Team::kMaxThreads];
      colored_sweep_detail::SpinBarrier barrier;
      barrier.set_threads(threads);
      const Team team{cell_start.data(), per_slab, &schedule, sweep, after, maxima, &barrier, schedule.measuring()};
      if (threads <= probe.team_size_max(team, Kokkos::ParallelForTag())) {
        Kokkos::parallel_for(label, typename Team::Policy(1, threads), team);
        schedule.finish(coloring.offsets, slabs_h);
        double result = 0.0;
        for (int t = 0; t < threads && after.count() > 0; ++t) {
          const double m = maxima[t * Team::kStride];
          result = m > result ? m : result;
        }
        return result;
      }
    }
  }
  for (int color = 0; color < coloring.colors(); ++color) {
    Kokkos::parallel_for(
        label,
        Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>(coloring.offsets[color],
                                                                          coloring.offsets[color + 1]),
        KOKKOS_LAMBDA(int q) {
          const int slab = slabs(q);
          sweep(cell_start(slab * per_slab), cell_start((slab + 1) * per_slab));
        });
  }
  double result = 0.0;
  if (after.count() > 0) {
    Kokkos::parallel_reduce(
        label, Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>(0, after.count()),
        KOKKOS_LAMBDA(int b, double& local_max) { local_max = after(b, local_max); }, Kokkos::Max<double>(result));
    result = result > 0.0 ? result : 0.0;
  }
  return result;
}

template <class SlabSweep>
void for_each_slab_by_color(const char* label, const CellList& cells, const SlabColoring& coloring,
                            const SlabSweep& sweep) {
  for_each_slab_by_color_then(label, cells, coloring, sweep, colored_sweep_detail::NoPassAfter{});
}

}  // namespace kdem
