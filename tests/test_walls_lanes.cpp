// The seam's wall contacts in batches on SIMD lanes (kernels/kdem/walls_lanes.hpp) against
// WallContactSum particle by particle: forces, torques and wall histories bit for bit, over chunks
// that take each of its paths (the law on lanes with a part-filled last vector, the scalar law for a
// wall with few contacts, the particle-by-particle loop for a chunk with few candidates), with a
// bounded wall touched past its edge, an inactive wall, a frictionless wall and particles against
// two walls. Builds without lanes skip this.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <vector>

#include "helpers.hpp"
#include "kdem/random.hpp"
#include "kdem/walls_lanes.hpp"

using namespace kdem;

#if KDEM_CPU_LANES

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

constexpr int kChunk = 32;
constexpr int kChunks = 4;
constexpr double kRadius = 0.05;

struct WallScene {
  HostParticles p = make_host_particles(kChunk * kChunks);
  std::vector<PlaneWall> walls;
  std::vector<int> masks = std::vector<int>(kChunk * kChunks, 0);
  std::vector<double> history;  // (n, walls, 3)
  // Touching contacts per chunk and wall, as placed (for the test's own check of its coverage).
  int touching[kChunks][4] = {};
};

void set_position(WallScene& sc, int i, const Vec3& x) {
  sc.p.x(i, 0) = x.x;
  sc.p.x(i, 1) = x.y;
  sc.p.x(i, 2) = x.z;
}

// Places particle i with a gap (negative: an overlap) to wall w, at in-plane coordinate s, and
// marks it within reach of w.
void place(WallScene& sc, int i, int w, double s, double gap, Rng& rng) {
  const PlaneWall& wall = sc.walls[w];
  const Vec3 along = wall.bounded ? wall.along : Vec3{0.0, 0.0, 1.0};
  const Vec3 z = {0.0, 0.0, wall.bounded ? rng.uniform(0.0, 0.4) : 0.0};
  set_position(sc, i, wall.point + s * along + (sc.p.radius(i) + gap) * wall.normal + z);
  sc.masks[i] |= 1 << w;
  if (gap < 0.0 && wall.active) ++sc.touching[i / kChunk][w];
}

WallScene make_scene(uint64_t seed) {
  WallScene sc;
  Rng rng(seed);
  HookeParams c = test::spec_contact(0.5);
  PlaneWall floor = test::plane_wall({0, 0, 0}, {0, 1, 0}, c);
  c.mu = 0.3;
  PlaneWall tilt = test::plane_wall({0, 0.3, 0}, {-0.3420201433256687, 0.9396926207859084, 0}, c);
  tilt.bounded = 1;
  tilt.along = {0.9396926207859084, 0.3420201433256687, 0};
  tilt.s_lo = 0.0;
  tilt.s_hi = 0.5;
  PlaneWall gate = test::plane_wall({0, 0, 0}, {1, 0, 0}, c);
  gate.active = 0;  // switched off: its contacts and histories go
  c.mu = 0.0;
  PlaneWall right = test::plane_wall({2, 0, 0}, {-1, 0, 0}, c);  // frictionless
  sc.walls = {floor, tilt, gate, right};
  const int n = sc.p.n;
  for (int i = 0; i < n; ++i) {
    sc.p.radius(i) = kRadius * (1.0 + 0.1 * rng.uniform(-1.0, 1.0));
    sc.p.mass(i) = sphere_mass(sc.p.radius(i), 2.5);
    for (int a = 0; a < 3; ++a) {
      sc.p.x(i, a) = 10.0 + i;  // far from everything unless placed
      sc.p.v(i, a) = rng.uniform(-20.0, 20.0);
      sc.p.omega(i, a) = rng.uniform(-300.0, 300.0);
      sc.p.f(i, a) = rng.uniform(-1.0, 1.0);  // as the pair sweep leaves them
      sc.p.torque(i, a) = rng.uniform(-0.01, 0.01);
    }
  }
  auto overlap = [&]() { return -kRadius * std::pow(10.0, rng.uniform(-5.0, -1.5)); };
  // Chunk 0: 30 particles on the floor, 27 touching (more than three lanes' worth), 3 in reach only.
  for (int k = 0; k < 30; ++k) place(sc, k, 0, 0.06 * k, k % 10 == 9 ? 0.004 : overlap(), rng);
  // Chunk 1: 12 on the floor; 2 on the tilted wall (the scalar law), one of them past its upper edge;
  // 2 marked for the switched-off gate; 1 against the frictionless wall.
  for (int k = 0; k < 12; ++k) place(sc, 32 + k, 0, 0.07 * k, overlap(), rng);
  place(sc, 44, 1, 0.2, overlap(), rng);
  {
    const PlaneWall& t = sc.walls[1];
    set_position(sc, 45, t.point + (t.s_hi + 0.02) * t.along + 0.03 * t.normal);  // 0.036 from the edge line
    sc.masks[45] |= 1 << 1;
    ++sc.touching[1][1];
  }
  place(sc, 46, 2, 0.1, overlap(), rng);
  place(sc, 47, 2, 0.3, overlap(), rng);
  place(sc, 48, 3, 0.5, overlap(), rng);
  // Chunk 2: 2 candidates, taken one by one.
  place(sc, 70, 0, 0.3, overlap(), rng);
  place(sc, 80, 1, 0.25, overlap(), rng);
  // Chunk 3: 6 in the corner of the floor and the frictionless wall, touching both.
  for (int k = 0; k < 6; ++k) {
    const int i = 96 + 3 * k;
    const double dx = sc.p.radius(i) + overlap(), dy = sc.p.radius(i) + overlap();
    sc.p.x(i, 0) = 2.0 - dx;
    sc.p.x(i, 1) = dy;
    sc.p.x(i, 2) = 0.12 * k;
    sc.masks[i] |= 1 | 1 << 3;
    ++sc.touching[3][0];
    ++sc.touching[3][3];
  }
  sc.history.resize(static_cast<size_t>(n) * sc.walls.size() * 3);
  for (double& h : sc.history) h = rng.uniform(-2e-4, 2e-4);  // shear from earlier steps (not in-plane: the law projects it)
  return sc;
}

struct Views {
  Particles p;
  WallView walls;
  IntView masks;
  HistoryView history;
};

Views to_views(const WallScene& sc, bool with_history) {
  Views v{to_device(sc.p), WallView("walls", sc.walls.size()), IntView("masks", sc.p.n), HistoryView()};
  auto walls_h = Kokkos::create_mirror_view(v.walls);
  for (size_t w = 0; w < sc.walls.size(); ++w) walls_h(w) = sc.walls[w];
  Kokkos::deep_copy(v.walls, walls_h);
  auto masks_h = Kokkos::create_mirror_view(v.masks);
  for (int i = 0; i < sc.p.n; ++i) masks_h(i) = sc.masks[i];
  Kokkos::deep_copy(v.masks, masks_h);
  if (with_history) {
    v.history = HistoryView("wall_history", sc.p.n, sc.walls.size());
    auto h = Kokkos::create_mirror_view(v.history);
    for (int i = 0; i < sc.p.n; ++i)
      for (size_t w = 0; w < sc.walls.size(); ++w)
        for (int a = 0; a < 3; ++a) h(i, w, a) = sc.history[(i * sc.walls.size() + w) * 3 + a];
    Kokkos::deep_copy(v.history, h);
  }
  return v;
}

template <bool Friction>
void check_against_one_by_one(const WallScene& sc) {
  const int nwalls = static_cast<int>(sc.walls.size());
  const double dt = 1e-6;
  const Views ref = to_views(sc, Friction), lanes = to_views(sc, Friction);
  const WallContactSum<Friction> by_particle(ref.p, ref.walls, nwalls, ref.history, dt, true);
  const WallContactSum<Friction> batched(lanes.p, lanes.walls, nwalls, lanes.history, dt, true);
  // Host backends only (KDEM_CPU_LANES): the views are host memory.
  for (int i = 0; i < sc.p.n; ++i)
    if (sc.masks[i] != 0) by_particle(i, sc.masks[i]);
  for (int c = 0; c < kChunks; ++c)
    add_chunk_wall_forces_on_lanes<Friction, kChunk>(batched, lanes.masks, c * kChunk, (c + 1) * kChunk);
  const HostParticles a = to_host(ref.p), b = to_host(lanes.p);
  long differing = 0, pushed = 0;
  for (int i = 0; i < sc.p.n; ++i) {
    for (int k = 0; k < 3; ++k)
      differing += !same_bits(a.f(i, k), b.f(i, k)) || !same_bits(a.torque(i, k), b.torque(i, k));
    pushed += a.f(i, 0) != sc.p.f(i, 0) || a.f(i, 1) != sc.p.f(i, 1) || a.f(i, 2) != sc.p.f(i, 2);
  }
  CHECK(differing == 0);
  CHECK(pushed == 27 + 15 + 2 + 6);  // every touching particle, so the comparison sees the forces
  if (Friction) {
    const auto ha = host_copy(ref.history), hb = host_copy(lanes.history);
    long history_differing = 0, deleted = 0;
    for (int i = 0; i < sc.p.n; ++i)
      for (int w = 0; w < nwalls; ++w)
        for (int k = 0; k < 3; ++k) {
          history_differing += !same_bits(ha(i, w, k), hb(i, w, k));
          deleted += ha(i, w, k) == 0.0;
        }
    CHECK(history_differing == 0);
    CHECK(deleted >= 3 * 5);  // the gate's 2, the floor's 3 in reach but apart
  }
}

}  // namespace

TEST_CASE("the seam's wall contacts on lanes give the bits of WallContactSum particle by particle",
          "[walls][friction]") {
  const WallScene sc = make_scene(11);
  // The scene reaches each path of the batched code (walls_lanes.hpp).
  CHECK(sc.touching[0][0] >= 3 * lanes::W + 1);                   // lanes, the last vector part-filled
  CHECK(sc.touching[1][1] == 2);                                   // fewer than kWallLanesMinContacts
  REQUIRE(kWallLanesMinContacts > 2);
  int chunk2 = 0;
  for (int i = 2 * kChunk; i < 3 * kChunk; ++i) chunk2 += sc.masks[i] != 0;
  CHECK(chunk2 < kWallBatchMinCandidates);                         // one by one
  CHECK(sc.touching[3][0] == 6);
  CHECK(sc.touching[3][3] == 6);                                   // two walls each
  SECTION("frictional walls, with history") { check_against_one_by_one<true>(sc); }
  SECTION("frictionless walls") { check_against_one_by_one<false>(sc); }
}

#endif
