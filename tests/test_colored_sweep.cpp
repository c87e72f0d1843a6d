// The schedule of the colored pair sweeps (kernels/kdem/colored_sweep.hpp): every slab swept once,
// and of two slabs up to two apart (around the ring where periodic), the one of the earlier color
// done before the other starts (the two properties that make the sweep free of races and its sums
// ordered by color). ctest runs this with 1 and with 2 threads; with more than one, the slabs' uneven
// work makes threads finish their colors at different times, and the schedule moves its domains
// from sweep to sweep (sweep_schedule.hpp); the pass after the colors (the seam of two steps in
// Simulation::run) must start only once every slab is done, and its result is the largest over all
// threads.
#include <algorithm>
#include <thread>
#include <catch2/catch.hpp>
#include <vector>

#include "kdem/colored_sweep.hpp"

using namespace kdem;

namespace {

// A cell list of `sizes.size()` slabs of one cell each, slab s holding sizes[s] particles.
CellList slabs_of_sizes(const std::vector<int>& sizes) {
  CellList cells;
  cells.grid.n[2] = static_cast<int>(sizes.size());  // the slowest axis: one cell per slab
  cells.grid.order[0] = 0, cells.grid.order[1] = 1, cells.grid.order[2] = 2;
  cells.cell_start = IntView("cell_start", sizes.size() + 1);
  auto start = Kokkos::create_mirror_view(cells.cell_start);
  start(0) = 0;
  for (size_t s = 0; s < sizes.size(); ++s) start(s + 1) = start(s) + sizes[s];
  Kokkos::deep_copy(cells.cell_start, start);
  return cells;
}

}  // namespace

TEST_CASE("the colored schedule sweeps every slab once, slabs near each other in color order", "[neighbor]") {
  for (int periodic = 0; periodic < 2; ++periodic)
    for (int nslabs : {1, 2, 3, 4, 7, 13, 40, 63}) {
      INFO(nslabs << " slabs, " << (periodic ? "periodic" : "open"));
      std::vector<int> sizes(nslabs);
      for (int s = 0; s < nslabs; ++s) sizes[s] = 1 + (7 * s) % 5;  // every slab holds a particle
      const CellList cells = slabs_of_sizes(sizes);
      const SlabColoring coloring = color_slabs(nslabs, periodic != 0);
      auto start = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cells.cell_start);
      auto order = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), coloring.slabs);
      std::vector<int> color_of(nslabs, -1);
      for (int c = 0; c < coloring.colors(); ++c)
        for (int q = coloring.offsets[c]; q < coloring.offsets[c + 1]; ++q) color_of[order(q)] = c;
      // slab_at(begin): the slab whose particles start at `begin` (the slabs are not empty).
      IntView slab_at("slab_at", start(nslabs));
      auto slab_at_h = Kokkos::create_mirror_view(slab_at);
      for (int s = 0; s < nslabs; ++s) slab_at_h(start(s)) = s;
      Kokkos::deep_copy(slab_at, slab_at_h);

      // Sweeps enough for the schedule to measure and move its domains several times; the slabs'
      // work changes from sweep to sweep (heavy at one end, then at the other), so that they do move.
      for (int sweep = 0; sweep < 3 * SweepSchedule::kMeasureEvery + 2; ++sweep) {
        INFO("sweep " << sweep);
        IntView visits("visits", nslabs), began("began", nslabs), ended("ended", nslabs);
        Kokkos::View<int, MemSpace> clock("clock");
        Kokkos::View<double*, MemSpace> sink("sink", nslabs);
        const int heavy_end = (sweep / SweepSchedule::kMeasureEvery) % 2;
        for_each_slab_by_color("test", cells, coloring, KOKKOS_LAMBDA(int begin, int end) {
          const int s = slab_at(begin);
          Kokkos::atomic_add(&visits(s), 1);
          began(s) = Kokkos::atomic_fetch_add(&clock(), 1);
          // Uneven work: (end - begin) x up to 40,000 steps of a chain the compiler cannot drop.
          const int weight = heavy_end == 0 ? nslabs - s : s + 1;
          double w = 1.0;
          for (int k = 0; k < (end - begin) * 40000 * weight / nslabs; ++k) w = w * 0.999999 + 1e-9;
          sink(s) = w;
          ended(s) = Kokkos::atomic_fetch_add(&clock(), 1);
        });
        Kokkos::fence();
        auto visits_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), visits);
        auto began_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), began);
        auto ended_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ended);
        for (int s = 0; s < nslabs; ++s) REQUIRE(visits_h(s) == 1);
        for (int s = 0; s < nslabs; ++s)
          for (int d = -2; d <= 2; ++d) {
            int q = s + d;
            if (q < 0 || q >= nslabs) {
              if (!periodic) continue;
              q = ((q % nslabs) + nslabs) % nslabs;
            }
            if (color_of[q] >= color_of[s]) continue;
            INFO("slab " << q << " (color " << color_of[q] << ") before slab " << s << " (color " << color_of[s] << ")");
            REQUIRE(ended_h(q) < began_h(s));
          }
      }
    }
}

namespace {

// A pass after the colors: block b stamps the clock when it starts and returns 1.5 ((b + shift) mod
// blocks), so that the largest comes from the block at blocks - 1 - shift.
struct StampingPass {
  IntView visits, began;
  Kokkos::View<int, MemSpace> clock;
  int blocks, shift;
  KOKKOS_INLINE_FUNCTION int count() const { return blocks; }
  KOKKOS_INLINE_FUNCTION double operator()(int b, double running_max) const {
    Kokkos::atomic_add(&visits(b), 1);
    began(b) = Kokkos::atomic_fetch_add(&clock(), 1);
    const double value = 1.5 * ((b + shift) % blocks);
    return value > running_max ? value : running_max;
  }
};

}  // namespace

TEST_CASE("the pass after the colors runs every block once, after every slab, and returns the largest result",
          "[neighbor]") {
  for (int nslabs : {1, 5, 13, 40})
    for (int blocks : {0, 1, 3, 37})
      for (int shift : {0, blocks / 2}) {  // the largest from the last block, or from the middle
        std::vector<int> sizes(nslabs);
        for (int s = 0; s < nslabs; ++s) sizes[s] = 1 + (3 * s) % 4;
        const CellList cells = slabs_of_sizes(sizes);
        const SlabColoring coloring = color_slabs(nslabs, true);
        // Sweeps enough for the schedule to measure and cut the pass's runs again.
        for (int sweep = 0; sweep < 2 * SweepSchedule::kMeasureEvery + 2; ++sweep) {
          INFO(nslabs << " slabs, " << blocks << " blocks, the largest from block " << blocks - 1 - shift << ", sweep "
                      << sweep);
          Kokkos::View<int, MemSpace> clock("clock");
          auto start = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cells.cell_start);
          IntView slab_end("slab_end", start(nslabs));  // the clock when each slab ended, at its first particle
          Kokkos::View<double*, MemSpace> sink("sink", nslabs);
          const StampingPass pass{IntView("visits", blocks), IntView("began", blocks), clock, blocks, shift};
          const double result = for_each_slab_by_color_then("test", cells, coloring, KOKKOS_LAMBDA(int begin, int end) {
            double w = 1.0;
            for (int k = 0; k < (end - begin) * 20000; ++k) w = w * 0.999999 + 1e-9;
            sink(begin % nslabs) = w;
            slab_end(begin) = Kokkos::atomic_fetch_add(&clock(), 1);
          }, pass);
          Kokkos::fence();
          REQUIRE(result == (blocks > 0 ? 1.5 * (blocks - 1) : 0.0));
          auto visits = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), pass.visits);
          auto began = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), pass.began);
          auto ended = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), slab_end);
          int last_slab = -1;
          for (int s = 0; s < nslabs; ++s) last_slab = std::max(last_slab, ended(start(s)));
          for (int b = 0; b < blocks; ++b) {
            REQUIRE(visits(b) == 1);
            REQUIRE(began(b) > last_slab);
          }
        }
      }
}

TEST_CASE("the colors' barrier spins long, and yields soon only with more threads than CPUs", "[neighbor]") {
  const unsigned cpus = std::thread::hardware_concurrency();
  if (cpus == 0) {
    WARN("the machine does not say how many CPUs it has: the barrier keeps the long spin, untested here");
    return;
  }
  colored_sweep_detail::SpinBarrier barrier;
  barrier.set_threads(static_cast<int>(cpus));
  CHECK(barrier.threads == static_cast<int>(cpus));
  CHECK(barrier.spins_before_yield == (1L << 16));
  barrier.set_threads(static_cast<int>(cpus) + 1);
  CHECK(barrier.spins_before_yield == (1L << 8));
  barrier.set_threads(1);
  CHECK(barrier.spins_before_yield == (1L << 16));
}

TEST_CASE("the colored schedule with no slabs yet (before the first neighbour build) sweeps nothing", "[neighbor]") {
  const CellList cells = slabs_of_sizes({});
  const SlabColoring none;  // as a Simulation holds before its first build
  Kokkos::View<int, MemSpace> calls("calls");
  for (int sweep = 0; sweep < 2; ++sweep)
    for_each_slab_by_color("test", cells, none, KOKKOS_LAMBDA(int, int) { Kokkos::atomic_add(&calls(), 1); });
  Kokkos::fence();
  auto calls_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), calls);
  CHECK(calls_h() == 0);
}
