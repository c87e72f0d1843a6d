#pragma once
// The schedule of the colored pair sweeps (pair_forces_colored.hpp, pair_forces_batched.hpp):
// color after color, the slabs of one color in parallel, handed out dynamically (slabs differ in
// work), and each slab's particles serially in the cell order of the last neighbour build. Which
// slab runs on which thread never changes a result: slabs of one color share no particle.
//
// On a host backend all colors run in one parallel region: one team of all the host threads. On the
// 2-core development machine three empty dynamic regions (a RangePolicy each) cost 11-12 us, one
// team region with three colors about 4 us; at 3,000 particles (the CPU hopper) a step's sweep
// takes 50-100 us (docs/performance.md). In scenes of fewer than kStealMinParticles particles each
// thread keeps a domain of slabs, cut by measured cost, with no barrier between the colors
// (TeamOfDomains, sweep_schedule.hpp); in larger ones the slabs of a color are shared out anew at
// each color, with a team barrier between colors (TeamOfColors). On a device backend, and where the
// host has more threads than one team may hold, each color is a parallel region of its own.
#include <atomic>
#include <thread>
#include <type_traits>

#include "kdem/cell_list.hpp"
#include "kdem/slab_coloring.hpp"
#include "kdem/sweep_schedule.hpp"

namespace kdem {

namespace colored_sweep_detail {

// The team's barrier between colors. Kokkos's team_barrier yields after a few spins and then
// sleeps; with another process busy on one of the cores, a thread that gave its core away likely came back
// a scheduler tick later, and 10 steps of the 3,000-particle bed took 14 times as long as with a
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
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
      __builtin_ia32_pause();
#endif
    }
  }
};

// No pass after the colors (for_each_slab_by_color).
struct NoPassAfter {
  KOKKOS_INLINE_FUNCTION int count() const { return 0; }
  KOKKOS_INLINE_FUNCTION double operator()(int, double running_max) const { return running_max; }
  KOKKOS_INLINE_FUNCTION bool steal() const { return false; }
};

// The colors of `coloring` in one team of host threads (see above). Within a color each thread
// first takes the slabs of its own share (a run of the color's slabs, in order, holding about
// 1/threads of its particles) from the front, then those still left in the others' shares from the
// back. So a thread sweeps the same slabs step after step, which keeps their particles in its
// core's cache, and the seam's pass (integrate_joined.hpp), which also cuts the particles in order,
// finds them there. Handed out from one counter instead, the slabs moved between the cores from
// step to step: 10 steps of a settled 3,000-particle bed took 1.4 times as long (docs/performance.md).
template <class SlabSweep, class PassAfter>
struct TeamOfColors {
  using Policy = Kokkos::TeamPolicy<ExecSpace>;
  using Member = typename Policy::member_type;
  // Per color and thread, the slabs [lo, hi) of its share not yet taken, as hi << 32 | lo, in a
  // cache line of its own (kStride words).
  using Range = unsigned long long;
  using Ranges = Kokkos::View<Range*, typename ExecSpace::scratch_memory_space, Kokkos::MemoryUnmanaged>;
  static constexpr int kStride = 8;
  static constexpr int kMaxThreads = 64;  // the caller keeps `maxima` on its stack

  IntView cell_start, slabs;
  const int* offsets;  // coloring.offsets: host memory, read by host threads only
  int colors, per_slab;
  SlabSweep sweep;
  PassAfter after;
  double* maxima;  // each thread's largest result of `after`, kStride apart (host memory)
  SpinBarrier* barrier;

  // The shares of the colors and of the pass after them.
  static size_t scratch_bytes(int colors, int threads) {
    return Ranges::shmem_size(static_cast<size_t>(colors + 1) * threads * kStride);
  }

  KOKKOS_INLINE_FUNCTION static Range pack(int lo, int hi) {
    return (static_cast<Range>(static_cast<unsigned>(hi)) << 32) | static_cast<unsigned>(lo);
  }
  KOKKOS_INLINE_FUNCTION static int lo_of(Range r) { return static_cast<int>(r & 0xffffffffull); }
  KOKKOS_INLINE_FUNCTION static int hi_of(Range r) { return static_cast<int>(r >> 32); }

  // Takes the first (front) or last slab left in *range; -1 when none is.
  KOKKOS_INLINE_FUNCTION static int take(Range* range, bool front) {
    Range old = Kokkos::atomic_fetch_add(range, Range(0));
    for (;;) {
      const int lo = lo_of(old), hi = hi_of(old);
      if (lo >= hi) return -1;
      const Range want = front ? pack(lo + 1, hi) : pack(lo, hi - 1);
      const Range seen = Kokkos::atomic_compare_exchange(range, old, want);
      if (seen == old) return front ? lo : hi - 1;
      old = seen;
    }
  }

  long particles_of(int q) const {
    const int slab = slabs(q);
    return cell_start((slab + 1) * per_slab) - cell_start(slab * per_slab);
  }

  // Thread t's share of color c: a run of its slabs holding about 1/threads of its particles (the
  // run's first slab is the first whose particles before it reach t/threads of the color's).
  Range share(int c, int t, int threads) const {
    long total = 0;
    for (int q = offsets[c]; q < offsets[c + 1]; ++q) total += particles_of(q);
    int lo = offsets[c + 1], hi = offsets[c + 1];
    long before = 0;
    for (int q = offsets[c]; q < offsets[c + 1]; ++q) {
      if (lo == offsets[c + 1] && before * threads >= t * total) lo = q;
      if (before * threads >= (t + 1) * total) {
        hi = q;
        break;
      }
      before += particles_of(q);
    }
    if (t == threads - 1) hi = offsets[c + 1];
    if (hi < lo) hi = lo;
    return pack(lo, hi);
  }

  // Thread t's share of the pass after the colors: a run of about 1/threads of its items.
  static Range share_of_pass(int count, int t, int threads) {
    const long lo = static_cast<long>(count) * t / threads, hi = static_cast<long>(count) * (t + 1) / threads;
    return pack(static_cast<int>(lo), static_cast<int>(hi));
  }

  void operator()(const Member& m) const {
    const int t = m.team_rank(), threads = m.team_size();
    Ranges ranges(m.team_scratch(0), static_cast<size_t>(colors + 1) * threads * kStride);
    auto range = [&](int c, int u) { return &ranges((c * threads + u) * kStride); };
    for (int c = 0; c < colors; ++c) *range(c, t) = share(c, t, threads);  // each thread writes its own
    const int pass_items = after.count();
    *range(colors, t) = share_of_pass(pass_items, t, threads);
    barrier->wait();
    for (int c = 0; c < colors; ++c) {
      if (c > 0) barrier->wait();  // color c - 1 is swept and its writes are seen
      for (int k = 0; k < threads; ++k) {
        Range* r = range(c, (t + k) % threads);
        for (int q = take(r, k == 0); q >= 0; q = take(r, k == 0)) {
          const int slab = slabs(q);
          sweep(cell_start(slab * per_slab), cell_start((slab + 1) * per_slab));
        }
      }
    }
    if (pass_items == 0) return;
    barrier->wait();  // every slab is swept
    double running_max = 0.0;
    // Its own share, then (where `after` allows it) what is left of the others'.
    const int shares = after.steal() ? threads : 1;
    for (int k = 0; k < shares; ++k) {
      Range* r = range(colors, (t + k) % threads);
      for (int b = take(r, k == 0); b >= 0; b = take(r, k == 0)) running_max = after(b, running_max);
    }
    maxima[t * kStride] = running_max;
  }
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

  const int* cell_start;  // host memory, as all of the below
  int per_slab;
  SweepSchedule* schedule;
  const int* plan;
  const int* first;
  const int* boundary;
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
    if (!after.steal() && static_cast<int>(cells.sorted.extent(0)) < kStealMinParticles) {
      using Team = colored_sweep_detail::TeamOfDomains<SlabSweep, PassAfter>;
      const int threads = static_cast<int>(ExecSpace().concurrency());
      SweepSchedule& schedule = *coloring.schedule;
      const int* slabs_h = slabs.data();  // host memory
      schedule.prepare(cell_start.data(), per_slab, coloring.offsets, slabs_h, coloring.periodic, threads,
                       after.count());
      double maxima[Team::kStride * colored_sweep_detail::TeamOfColors<SlabSweep, PassAfter>::kMaxThreads];
      colored_sweep_detail::SpinBarrier barrier;
      barrier.set_threads(threads);
      const Team team{cell_start.data(), per_slab,       &schedule, schedule.plan.data(), schedule.first.data(),
                      schedule.boundary.data(), sweep, after,     maxima,     &barrier,  schedule.measuring()};
      const typename Team::Policy probe(1, 1);
      if (threads <= colored_sweep_detail::TeamOfColors<SlabSweep, PassAfter>::kMaxThreads &&
          threads <= probe.team_size_max(team, Kokkos::ParallelForTag())) {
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
    using Team = colored_sweep_detail::TeamOfColors<SlabSweep, PassAfter>;
    double maxima[Team::kMaxThreads * Team::kStride];
    const int colors = coloring.colors() > 0 ? coloring.colors() : 0;  // none before the first build
    const int threads = static_cast<int>(ExecSpace().concurrency());
    colored_sweep_detail::SpinBarrier barrier;
    barrier.set_threads(threads);
    const Team team{cell_start, slabs, coloring.offsets.data(), colors, per_slab, sweep, after, maxima, &barrier};
    const typename Team::Policy probe(1, 1);
    const size_t scratch = Team::scratch_bytes(colors, threads);
    if (threads <= Team::kMaxThreads && threads <= probe.team_size_max(team, Kokkos::ParallelForTag()) &&
        scratch <= static_cast<size_t>(Team::Policy::scratch_size_max(0))) {
      Kokkos::parallel_for(label, typename Team::Policy(1, threads).set_scratch_size(0, Kokkos::PerTeam(scratch)),
                           team);
      double result = 0.0;
      for (int t = 0; t < threads && after.count() > 0; ++t) {
        const double m = maxima[t * Team::kStride];
        result = m > result ? m : result;
      }
      return result;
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
