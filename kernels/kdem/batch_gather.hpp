#pragma once
// How the CPU pair sweep on lanes (pair_forces_batched.hpp) gathers a batch of touching pairs, and
// the choice of it sweep by sweep. Both gathers give the same bits (an open pair's history of -0.0
// aside: pair_forces_batched.hpp), so the choice never changes a result, only the time.
//
// - One pass: each pair's separation is tested and, if it touches, the rest of its data gathered at
//   once. The test is a branch, predicted well when most listed pairs are apart (a flowing hopper:
//   10-40 % of the pairs within the skin touch) and mispredicted often when about as many touch as
//   not (a settled bed: 59 %).
// - Two passes: the separations and shear histories of all pairs are moved to the batch, kept only
//   for the touching ones (no branch on the test), then the touching pairs' velocities, spins and
//   masses are gathered. More work per pair, no mispredicted test.
//
// Measured on this project's Zen 5, frictional sweep, 2 threads (docs/performance.md, "A gather in
// two passes"): on beds settled whole of 20,000 and 60,000 particles two passes were 13-27 % faster
// with 45-62 % of the listed pairs touching, and 8 % faster at 34 % (60,000, skin 0.05 cm); beyond
// the cores' own caches a mispredicted test waits on its partner's data. On a 6,000-particle bed
// settled whole (62 % touching) the sign changed between two hours of the VM (+13 %, then -8 %),
// and on the CPU hopper (about 3,000 particles; 10-50 % touching) one pass was 10 % faster, in its
// settled phase alone too (gate closed, 3,166 particles, about half the pairs touching: 5-7 %
// faster than two passes in three interleaved pairs of runs). So the sweep takes two passes only on
// large scenes (kTwoPassMinParticles) whose last sweep found at least kTwoPassMinTouchingShare of
// the listed pairs touching; neither threshold is a located crossover, both lie between cases
// measured.
#include "kdem/types.hpp"

namespace kdem {

enum class BatchGather { one_pass, two_pass };

constexpr int kTwoPassMinParticles = 20000;
constexpr double kTwoPassMinTouchingShare = 0.3;

// The gather of each sweep, from the touching share of the one before (or a fixed one, for tests and
// benchmarks). Host memory: the sweep on lanes runs on CPU backends only.
struct GatherChoice {
  enum class Rule { adaptive, fixed_one_pass, fixed_two_pass };
  Rule rule = Rule::adaptive;
  Kokkos::View<long, Kokkos::HostSpace> touched{"kdem::touched_pairs"};  // the sweep adds to it
  double touching_share = -1.0;  // of the last sweep; none yet: one pass
  int particles = 0;             // in the last sweep

  static GatherChoice fixed(BatchGather g) {
    GatherChoice c;
    c.rule = g == BatchGather::two_pass ? Rule::fixed_two_pass : Rule::fixed_one_pass;
    return c;
  }

  BatchGather pick() const {
    if (rule != Rule::adaptive) return rule == Rule::fixed_two_pass ? BatchGather::two_pass : BatchGather::one_pass;
    const bool two = particles >= kTwoPassMinParticles && touching_share >= kTwoPassMinTouchingShare;
    return two ? BatchGather::two_pass : BatchGather::one_pass;
  }

  // After a sweep of n particles over `listed` owned pairs: their share that touched, and the
  // count restarted.
  void record(int n, long listed) {
    particles = n;
    touching_share = listed > 0 ? static_cast<double>(touched()) / static_cast<double>(listed) : 0.0;
    touched() = 0;
  }
};

}  // namespace kdem
