// The colored sweep on SIMD lanes (kernels/kdem/pair_forces_batched.hpp) against the pair-by-pair
// sweep: the contact law lane by lane against the scalar law over all of its branches, then whole
// sweeps on a frictional pile (periodic images, walls nearby, sliding contacts, batches that end in
// mid-row), compared bit for bit. Builds without lanes (not x86-64, or a device backend) skip this.
#include <catch2/catch.hpp>
#include <cstring>
#include <vector>

#include "helpers.hpp"
#include "kdem/pair_forces_colored.hpp"
#include "kdem/random.hpp"

using namespace kdem;

#if KDEM_CPU_LANES

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct LawCase {
  Vec3 del, v_rel, w_sum, shear;
  double radsum, meff;
};

}  // namespace

TEST_CASE("the contact law on lanes gives the scalar law's bits in every branch", "[friction]") {
  const HookeParams hp = {2.568e6, 2.0 / 7.0 * 2.568e6, 5.094e3, 2.5e3, 0.5};
  const double dt = 1e-6;
  Rng rng(99);
  int sliding = 0, sliding_without_history = 0, sticking = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const bool update = trial % 3 != 0;
    LawCase c[lanes::W];
    for (auto& k : c) {
      k.radsum = rng.uniform(0.09, 0.11);
      const Vec3 dir = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
      const double len = std::sqrt(dot(dir, dir));
      k.del = (k.radsum * (1.0 - std::pow(10.0, rng.uniform(-6, -1.5))) / len) * dir;  // overlaps 1e-6 to 3 %
      const double speed = std::pow(10.0, rng.uniform(-3, 2));  // from resting to fast collisions
      k.v_rel = {speed * rng.uniform(-1, 1), speed * rng.uniform(-1, 1), speed * rng.uniform(-1, 1)};
      k.w_sum = {speed * rng.uniform(-1, 1), speed * rng.uniform(-1, 1), speed * rng.uniform(-1, 1)};
      const int kind = rng.uniform(0, 3) < 1 ? 0 : 1;  // a third start without history
      const double s = kind == 0 ? 0.0 : std::pow(10.0, rng.uniform(-7, -3));
      k.shear = {s * rng.uniform(-1, 1), s * rng.uniform(-1, 1), s * rng.uniform(-1, 1)};
      k.meff = rng.uniform(5e-4, 1.5e-3);
    }
    lanes::V3 del, v_rel, w_sum, shear;
    lanes::D rsq, radsum, meff;
    for (int l = 0; l < lanes::W; ++l) {
      del.x[l] = c[l].del.x, del.y[l] = c[l].del.y, del.z[l] = c[l].del.z;
      v_rel.x[l] = c[l].v_rel.x, v_rel.y[l] = c[l].v_rel.y, v_rel.z[l] = c[l].v_rel.z;
      w_sum.x[l] = c[l].w_sum.x, w_sum.y[l] = c[l].w_sum.y, w_sum.z[l] = c[l].w_sum.z;
      shear.x[l] = c[l].shear.x, shear.y[l] = c[l].shear.y, shear.z[l] = c[l].shear.z;
      rsq[l] = dot(c[l].del, c[l].del);
      radsum[l] = c[l].radsum;
      meff[l] = c[l].meff;
    }
    const lanes::ContactForces out =
        lanes::hooke_history_contact<true>(hp, del, rsq, radsum, v_rel, w_sum, meff, dt, update, shear);
    for (int l = 0; l < lanes::W; ++l) {
      Vec3 s = c[l].shear;
      const ContactForce ref = hooke_history_contact<true>(hp, c[l].del, dot(c[l].del, c[l].del), c[l].radsum,
                                                           c[l].v_rel, c[l].w_sum, c[l].meff, dt, update, s);
      const double got[9] = {out.force.x[l], out.force.y[l], out.force.z[l], out.torque_lever.x[l],
                             out.torque_lever.y[l], out.torque_lever.z[l], shear.x[l], shear.y[l], shear.z[l]};
      const double want[9] = {ref.force.x, ref.force.y, ref.force.z, ref.torque_lever.x, ref.torque_lever.y,
                              ref.torque_lever.z, s.x, s.y, s.z};
      bool equal = true;
      for (int q = 0; q < 9; ++q) equal = equal && same_bits(got[q], want[q]);
      INFO("trial " << trial << " lane " << l);
      REQUIRE(equal);
      // Which branch this was: the Coulomb cap is active when the tangential force is mu |F_n|.
      const double fn = std::fabs(dot(ref.force, c[l].del)) / std::sqrt(dot(c[l].del, c[l].del));
      const Vec3 ft = ref.force - (dot(ref.force, c[l].del) / dot(c[l].del, c[l].del)) * c[l].del;
      const double ft_mag = std::sqrt(dot(ft, ft));
      if (ft_mag == 0.0 && dot(c[l].shear, c[l].shear) == 0.0 && !update)
        ++sliding_without_history;
      else if (std::fabs(ft_mag - hp.mu * fn) < 1e-9 * fn)
        ++sliding;
      else
        ++sticking;
    }
  }
  INFO("sliding " << sliding << ", sliding without history " << sliding_without_history << ", sticking " << sticking);
  CHECK(sliding > 100);
  CHECK(sliding_without_history > 20);
  CHECK(sticking > 100);
}

namespace {

// f, torque and the pair history after `calls` sweeps from the pile's state, with its own copies.
struct SweepResult {
  std::vector<double> f, torque, history;
};

template <bool Friction, class Sweep>
SweepResult run_sweeps(const Simulation& sim, const NeighborList& source, int calls, const Sweep& sweep) {
  Particles p = sim.particles();
  p.f = Vec3View("f", p.n);
  p.torque = Vec3View("torque", p.n);
  NeighborList list = source;
  if (Friction) {
    list.history = Vec3View("history", source.history.extent(0));
    Kokkos::deep_copy(list.history, source.history);
  }
  const EngineSettings& s = sim.settings();
  for (int k = 0; k < calls; ++k)
    sweep(p, s.box, list, sim.cell_list(), sim.slab_coloring(), s.contact, s.gravity, s.dt, true);
  auto flat = [](const Vec3View& v) {
    auto h = host_copy(v);
    std::vector<double> out;
    for (size_t i = 0; i < h.extent(0); ++i)
      for (int a = 0; a < 3; ++a) out.push_back(h(i, a));
    return out;
  };
  return {flat(p.f), flat(p.torque), Friction ? flat(list.history) : std::vector<double>{}};
}

// Contacts that carry history (every touching pair, after a step).
int contacts_with_history(const NeighborList& list) {
  auto h = host_copy(list.history);
  int n = 0;
  for (size_t e = 0; e < h.extent(0); ++e) n += (h(e, 0) != 0 || h(e, 1) != 0 || h(e, 2) != 0) ? 1 : 0;
  return n;
}

// Owned pairs in contact, by brute force over the list: the separation test of both sweeps.
long touching_pairs(const Particles& p, const Box& box, const NeighborList& list) {
  auto x = host_copy(p.x);
  auto r = host_copy(p.radius);
  auto offset = host_copy(list.owned_offset);
  auto pairs = host_copy(list.owned_pairs);
  long n = 0;
  for (int i = 0; i < p.n; ++i)
    for (int e = offset(i); e < offset(i + 1); ++e) {
      const int j = pairs(e, 0);
      const Vec3 del = box.apply_image({x(i, 0) - x(j, 0), x(i, 1) - x(j, 1), x(i, 2) - x(j, 2)}, pairs(e, 1));
      const double radsum = r(i) + r(j);
      n += dot(del, del) < radsum * radsum ? 1 : 0;
    }
  return n;
}

bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

}  // namespace

namespace {

// Breaks in the sweep's order: places where the next particle in the cell order is not the next
// index. The sweep runs over the owned pairs of consecutive particles in one loop, so each break
// starts a new run (pair_forces_batched.hpp).
int order_breaks(const CellList& cells) {
  auto sorted = host_copy(cells.sorted);
  int breaks = 0;
  for (size_t s = 1; s < sorted.extent(0); ++s) breaks += sorted(s) != sorted(s - 1) + 1 ? 1 : 0;
  return breaks;
}

// Both ways of gathering a batch (batch_gather.hpp) against the pair-by-pair sweep, bit for bit.
void check_sweeps_match_pair_by_pair(const Simulation& sim) {
  const NeighborList& list = sim.neighbor_list();
  const int touching = contacts_with_history(list);
  INFO("contacts " << touching);
  REQUIRE(touching > ContactBatch::kPairs);  // more than one batch, so one ends in mid-row

  const BatchGather gathers[] = {BatchGather::one_pass, BatchGather::two_pass};
  {
    INFO("friction: forces, torques and the advanced history");
    const SweepResult a = run_sweeps<true>(sim, list, 3, [](auto&&... args) {
      compute_pair_forces_colored_scalar<true>(args...);
    });
    for (const BatchGather gather : gathers) {
      INFO("gather in " << (gather == BatchGather::one_pass ? "one pass" : "two passes"));
      const SweepResult b = run_sweeps<true>(sim, list, 3, [gather](auto&&... args) {
        GatherChoice choice = GatherChoice::fixed(gather);
        compute_pair_forces_colored_batched<true>(args..., ForceStart::reset, &choice);
      });
      CHECK(bitwise_equal(a.f, b.f));
      CHECK(bitwise_equal(a.torque, b.torque));
      CHECK(bitwise_equal(a.history, b.history));
    }
    // Over a contact list (the engine's default, and the path of the large beds): its pairs name
    // their histories through `entry`, which the two-pass gather reads on a path of its own.
    for (const BatchGather gather : gathers) {
      INFO("over a contact list, gather in " << (gather == BatchGather::one_pass ? "one pass" : "two passes"));
      ContactList contacts;
      const double margin = sim.settings().skin / kContactMarginPerSkin;
      const SweepResult c = run_sweeps<true>(sim, list, 3, [&](auto& p, auto& box, auto& l, auto&&... rest) {
        if (contacts.owned_offset.extent(0) == 0) refresh_contact_list(contacts, p, box, l, margin);
        GatherChoice choice = GatherChoice::fixed(gather);
        compute_pair_forces_colored_batched<true>(p, box, l, rest..., ForceStart::reset, &choice, &contacts);
      });
      REQUIRE(contacts.pairs < static_cast<long>(list.owned_pairs.extent(0)));  // some pairs left out
      CHECK(bitwise_equal(a.f, c.f));
      CHECK(bitwise_equal(a.torque, c.torque));
      CHECK(bitwise_equal(a.history, c.history));
    }
  }
  {
    INFO("frictionless: forces");
    NeighborList frictionless;
    frictionless.skin = sim.settings().skin;
    build_neighbor_list(frictionless, sim.particles(), sim.settings().box, sim.cell_list(), false);
    const SweepResult a = run_sweeps<false>(sim, frictionless, 1, [](auto&&... args) {
      compute_pair_forces_colored_scalar<false>(args...);
    });
    for (const BatchGather gather : gathers) {
      INFO("gather in " << (gather == BatchGather::one_pass ? "one pass" : "two passes"));
      const SweepResult b = run_sweeps<false>(sim, frictionless, 1, [gather](auto&&... args) {
        GatherChoice choice = GatherChoice::fixed(gather);
        compute_pair_forces_colored_batched<false>(args..., ForceStart::reset, &choice);
      });
      CHECK(bitwise_equal(a.f, b.f));
    }
  }
}

}  // namespace

TEST_CASE("the colored sweep on lanes gives the pair-by-pair sweep's bits", "[friction]") {
  Simulation sim = test::frictional_pile(0, PairKernel::colored);
  sim.setup();
  sim.run(80000);  // 0.08 s: landed and compacting, many contacts, some sliding
  const int n = sim.particles().n;

  SECTION("in the cell order of a spatial sort: one run of consecutive particles") {
    sim.rebuild_neighbors(true);
    INFO("breaks in the cell order " << order_breaks(sim.cell_list()));
    CHECK(order_breaks(sim.cell_list()) == 0);
    check_sweeps_match_pair_by_pair(sim);
  }
  SECTION("as the steps since the last sort left it") {
    sim.rebuild_neighbors(false);
    check_sweeps_match_pair_by_pair(sim);
  }
  SECTION("in a random order: runs of one particle, mostly") {
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    Rng rng(7);
    for (int i = n - 1; i > 0; --i) std::swap(order[i], order[static_cast<int>(rng.next() % (i + 1))]);
    IntView device_order("order", n);
    auto h = Kokkos::create_mirror_view(device_order);
    for (int i = 0; i < n; ++i) h(i) = order[i];
    Kokkos::deep_copy(device_order, h);
    sim.permute(device_order);  // history carried, list rebuilt without a sort
    INFO("breaks in the cell order " << order_breaks(sim.cell_list()));
    CHECK(order_breaks(sim.cell_list()) > n / 2);
    check_sweeps_match_pair_by_pair(sim);
  }
}

TEST_CASE("the sweep counts its touching pairs and the next sweep's gather follows them and the size", "[friction]") {
  Simulation sim = test::frictional_pile(0, PairKernel::colored);
  sim.setup();
  sim.run(80000);
  sim.rebuild_neighbors(false);
  const NeighborList& list = sim.neighbor_list();
  const long listed = static_cast<long>(list.owned_pairs.extent(0));
  const long touching = touching_pairs(sim.particles(), sim.settings().box, list);
  INFO("listed " << listed << ", touching " << touching);
  REQUIRE(touching > 0);
  REQUIRE(touching < listed);

  GatherChoice choice;
  CHECK(choice.pick() == BatchGather::one_pass);  // nothing measured yet
  for (int sweep = 0; sweep < 2; ++sweep) {  // the first in one pass, the second as the share picks
    run_sweeps<true>(sim, list, 1, [&choice](auto&&... args) {
      compute_pair_forces_colored_batched<true>(args..., ForceStart::reset, &choice);
    });
    CHECK(choice.touched() == 0);  // restarted for the next sweep
    CHECK(choice.touching_share == Approx(static_cast<double>(touching) / listed).epsilon(1e-12));
  }
  CHECK(choice.particles == sim.particles().n);
  CHECK(choice.pick() == BatchGather::one_pass);  // a small pile
  REQUIRE(sim.particles().n < kTwoPassMinParticles);

  GatherChoice large_dense, large_dilute, small_dense;
  large_dense.particles = large_dilute.particles = kTwoPassMinParticles;
  small_dense.particles = kTwoPassMinParticles - 1;
  large_dense.touching_share = small_dense.touching_share = kTwoPassMinTouchingShare;
  large_dilute.touching_share = 0.99 * kTwoPassMinTouchingShare;
  CHECK(large_dense.pick() == BatchGather::two_pass);
  CHECK(large_dilute.pick() == BatchGather::one_pass);
  CHECK(small_dense.pick() == BatchGather::one_pass);
  CHECK(GatherChoice::fixed(BatchGather::two_pass).pick() == BatchGather::two_pass);
  CHECK(GatherChoice::fixed(BatchGather::one_pass).pick() == BatchGather::one_pass);
}

#endif
