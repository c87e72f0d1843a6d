#pragma once
// The colored sweep's schedule over host threads (colored_sweep.hpp, TeamOfDomains), kept from one
// sweep to the next with the slab coloring it serves. Each thread holds a fixed domain of
// consecutive slabs, and a fixed run of the items of the pass after the colors (the seam of two
// steps), so that its particles stay in its core's cache step after step. The domains and runs are
// cut anew only where what the last sweeps measured shows them uneven (contiguous_shares.hpp).
//
// Within a color a thread sweeps the slabs of its domain that lie three or more slabs from any other
// domain first; a slab nearer (a boundary slab) waits until each domain within two slabs of it has
// swept every earlier color. Slabs up to two apart are the only ones whose writes can meet (a
// slab's sweep writes its own particles and those of the slabs beside it), and any two of them have
// different colors, so every particle still gets its forces in color order, whatever the threads'
// timing: the same bits as color after color with a barrier between. Host memory, host threads.
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "kdem/contiguous_shares.hpp"

namespace kdem {

// A pause between two spins of a wait (SpinBarrier, SweepSchedule::Progress): on x86 it lets the
// core's other hyperthread run and saves power; elsewhere nothing.
inline void spin_pause() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(__CUDA_ARCH__)
  __builtin_ia32_pause();
#endif
}

// A cheap clock for the schedule's measurements (units differ between machines; only ratios are
// used): the time-stamp counter on x86, 14 ns a read on the development VM against 32 ns for
// steady_clock.
inline unsigned long long schedule_ticks() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(__CUDA_ARCH__)
  return __builtin_ia32_rdtsc();
#else
  return static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
}

struct SweepSchedule {
  // Sweeps measure one in kMeasureEvery: reading the clock around each slab would cost about 1 % of
  // a CPU hopper step at every sweep (an estimate: 50 slabs, 14 ns a read, 80 us a step), while the
  // costs change slowly (the flow, the neighbour rebuilds).
  static constexpr int kMeasureEvery = 8;
  // A cut moves where it lowers the largest share's estimated cost by more than this fraction of the
  // mean share's (contiguous_shares.hpp): a slab of the CPU hopper holds 3-5 % of a thread's sweep.
  static constexpr double kMoveMargin = 0.02;
  // Weight of the newest measurement in the smoothed costs.
  static constexpr double kSmoothing = 0.5;
  // A measurement counts as at most this many times the larger of the smoothed cost and the mean
  // one: a thread that the VM's host takes off its CPU for a millisecond in mid-slab would otherwise
  // make that slab look hundreds of times its cost, and the cut would hand the thread nothing else
  // for dozens of steps. A cost that really grows (particles flowing into an empty slab) is still
  // followed, a doubling per measurement at least.
  static constexpr double kMaxRise = 2.0;
  static constexpr int kStride = 8;  // doubles between two threads' entries: a cache line each

  // A thread's progress through the colors, in a cache line of its own.
  struct alignas(64) Progress {
    std::atomic<int> colors_done{0};
    // Spins (as SpinBarrier does, yielding after a while) until the thread has swept `colors`.
    void wait_for(int colors, long spins_before_yield) const {
      for (long spins = 0; colors_done.load(std::memory_order_acquire) < colors; ++spins) {
        if (spins > spins_before_yield) std::this_thread::yield();
        spin_pause();
      }
    }
  };

  // What the domains were cut for; a sweep with any other cuts afresh.
  int threads = 0, nslabs = 0, colors = 0, per_slab = 0;
  bool periodic = false;
  long sweeps = 0;

  ContiguousShares domains;        // over the slabs, in slab order
  std::vector<int> owner;          // the thread of each slab
  std::vector<double> slab_cost;   // smoothed clock ticks per slab
  std::vector<double> slab_ticks;  // a measured sweep's, each slab's written by its thread
  bool slab_costs_measured = false;
  // Thread t's slabs of color c are plan[first[k], first[k + 1]) with k = t * colors + c, those at
  // [boundary[k], first[k + 1]) the boundary slabs.
  std::vector<int> plan, first, boundary;

  ContiguousShares runs;           // over the items of the pass after the colors
  std::vector<double> item_ticks;  // per item, the smoothed ticks of its thread's run per item
  std::vector<double> run_ticks;   // a measured sweep's, per thread (kStride apart)
  bool run_costs_measured = false;
  std::unique_ptr<Progress[]> progress;

  bool measuring() const { return sweeps % kMeasureEvery == 0; }

  // Ready for a sweep of the slabs of `coloring` (cell_start: host memory) by `threads` threads,
  // with `items` items in the pass after. Cuts afresh what no longer fits: the domains by the slabs'
  // particles (until the first measurement), the runs into equal counts.
  void prepare(const int* cell_start, int per_slab_, const std::vector<int>& offsets, const int* color_slabs,
               bool periodic_, int threads_, int items) {
    const int colors_ = offsets.empty() ? 0 : static_cast<int>(offsets.size()) - 1;  // none before a build
    const int nslabs_ = colors_ > 0 ? offsets[colors_] : 0;
    if (threads_ != threads || nslabs_ != nslabs || colors_ != colors || periodic_ != periodic ||
        per_slab_ != per_slab) {
      threads = threads_, nslabs = nslabs_, colors = colors_, periodic = periodic_, per_slab = per_slab_;
      slab_cost.assign(nslabs, 0.0);
      slab_ticks.assign(nslabs, 0.0);
      for (int s = 0; s < nslabs; ++s)
        slab_cost[s] = 1.0 + cell_start[(s + 1) * per_slab] - cell_start[s * per_slab];
      slab_costs_measured = false;
      domains.cut(slab_cost.data(), nslabs, threads);
      progress.reset(new Progress[threads]);
      run_ticks.assign(static_cast<size_t>(threads) * kStride, 0.0);
      runs.bounds.clear();
      plan_domains(offsets, color_slabs);
    }
    if (runs.threads() != threads) {
      item_ticks.assign(items, 1.0);
      run_costs_measured = false;
      runs.cut(item_ticks.data(), items, threads);
    } else if (runs.items() != items) {
      // Particles came or went (a hopper's outlet): the runs and the costs scaled to the new count,
      // which keeps what was learnt.
      const int old_items = runs.items();
      std::vector<double> scaled(items, 1.0);
      for (int i = 0; i < items && old_items > 0; ++i)
        scaled[i] = item_ticks[static_cast<long>(i) * old_items / items];
      item_ticks = std::move(scaled);
      for (int t = 1; t < threads; ++t)
        runs.bounds[t] = old_items > 0 ? static_cast<int>(static_cast<long>(runs.bounds[t]) * items / old_items)
                                       : static_cast<int>(static_cast<long>(items) * t / threads);
      runs.bounds[threads] = items;
    }
    for (int t = 0; t < threads; ++t) progress[t].colors_done.store(0, std::memory_order_relaxed);
  }

  // After the sweep: from a measured sweep's ticks, the smoothed costs, and the cuts moved where
  // they are uneven.
  void finish(const std::vector<int>& offsets, const int* color_slabs) {
    const bool measured = measuring();
    ++sweeps;
    if (!measured) return;
    const double slab_mean = mean(slab_cost);
    for (int s = 0; s < nslabs; ++s)
      slab_cost[s] = slab_costs_measured ? smoothed(slab_cost[s], slab_ticks[s], slab_mean) : slab_ticks[s];
    slab_costs_measured = true;
    if (domains.rebalance(slab_cost.data(), kMoveMargin)) plan_domains(offsets, color_slabs);
    const int items = runs.items();
    if (items == 0) return;
    // A run's items share its measured ticks evenly; an empty run's thread keeps its last estimate.
    const double item_mean = mean(item_ticks);
    for (int t = 0; t < threads; ++t) {
      const int b = runs.begin(t), e = runs.end(t);
      if (e <= b) continue;
      const double per_item = run_ticks[t * kStride] / (e - b);
      for (int i = b; i < e; ++i)
        item_ticks[i] = run_costs_measured ? smoothed(item_ticks[i], per_item, item_mean) : per_item;
    }
    run_costs_measured = true;
    runs.rebalance(item_ticks.data(), kMoveMargin);
  }

  // The smoothed cost after a measurement, capped (kMaxRise) against the cost so far and the mean.
  static double smoothed(double cost, double measured, double mean_cost) {
    const double cap = kMaxRise * (cost > mean_cost ? cost : mean_cost);
    return cost + kSmoothing * ((measured < cap ? measured : cap) - cost);
  }

  static double mean(const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) sum += x;
    return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
  }

  // Whether slab s (of thread t) lies within two slabs of another thread's.
  bool near_other_domain(int s, int t) const {
    for (int d = -2; d <= 2; ++d) {
      const int q = neighbour_slab(s, d);
      if (q >= 0 && owner[q] != t) return true;
    }
    return false;
  }

  // The slab d slabs from s (around the ring where periodic); -1 past the end of an open axis.
  int neighbour_slab(int s, int d) const {
    const int q = s + d;
    if (q >= 0 && q < nslabs) return q;
    if (!periodic) return -1;
    return ((q % nslabs) + nslabs) % nslabs;
  }

 private:
  void plan_domains(const std::vector<int>& offsets, const int* color_slabs) {
    owner.assign(nslabs, 0);
    for (int t = 0; t < threads; ++t)
      for (int s = domains.begin(t); s < domains.end(t); ++s) owner[s] = t;
    plan.clear();
    first.assign(static_cast<size_t>(threads) * colors + 1, 0);
    boundary.assign(static_cast<size_t>(threads) * colors, 0);
    for (int t = 0; t < threads; ++t)
      for (int c = 0; c < colors; ++c) {
        const int k = t * colors + c;
        first[k] = static_cast<int>(plan.size());
        for (int pass = 0; pass < 2; ++pass) {  // the interior slabs, then the boundary ones
          if (pass == 1) boundary[k] = static_cast<int>(plan.size());
          for (int q = offsets[c]; q < offsets[c + 1]; ++q) {
            const int s = color_slabs[q];
            if (owner[s] == t && near_other_domain(s, t) == (pass == 1)) plan.push_back(s);
          }
        }
      }
    first[static_cast<size_t>(threads) * colors] = static_cast<int>(plan.size());
  }
};

}  // namespace kdem
