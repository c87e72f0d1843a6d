// Kernel microbenchmarks on the settled dense bed (settled_bed.hpp): each kernel of a step is called
// on its own, many times on the same state, with a fence around each call, and reported as
// seconds per call (median and best) and particle-steps per second. Also measures this machine's
// memory bandwidth with a STREAM-style triad, against which the kernels' bytes per particle-step
// (docs/performance.md) are read.
//
// The median of many short calls is far less sensitive to the slow drifts of a shared machine than
// one long run; kernels are interleaved round by round, so a drift hits them all alike.
#include <CLI/CLI.hpp>
#include <Kokkos_Timer.hpp>
#include <algorithm>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "kdem/contact_virial.hpp"
#include "kdem/health.hpp"
#include "kdem/integrate.hpp"
#include "kdem/kokkos_session.hpp"
#include "kdem/pair_forces.hpp"
#include "kdem/pair_forces_colored.hpp"
#include "kdem/polar_sampling.hpp"
#include "kdem/simulation.hpp"
#include "settled_bed.hpp"

using namespace kdem;

namespace {

struct Kernel {
  std::string name;
  std::string what;
  std::function<void()> call;
  std::vector<double> seconds;
  int steps = 1;  // steps per call: the figures printed are per step
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// a(i) = b(i) + s c(i) over arrays far larger than the caches: 3 x 8 bytes moved per element
// (write-allocate traffic not counted, as in STREAM). Returns the best of `reps` in GB/s.
double stream_triad_gbs(long n, int reps) {
  Kokkos::View<double*, MemSpace> a("triad_a", n), b("triad_b", n), c("triad_c", n);
  Kokkos::deep_copy(b, 1.0);
  Kokkos::deep_copy(c, 2.0);
  const double s = 3.0;
  double best = 0.0;
  for (int r = 0; r < reps; ++r) {
    Kokkos::fence();
    Kokkos::Timer t;
    Kokkos::parallel_for(
        "kdem::stream_triad", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(long i) { a(i) = b(i) + s * c(i); });
    Kokkos::fence();
    best = std::max(best, 3.0 * 8.0 * n / t.seconds() / 1e9);
  }
  return best;
}


}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kdem kernel microbenchmarks on the settled dense bed"};
  SettledBedOptions bed_options;
  int reps = 50, threads = 0, block = 4;
  double skin = 0.0;  // 0: the bed's own
  double contact_margin = -1.0;  // < 0: the engine's default
  std::vector<std::string> only;
  long stream_elements = 1L << 25;  // 3 x 256 MiB
  app.add_option("--particles", bed_options.target, "Approximate particles in the bed (tiles of the settled cell)");
  app.add_option("--cell-particles", bed_options.cell_count, "Particles in the periodic cell that is settled and tiled");
  app.add_option("--cell-width", bed_options.cell_width, "Width of the periodic cell in x and z [cm]");
  app.add_option("--settle-steps", bed_options.settle_steps, "Most steps to settle the cell");
  app.add_option("--cell-cache", bed_options.cell_cache,
                 "Settled cell file: read it if it exists (for the same cell options), else write it");
  app.add_option("--reps", reps, "Timed calls of each kernel")->check(CLI::PositiveNumber);
  app.add_option("--stream-elements", stream_elements, "Elements per STREAM triad array (0: skip the triad)");
  app.add_option("--block", block, "Calls in a row per kernel and round (the first is not timed)")
      ->check(CLI::Range(2, 1000));
  app.add_option("--only", only, "Run only these kernels (names as printed)");
  app.add_option("--threads", threads, "Threads (default: all)");
  app.add_option("--contact-margin", contact_margin,
                 "The engine's contact margin [cm] (EngineSettings::contact_margin; < 0: skin / 8, 0: no contact list)");
  app.add_option("--skin", skin,
                 "Verlet skin [cm] for the lists of the timed kernels (default: the bed's, 0.01); more skin lists "
                 "more pairs that do not touch")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  KokkosSession kokkos(threads);
  {
    SettledBed bed = make_settled_bed(bed_options);
    if (skin > 0.0) bed.settings.skin = skin;
    bed.settings.contact_margin = contact_margin;
    const int n = bed.particles.n;
    Simulation sim(bed.settings, to_device(bed.particles), bed.walls);
    sim.setup();
    sim.run(20);
    sim.rebuild_neighbors(false);  // cells and list current: every kernel below sees the same build
    const EngineSettings& s = sim.settings();
    const Particles& p = sim.particles();
    const NeighborList& list = sim.neighbor_list();
    const CellList& cells = sim.cell_list();
    // The engine colors the slabs only when it runs the colored sweep (not on a GPU, where the
    // default is the full list): the benchmark then makes the same coloring itself.
    const SlabColoring coloring =
        sim.pair_kernel() == PairKernel::colored
            ? sim.slab_coloring()
            : color_slabs(cells.grid.slabs(), s.box.periodic[cells.grid.slab_axis()]);

    WallView walls("bench_walls", sim.walls().size());
    {
      auto h = Kokkos::create_mirror_view(walls);
      for (size_t w = 0; w < sim.walls().size(); ++w) h(w) = sim.walls()[w];
      Kokkos::deep_copy(walls, h);
    }
    const int nwalls = static_cast<int>(sim.walls().size());
    WallCandidates candidates;
    find_wall_candidates(p, walls, nwalls, s.skin, candidates);
    const HistoryView& wall_history = sim.wall_history();

    // A list without history for the frictionless variant (same pairs).
    NeighborList list_frictionless;
    list_frictionless.skin = s.skin;
    build_neighbor_list(list_frictionless, p, s.box, cells, false);

    // Field sampling on an (r, theta) grid about the origin covering the bed, with bins of about a
    // hundred particles, as in the hopper's fields.
    VirialView virial("bench_virial", n);
    PolarGridSpec grid;
    grid.dr = 0.2;
    grid.nr = 60;
    grid.ntheta = 90;
    grid.dtheta = 0.5 * M_PI / grid.ntheta;
    grid.theta_min = 0.0;
    grid.y_min = 0.0;
    IntView bin("bench_bin", n);
    FieldRowView rows("bench_rows", n);
    BinSumView bin_sums("bench_bin_sums", grid.nr * grid.ntheta);
    BinSortScratch scratch;

    // The same bed as scenes that need less: what the engine skips, measured (a few hundred steps
    // of a frictionless or unsupported bed are as good a timing load as the settled one).
    EngineSettings frictionless_settings = bed.settings;
    frictionless_settings.contact.mu = 0.0;
    std::vector<PlaneWall> frictionless_walls = bed.walls;
    for (auto& w : frictionless_walls) w.contact.mu = 0.0;
    Simulation sim_frictionless(frictionless_settings, to_device(to_host(p)), frictionless_walls);
    sim_frictionless.setup();
    Simulation sim_no_walls(bed.settings, to_device(to_host(p)), {});
    sim_no_walls.setup();

    std::vector<Kernel> kernels;
    kernels.push_back({"step", "whole step (Simulation::step)", [&] { sim.step(); }, {}});
    kernels.push_back({"step10", "10 calls of Simulation::step (per step), neighbour builds included as in run10",
                       [&] { for (int k = 0; k < 10; ++k) sim.step(); }, {}, 10});
    kernels.push_back({"run10", "10 steps in one Simulation::run (per step): neighbouring half steps joined",
                       [&] { sim.run(10); }, {}, 10});
    kernels.push_back({"step_frictionless", "whole step, mu = 0: no history, no rotation",
                       [&] { sim_frictionless.step(); }, {}});
    kernels.push_back({"step_no_walls", "whole step without the floor: no wall kernel", [&] { sim_no_walls.step(); }, {}});
    // The neighbour build runs on its own copy of the particles and lists, so that it cannot touch
    // the engine's list (whose history rows must stay matched to their partners).
    const Particles p_copy = to_device(to_host(p));
    CellList cells_copy;
    NeighborList list_copy;
    list_copy.skin = s.skin;
    const CellGrid grid_copy = make_cell_grid(s.box, 2.0 * sim.max_radius() + s.skin, 2L * n + 1024);
    kernels.push_back({"neighbor", "cells + Verlet list, history carried", [&] {
                         cells_copy.build(p_copy, s.box, grid_copy);
                         build_neighbor_list(list_copy, p_copy, s.box, cells_copy, true);
                       }, {}});
    // As the engine: each sweep's batch gather picked from the touching share of the one before.
    GatherChoice adaptive, adaptive_nf;
    kernels.push_back({"pair_colored", "pair forces, friction, colored sweep (CPU default; contacts on SIMD lanes on x86-64)", [&] {
                         compute_pair_forces_colored<true>(p, s.box, list, cells, coloring, s.contact, s.gravity, s.dt,
                                                           true, ForceStart::reset, &adaptive);
                       }, {}});
#if KDEM_CPU_LANES
    // The two ways of gathering a batch, forced (pair_colored picks one from the touching share).
    GatherChoice one_pass = GatherChoice::fixed(BatchGather::one_pass);
    GatherChoice two_pass = GatherChoice::fixed(BatchGather::two_pass);
    kernels.push_back({"pair_one_pass", "pair forces, friction, colored sweep on lanes, batch gathered in one pass", [&] {
                         compute_pair_forces_colored_batched<true>(p, s.box, list, cells, coloring, s.contact,
                                                                   s.gravity, s.dt, true, ForceStart::reset, &one_pass);
                       }, {}});
    kernels.push_back({"pair_two_pass", "pair forces, friction, colored sweep on lanes, batch gathered in two passes", [&] {
                         compute_pair_forces_colored_batched<true>(p, s.box, list, cells, coloring, s.contact,
                                                                   s.gravity, s.dt, true, ForceStart::reset, &two_pass);
                       }, {}});
#endif
#if KDEM_CPU_LANES
    // The two-pass sweep over the contact list the engine uses (its margin; at rest). The whole-step
    // kernels above rebuild the engine's Verlet list now and then, and a contact list names entries of
    // the list it was refreshed from: it is refreshed again after each such build (a refresh at a
    // block's first call, which is not timed), or its pairs would name another list's entries.
    ContactList contacts;
    const double margin = sim.contact_margin() > 0.0 ? sim.contact_margin() : s.skin;
    int contacts_of_build = -1;
    auto current_contacts = [&]() -> const ContactList* {
      if (contacts_of_build != list.builds) {
        refresh_contact_list(contacts, p, s.box, list, margin);
        contacts_of_build = list.builds;
      }
      return &contacts;
    };
    kernels.push_back({"pair_contacts", "pair forces, friction, two passes, over the engine's contact list", [&] {
                         compute_pair_forces_colored_batched<true>(p, s.box, list, cells, coloring, s.contact,
                                                                   s.gravity, s.dt, true, ForceStart::reset, &two_pass,
                                                                   current_contacts());
                       }, {}});
    kernels.push_back({"pair_contacts_one", "pair forces, friction, one pass, over the engine's contact list", [&] {
                         compute_pair_forces_colored_batched<true>(p, s.box, list, cells, coloring, s.contact,
                                                                   s.gravity, s.dt, true, ForceStart::reset, &one_pass,
                                                                   current_contacts());
                       }, {}});
#endif
    kernels.push_back({"pair_scalar", "pair forces, friction, colored sweep pair by pair", [&] {
                         compute_pair_forces_colored_scalar<true>(p, s.box, list, cells, coloring, s.contact,
                                                                  s.gravity, s.dt, true);
                       }, {}});
    kernels.push_back({"pair_colored_nf", "pair forces, frictionless, colored sweep", [&] {
                         compute_pair_forces_colored<false>(p, s.box, list_frictionless, cells, coloring, s.contact,
                                                            s.gravity, s.dt, true, ForceStart::reset, &adaptive_nf);
                       }, {}});
    // The full-list kernel swaps the list's history buffers: it runs on its own copy of them.
    NeighborList list_full = list;
    list_full.history = Vec3View("bench_history", list.history.extent(0));
    Kokkos::deep_copy(list_full.history, list.history);
    kernels.push_back({"pair_full", "pair forces, friction, full list (GPU default)", [&] {
                         compute_pair_forces<true>(p, s.box, list_full, s.contact, s.gravity, s.dt, true);
                       }, {}});
    kernels.push_back({"walls", "wall forces, candidates only", [&] {
                         add_wall_forces<true>(p, walls, nwalls, candidates, wall_history, s.dt, true);
                       }, {}});
    kernels.push_back({"integrate", "both velocity-Verlet half steps", [&] {
                         initial_integrate<true>(p, s.dt, list.x_at_build);
                         final_integrate<true>(p, s.dt);
                       }, {}});
    kernels.push_back({"health", "stability scan", [&] {
                         scan_health(p, s.box, list, walls, nwalls, candidates);
                       }, {}});
    kernels.push_back({"sampling", "contact virial + (r, theta) bins", [&] {
                         pair_contact_virial<true>(p, s.box, list, s.contact, s.dt, virial);
                         polar_contributions(p, virial, grid, bin, rows);
                         accumulate_bins(bin, rows, grid.nr * grid.ntheta, scratch, bin_sums, p.id);
                       }, {}});

    if (!only.empty()) {
      std::vector<Kernel> chosen;
      for (const auto& name : only) {
        auto it = std::find_if(kernels.begin(), kernels.end(), [&](const Kernel& k) { return k.name == name; });
        if (it == kernels.end()) {
          std::fprintf(stderr, "--only: no kernel named '%s'\n", name.c_str());
          return 2;
        }
        chosen.push_back(*it);
      }
      kernels = chosen;
    }
    // Rounds of `block` calls per kernel: the first call of a block warms the caches with that
    // kernel's data (as the previous step would) and is not timed; rounds interleave the kernels.
    const int rounds = (reps + block - 2) / (block - 1);
    for (int r = 0; r < rounds; ++r)
      for (auto& k : kernels)
        for (int b = 0; b < block; ++b) {
          Kokkos::fence();
          Kokkos::Timer t;
          k.call();
          Kokkos::fence();
          if (b > 0 && static_cast<int>(k.seconds.size()) < reps) k.seconds.push_back(t.seconds());
        }

    // Pairs the colored sweep visits, and how many of them touch (for bytes and flops per step).
    int touching = 0;
    {
      auto h = to_host(p);
      auto offset = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.owned_offset);
      auto pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.owned_pairs);
      for (int i = 0; i < n; ++i)
        for (int e = offset(i); e < offset(i + 1); ++e) {
          const int j = pairs(e, 0);
          Vec3 d = s.box.apply_image({h.x(i, 0) - h.x(j, 0), h.x(i, 1) - h.x(j, 1), h.x(i, 2) - h.x(j, 2)}, pairs(e, 1));
          const double rs = h.radius(i) + h.radius(j);
          if (dot(d, d) < rs * rs) ++touching;
        }
      std::printf("owned pairs per particle: %.3f listed, %.3f touching\n", double(offset(n)) / n,
                  double(touching) / n);
      const ContactList& c = sim.contact_list();
      if (sim.contact_margin() > 0.0)
        std::printf("the engine's contact list (margin %.3g cm): %.3f pairs per particle, %d refreshes\n",
                    sim.contact_margin(), double(c.pairs) / n, c.refreshes);
    }
    std::printf("bed: %d particles, neighbour capacity %d, threads: %d (%s), %d calls each\n", n, list.capacity,
                ExecSpace().concurrency(), ExecSpace::name(), reps);
    std::printf("%-16s %12s %12s %18s  %s\n", "kernel", "median [s]", "best [s]", "particle-steps/s", "what");
    for (const auto& k : kernels) {
      const double med = median(k.seconds) / k.steps;
      const double best = *std::min_element(k.seconds.begin(), k.seconds.end()) / k.steps;
      std::printf("%-16s %12.4g %12.4g %18.4g  %s\n", k.name.c_str(), med, best, n / med, k.what.c_str());
    }
    if (stream_elements > 0)
      std::printf("stream triad: %.1f GB/s (best of 10, %ld elements per array)\n",
                  stream_triad_gbs(stream_elements, 10), stream_elements);
  }
  return 0;
}
