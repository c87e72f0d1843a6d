// Coarse-grained hopper fields (issue 4) on synthetic particle sets with known answers, and the
// contact virial they are built from.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "helpers.hpp"
#include "kdem/hopper_fields.hpp"
#include "kdem/polar_fields.hpp"
#include "kdem/random.hpp"

using namespace kdem;

namespace {

const double kTheta = 15.0 * M_PI / 180.0;

// Tiny spheres of one mass at the given points with the given velocities.
Particles points(const std::vector<Vec3>& x, const std::vector<Vec3>& v, double radius) {
  std::vector<test::Sphere> s;
  for (size_t i = 0; i < x.size(); ++i) s.push_back({x[i], v[i], {0, 0, 0}, radius});
  return test::make_particles(s);
}

bool full_bin(const PolarGrid& g, int ir, int jt) {
  if (ir < 0 || ir >= g.spec.nr || jt < 0 || jt >= g.spec.ntheta) return false;
  const double r0 = ir * g.spec.dr, r1 = r0 + g.spec.dr;
  const double full = 0.5 * (r1 * r1 - r0 * r0) * g.spec.dtheta * g.thickness;
  return std::fabs(g.volume[ir * g.spec.ntheta + jt] - full) < 1e-9 * full;
}

}  // namespace

TEST_CASE("bin volumes tile the hopper", "[fields]") {
  const HopperGeometry geo(0.8, kTheta, 5.0, 2.0, 0.5);
  const PolarGrid g = PolarGrid::for_hopper(geo, 0.2, M_PI / 180.0);
  CHECK(g.spec.ntheta == 30);
  double total = 0;
  for (double v : g.volume) total += v;
  // Everything above the exit inside the wedge up to the outer grid radius, analytically.
  CHECK(total == Approx(geo.area_below_arc(g.spec.nr * g.spec.dr) * 0.5).epsilon(1e-6));
}

TEST_CASE("uniform density gives the right solid fraction in every bin, partial bins included", "[fields]") {
  const HopperGeometry geo(0.8, kTheta, 2.0, 1.0, 0.5);
  const PolarGrid g = PolarGrid::for_hopper(geo, 0.2, M_PI / 180.0);
  const double R = g.spec.nr * g.spec.dr;
  // Uniform random centres in the hopper region the grid covers; each carries volume v.
  Rng rng(5);
  std::vector<Vec3> x, v;
  const long n = 400000;
  while (static_cast<long>(x.size()) < n) {
    const Vec3 p = {rng.uniform(-R, R), rng.uniform(geo.y_exit, R), rng.uniform(0.0, 0.5)};
    if (p.x * p.x + p.y * p.y < R * R && std::fabs(std::atan2(p.x, p.y)) < kTheta) x.push_back(p), v.push_back({});
  }
  const double radius = 1e-3;
  const double vp = 4.0 / 3.0 * M_PI * radius * radius * radius;
  const double phi0 = n * vp / (geo.area_below_arc(R) * 0.5);
  FieldAccumulator acc(g);
  acc.sample(points(x, v, radius), VirialView());
  const HopperFields F = fields_from_sums(acc.sums(), g, 0.1, 2.5);
  int checked = 0, partial = 0;
  for (int b = 0; b < g.bins(); ++b) {
    const double expected_count = n * g.volume[b] / (geo.area_below_arc(R) * 0.5);
    if (expected_count < 20) continue;
    // Poisson: the count in a bin has standard deviation sqrt(expected); allow 5 of them.
    CHECK(std::fabs(F.phi[b] - phi0) < 5.0 * phi0 / std::sqrt(expected_count));
    ++checked;
    if (!full_bin(g, b / g.spec.ntheta, b % g.spec.ntheta)) ++partial;
  }
  CHECK(checked > 300);
  CHECK(partial > 10);  // the bins cut by the exit plane were among them
}

TEST_CASE("rigid rotation and radial sink flow give the expected velocity and strain rate", "[fields]") {
  const HopperGeometry geo(0.8, kTheta, 5.0, 2.0, 0.5);
  const PolarGrid g = PolarGrid::for_hopper(geo, 0.2, M_PI / 180.0);
  // A polar lattice, 8 x 8 points per bin placed symmetrically in each bin, so a bin's mean radius
  // is its centre radius.
  std::vector<Vec3> x;
  for (int ir = 0; ir < g.spec.nr; ++ir)
    for (int jt = 0; jt < g.spec.ntheta; ++jt)
      for (int a = 0; a < 8; ++a)
        for (int c = 0; c < 8; ++c) {
          const double r = (ir + (a + 0.5) / 8.0) * g.spec.dr;
          const double th = g.spec.theta_min + (jt + (c + 0.5) / 8.0) * g.spec.dtheta;
          if (r * std::cos(th) > geo.y_exit) x.push_back({r * std::sin(th), r * std::cos(th), 0.25});
        }
  SECTION("rigid rotation: v_theta = -omega r, v_r = 0, D = 0") {
    const double omega = 3.0;
    std::vector<Vec3> v;
    for (const Vec3& p : x) v.push_back({-omega * p.y, omega * p.x, 0.0});
    FieldAccumulator acc(g);
    acc.sample(points(x, v, 1e-3), VirialView());
    const HopperFields F = fields_from_sums(acc.sums(), g, 0.1, 2.5);
    int checked = 0;
    for (int ir = 1; ir + 1 < g.spec.nr; ++ir)
      for (int jt = 1; jt + 1 < g.spec.ntheta; ++jt) {
        if (!(full_bin(g, ir, jt) && full_bin(g, ir - 1, jt) && full_bin(g, ir + 1, jt))) continue;
        const int b = ir * g.spec.ntheta + jt;
        const double scale = omega;
        CHECK(std::fabs(F.v_r[b]) < 1e-12 * omega * F.r[ir]);
        CHECK(F.v_theta[b] == Approx(-omega * F.r[ir]).epsilon(1e-12));
        // Central differences of a field linear in r are exact; v_theta does not vary with theta.
        CHECK(std::fabs(F.D_rr[b]) < 1e-10 * scale);
        CHECK(std::fabs(F.D_tt[b]) < 1e-10 * scale);
        CHECK(std::fabs(F.D_rt[b]) < 1e-10 * scale);
        ++checked;
      }
    CHECK(checked > 300);
  }
  SECTION("radial sink v_r = -a / r: D_rr = a / r^2, D_tt = -a / r^2, D_rt = 0") {
    const double a = 40.0;
    std::vector<Vec3> v;
    for (const Vec3& p : x) {
      const double r2 = p.x * p.x + p.y * p.y;
      v.push_back({-a * p.x / r2, -a * p.y / r2, 0.0});
    }
    FieldAccumulator acc(g);
    acc.sample(points(x, v, 1e-3), VirialView());
    const HopperFields F = fields_from_sums(acc.sums(), g, 0.1, 2.5);
    int checked = 0;
    for (int ir = 1; ir + 1 < g.spec.nr; ++ir)
      for (int jt = 1; jt + 1 < g.spec.ntheta; ++jt) {
        if (!(full_bin(g, ir, jt) && full_bin(g, ir - 1, jt) && full_bin(g, ir + 1, jt))) continue;
        const int b = ir * g.spec.ntheta + jt;
        const double r = F.r[ir], h = g.spec.dr / r;
        // Exact to O((dr/r)^2): the bin mean of 1/r is (1/r)(1 + h^2/12), the central difference of
        // -a/r errs by h^2 relative, and the slope of the bias adds h^2/4; 1.5 h^2 bounds the sum.
        const double tol = 1.5 * h * h;
        CHECK(F.v_r[b] == Approx(-a / r).epsilon(tol));
        CHECK(F.D_rr[b] == Approx(a / (r * r)).epsilon(tol));
        CHECK(F.D_tt[b] == Approx(-a / (r * r)).epsilon(tol));
        CHECK(std::fabs(F.D_rt[b]) < 1e-9 * a / (r * r));
        CHECK(std::fabs(F.v_theta[b]) < 1e-12 * a / r);
        ++checked;
      }
    CHECK(checked > 300);
  }
}

TEST_CASE("contact virial: total matches a brute-force sum, binned stress x volume conserves it", "[fields]") {
  // A frictionless heap of overlapping spheres in a hopper (walls and gate), with velocities, so
  // the normal damping contributes too. Brute force: every pair and wall contact on the host.
  const HopperGeometry geo(0.8, kTheta, 1.5, 0.5, 0.5);
  const HookeParams c = test::spec_contact(0.0);
  std::vector<test::Sphere> s;
  Rng rng(21);
  while (s.size() < 500) {
    const Vec3 p = {rng.uniform(-1.0, 1.0), rng.uniform(geo.y_exit + 0.02, geo.y_exit + 1.2), rng.uniform(0.0, 0.5)};
    if (!geo.inside(p.x, p.y, 0.03)) continue;
    s.push_back({p, {rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5)}, {0, 0, 0}, rng.uniform(0.045, 0.055)});
  }
  EngineSettings settings;
  settings.box = geo.box(geo.y_exit + 2.0, 0.2, 0.2);
  settings.contact = c;
  settings.skin = 0.02;
  const auto walls = geo.make_walls(c);
  Simulation sim(settings, test::make_particles(s), walls);
  sim.setup();
  VirialView W("W", s.size());
  sim.contact_virial(W);
  auto Wh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), W);
  double total[5] = {0, 0, 0, 0, 0}, brute[5] = {0, 0, 0, 0, 0};
  for (size_t i = 0; i < s.size(); ++i)
    for (int q = 0; q < 5; ++q) total[q] += Wh(i, q);
  const HostParticles h = to_host(sim.particles());
  auto add = [&](const Vec3& del, const Vec3& f) {
    brute[0] += del.x * f.x, brute[1] += del.x * f.y, brute[2] += del.y * f.x, brute[3] += del.y * f.y,
        brute[4] += del.z * f.z;
  };
  for (int i = 0; i < h.n; ++i) {
    const Vec3 xi = {h.x(i, 0), h.x(i, 1), h.x(i, 2)}, vi = {h.v(i, 0), h.v(i, 1), h.v(i, 2)};
    for (int j = i + 1; j < h.n; ++j) {
      Vec3 del = xi - Vec3{h.x(j, 0), h.x(j, 1), h.x(j, 2)};
      del.z -= 0.5 * std::round(del.z / 0.5);  // periodic layer
      const double r = std::sqrt(dot(del, del)), rs = h.radius(i) + h.radius(j);
      if (r >= rs) continue;
      const double meff = h.mass(i) * h.mass(j) / (h.mass(i) + h.mass(j));
      const Vec3 vrel = vi - Vec3{h.v(j, 0), h.v(j, 1), h.v(j, 2)};
      const double fmag = c.kn * (rs - r) / r - meff * c.gamma_n * dot(vrel, del) / (r * r);
      add(del, fmag * del);
    }
    for (const PlaneWall& w : walls) {
      Vec3 del;
      if (!wall_branch(w, xi, del)) continue;
      const double r = std::sqrt(dot(del, del));
      if (r >= h.radius(i)) continue;
      const double fmag = c.kn * (h.radius(i) - r) / r - h.mass(i) * c.gamma_n * dot(vi, del) / (r * r);
      add(del, fmag * del);
    }
  }
  const double scale = std::fabs(brute[0]) + std::fabs(brute[3]);
  REQUIRE(scale > 0.0);
  for (int q = 0; q < 5; ++q) CHECK(std::fabs(total[q] - brute[q]) < 1e-10 * scale);
  // Binned: the trace is frame independent, so sum_bins (W_rr + W_tt) = sum_i (W_xx + W_yy) over
  // the particles the grid holds (all of them here), and likewise W_zz.
  const PolarGrid g = PolarGrid::for_hopper(geo, 0.2, M_PI / 180.0);
  FieldAccumulator acc(g);
  acc.sample(sim);
  double trace = 0, zz = 0, count = 0;
  const FieldSums& sums = acc.sums();
  for (int b = 0; b < g.bins(); ++b) {
    const double* q = &sums.sums[static_cast<size_t>(b) * kFieldQuantities];
    trace += q[kQVirRR] + q[kQVirTT];
    zz += q[kQVirZZ];
    count += q[kQCount];
  }
  CHECK(count == h.n);
  CHECK(trace == Approx(total[0] + total[3]).epsilon(1e-12));
  CHECK(zz == Approx(total[4]).epsilon(1e-12));
  // The device bin sums are the host's sums in particle-id order, bit for bit (whatever the
  // thread count and the order in memory): the per-particle rows recomputed and summed serially here.
  IntView bin("bin", h.n);
  FieldRowView rows("rows", h.n);
  VirialView W2("W2", h.n);
  sim.contact_virial(W2);
  polar_contributions(sim.particles(), W2, g.spec, bin, rows);
  auto bin_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), bin);
  auto rows_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), rows);
  std::vector<double> serial(static_cast<size_t>(g.bins()) * kFieldQuantities, 0.0);
  std::vector<int> by_id(h.n);
  for (int i = 0; i < h.n; ++i) by_id[i] = i;
  std::sort(by_id.begin(), by_id.end(), [&](int a, int b) { return h.id(a) < h.id(b); });
  for (int i : by_id)
    if (bin_h(i) >= 0)
      for (int q = 0; q < kFieldQuantities; ++q) serial[static_cast<size_t>(bin_h(i)) * kFieldQuantities + q] += rows_h(i, q);
  CHECK(serial == sums.sums);
}

TEST_CASE("static column: the vertical virial is its weight's moment about the floor", "[fields]") {
  // A column settled on a floor at y = y_f between frictionless side walls. The virial identity for
  // each particle's total force gives sum W_yy = sum_i y_i (F_i - m_i g)_y - sum_walls y_c F_wall,y.
  // At rest the floor carries the whole weight at y_c = y_f and the frictionless side walls push
  // horizontally, so sum W_yy = integral of sigma_yy dV = sum m g (y_i - y_f), up to the residual
  // inertia sum y_i m_i a_i,y, which is computed and must be small.
  for (double y_floor : {0.0, 0.3}) {
    const HookeParams c = test::spec_contact(0.5);
    std::vector<test::Sphere> s;
    for (int k = 0; k < 240; ++k)
      s.push_back({{0.06 + 0.12 * (k % 4), y_floor + 0.06 + 0.12 * (k / 16), 0.06 + 0.12 * ((k / 4) % 4)},
                   {0, 0, 0}, {0, 0, 0}, 0.05 + 0.004 * ((k * 7) % 3 - 1)});
    EngineSettings settings = test::open_box(1.0, c, {0.0, -981.0, 0.0});
    for (int a = 0; a < 3; ++a) settings.box.lo[a] = 0.0;
    settings.box.hi[0] = settings.box.hi[2] = 0.48;
    settings.box.hi[1] = 3.5;
    settings.box.periodic[2] = true;
    HookeParams frictionless = c;
    frictionless.mu = 0.0;
    std::vector<PlaneWall> walls = {test::plane_wall({0, y_floor, 0}, {0, 1, 0}, c),
                                    test::plane_wall({0, 0, 0}, {1, 0, 0}, frictionless),
                                    test::plane_wall({0.48, 0, 0}, {-1, 0, 0}, frictionless)};
    Simulation sim(settings, test::make_particles(s), walls);
    sim.setup();
    sim.run(150000);  // 0.15 s: the column settles
    // Stop it: zero velocities, forces re-evaluated at rest.
    Kokkos::deep_copy(sim.particles_mutable().v, 0.0);
    Kokkos::deep_copy(sim.particles_mutable().omega, 0.0);
    sim.evaluate_forces();
    VirialView W("W", s.size());
    sim.contact_virial(W);
    auto Wh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), W);
    const HostParticles h = to_host(sim.particles());
    double wyy = 0, weight_moment = 0, inertia = 0;
    for (int i = 0; i < h.n; ++i) {
      wyy += Wh(i, 3);
      weight_moment += h.mass(i) * 981.0 * (h.x(i, 1) - y_floor);
      inertia += (h.x(i, 1) - y_floor) * h.f(i, 1);  // (y_i - y_f) m_i a_i,y: zero exactly at rest
    }
    INFO("y_floor = " << y_floor << ", W_yy = " << wyy << ", weight moment = " << weight_moment
                      << ", inertia = " << inertia);
    // Settled: the residual elastic ringing of a column stopped by hand is a few per cent of its weight.
    REQUIRE(std::fabs(inertia) < 0.05 * weight_moment);
    // The identity is exact: W_yy = weight moment + inertia moment (to round-off).
    CHECK(wyy == Approx(weight_moment + inertia).epsilon(1e-9));
  }
}
