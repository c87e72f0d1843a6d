// The hopper study's scene and protocol (issue 3): geometry, shaping, exact mass bookkeeping, a
// gate that holds, and the start-up fit.
#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "helpers.hpp"
#include "kdem/config_error.hpp"
#include "kdem/flow_fit.hpp"
#include "kdem/hopper_config.hpp"
#include "kdem/hopper_fields.hpp"
#include "kdem/hopper_fill.hpp"
#include "kdem/hopper_geometry.hpp"
#include "kdem/hopper_protocol.hpp"
#include "kdem/random.hpp"
#include "kdem/runner.hpp"
#include "test_data_dir.hpp"

using namespace kdem;

namespace {

HopperConfig tiny_config() {
  return parse_hopper_config(read_config_file(std::string(KDEM_TEST_DATA) + "/../cli/hopper_tiny.toml"),
                             "hopper_tiny.toml");
}

HopperGeometry geometry_of(const HopperConfig& c) {
  return HopperGeometry(c.orifice_width, c.wall_angle_deg * M_PI / 180.0, c.height, c.below_exit, c.thickness);
}

// The tiny hopper with one line of its config replaced.
HopperConfig tiny_config_with(const std::string& line, const std::string& replacement) {
  std::string text = read_config_file(std::string(KDEM_TEST_DATA) + "/../cli/hopper_tiny.toml");
  const size_t at = text.find(line);
  REQUIRE(at != std::string::npos);
  text.replace(at, line.size(), replacement);
  return parse_hopper_config(text, "hopper_tiny.toml with " + replacement);
}

// Replica 0 of `c`, shaped with the config's m_s and tau.
ReplicaResult run_replica_0(const HopperConfig& c) {
  const HopperGeometry g = geometry_of(c);
  const Scales sc = dimensionless_scales(c);
  const PolarGrid grid = PolarGrid::for_hopper(g, c.field_dr, c.field_dtheta_deg * M_PI / 180.0);
  return run_replica(c, g, grid, 0, c.m_s_dimless * sc.mass_flow, c.tau_dimless * sc.time, {});
}

}  // namespace

TEST_CASE("hopper geometry: r0, w0, wall normals and bounds", "[hopper]") {
  const double theta = 15.0 * M_PI / 180.0;
  const HopperGeometry g(0.8, theta, 15.0, 2.0, 1.0);
  // r0 = D / (2 sin theta_w), w0 = D + 2 h0 tan theta_w (§3), from the definitions, not the code.
  CHECK(g.r0 == Approx(0.8 / (2.0 * 0.25881904510252074)).epsilon(1e-14));
  CHECK(g.top_width == Approx(0.8 + 2.0 * 15.0 * 0.2679491924311227).epsilon(1e-14));
  CHECK(g.y_exit == Approx(g.r0 * 0.9659258262890683).epsilon(1e-14));
  const auto walls = g.make_walls(test::spec_contact(0.5));
  REQUIRE(walls.size() == 5);
  // The orifice edges (x = ±D/2 at the exit) and the top corners (x = ±w0/2, h0 above) lie on the
  // walls' planes at the ends of their strips.
  const Vec3 edge_r = {0.4, g.y_exit, 0.0}, top_r = {0.5 * g.top_width, g.y_exit + 15.0, 0.0};
  const Vec3 edge_l = {-0.4, g.y_exit, 0.0}, top_l = {-0.5 * g.top_width, g.y_exit + 15.0, 0.0};
  const PlaneWall& R = walls[HopperGeometry::kRightWall];
  const PlaneWall& L = walls[HopperGeometry::kLeftWall];
  Vec3 del_unused;
  CHECK(std::fabs(dot(edge_r - R.point, R.normal)) < 1e-14);
  CHECK(std::fabs(dot(top_r - R.point, R.normal)) < 1e-12);
  CHECK(std::fabs(dot(edge_l - L.point, L.normal)) < 1e-14);
  CHECK(dot(edge_r - R.point, R.along) == Approx(R.s_lo).epsilon(1e-14));
  CHECK(dot(top_r - R.point, R.along) == Approx(R.s_hi).epsilon(1e-14));
  CHECK(dot(top_l - L.point, L.along) == Approx(L.s_hi).epsilon(1e-14));
  // Unit normals pointing into the wedge, perpendicular to the strip directions.
  for (const PlaneWall* w : {&R, &L}) {
    CHECK(dot(w->normal, w->normal) == Approx(1.0).epsilon(1e-15));
    CHECK(std::fabs(dot(w->normal, w->along)) < 1e-15);
    CHECK(dot(Vec3{0.0, 5.0, 0.0} - w->point, w->normal) > 0.0);
  }
  // A wall's normal makes theta_w with the horizontal (the wall itself theta_w with the vertical).
  CHECK(std::acos(std::fabs(R.normal.x)) == Approx(theta).epsilon(1e-12));
  // The gate: the exit plane, facing up, covering the whole orifice.
  const PlaneWall& G = walls[HopperGeometry::kGate];
  CHECK(G.point.y == g.y_exit);
  CHECK(G.normal.y == 1.0);
  CHECK(G.s_lo <= -0.4);
  CHECK(G.s_hi >= 0.4);
  // The rims: vertical, x = -+w0/2, facing in, from the walls' top corners upward.
  const PlaneWall& RR = walls[HopperGeometry::kRightRim];
  const PlaneWall& LR = walls[HopperGeometry::kLeftRim];
  CHECK(std::fabs(dot(top_r - RR.point, RR.normal)) < 1e-12);
  CHECK(std::fabs(dot(top_l - LR.point, LR.normal)) < 1e-12);
  CHECK(dot(top_r - RR.point, RR.along) == Approx(RR.s_lo).epsilon(1e-14));
  CHECK(dot(top_l - LR.point, LR.along) == Approx(LR.s_lo).epsilon(1e-14));
  CHECK(RR.s_hi > g.y_exit + 3.0 * 15.0);  // above the highest fill site
  CHECK(RR.normal.x == -1.0);
  CHECK(LR.normal.x == 1.0);
  // One-sided like every wall: behind a rim, outside the hopper, there is no contact.
  CHECK_FALSE(wall_branch(RR, {0.5 * g.top_width + 0.05, g.y_exit + 20.0, 0.0}, del_unused));
  CHECK_FALSE(wall_branch(LR, {-0.5 * g.top_width - 0.05, g.y_exit + 20.0, 0.0}, del_unused));
  // A particle just past the orifice edge, below the exit, touches only the edge line.
  Vec3 del;
  REQUIRE(wall_branch(R, {0.39, g.y_exit - 0.03, 0.0}, del));
  CHECK(std::sqrt(dot(del, del)) == Approx(std::hypot(0.01, 0.03)).epsilon(1e-9));
  // Just under the edge on the far side of the wall's plane: the zero-thickness plate's edge is
  // still the nearest point. Behind the face itself there is no contact (the walls are one-sided).
  REQUIRE(wall_branch(R, {0.41, g.y_exit - 0.03, 0.0}, del));
  CHECK(dot(Vec3{0.41, g.y_exit - 0.03, 0.0} - R.point, R.normal) < 0.0);
  CHECK(std::sqrt(dot(del, del)) == Approx(std::hypot(0.01, 0.03)).epsilon(1e-9));
  CHECK_FALSE(wall_branch(R, {0.6, g.y_exit + 0.5, 0.0}, del));
  // Polar coordinates about the apex and the hopper area under an arc.
  CHECK(HopperGeometry::radius(3.0, 4.0) == 5.0);
  CHECK(HopperGeometry::angle(g.r0 * std::sin(theta), g.r0 * std::cos(theta)) == Approx(theta).epsilon(1e-14));
  CHECK(g.area_below_arc(g.r0) == Approx(theta * g.r0 * g.r0 - 0.5 * 0.8 * g.y_exit).epsilon(1e-14));
  CHECK(g.arc_radius_for_area(g.area_below_arc(7.0)) == Approx(7.0).epsilon(1e-14));
}

TEST_CASE("hopper fill: non-overlapping, inside the wedge, clear of the walls", "[hopper]") {
  const HopperConfig c = tiny_config();
  const HopperGeometry g = geometry_of(c);
  const double r_s = shaping_radius(c, g, c.m_s_dimless * dimensionless_scales(c).mass_flow,
                                    c.tau_dimless * dimensionless_scales(c).time);
  const long n = hopper_fill_count(c, g, r_s);
  Rng rng(3);
  double top = 0;
  const HostParticles h = fill_hopper(c, g, n, rng, top);
  REQUIRE(h.n == n);
  const auto walls = g.make_walls(test::spec_contact(0.5));
  for (int i = 0; i < h.n; ++i) {
    const double r = h.radius(i);
    CHECK(2 * r >= 0.09 - 1e-15);
    CHECK(2 * r <= 0.11 + 1e-15);
    // Inside the wedge by more than a radius (the wall planes, and the top width above the walls).
    const Vec3 x = {h.x(i, 0), h.x(i, 1), h.x(i, 2)};
    CHECK(dot(x, walls[0].normal) > r);
    CHECK(dot(x, walls[1].normal) > r);
    CHECK(x.y - g.y_exit > r);
    CHECK(std::fabs(x.x) + r < 0.5 * g.top_width);
    CHECK(x.z >= 0.0);
    CHECK(x.z < c.thickness);
    for (int j = 0; j < i; ++j) {
      double dz = std::fabs(h.x(i, 2) - h.x(j, 2));
      dz = std::min(dz, c.thickness - dz);  // periodic along z
      const double d2 = std::pow(h.x(i, 0) - h.x(j, 0), 2) + std::pow(h.x(i, 1) - h.x(j, 1), 2) + dz * dz;
      if (d2 < std::pow(h.radius(i) + h.radius(j), 2)) FAIL("particles " << i << " and " << j << " overlap");
    }
  }
}

TEST_CASE("shaping removes exactly the particles with r > r_s", "[hopper]") {
  // Particles at known radii about the apex; radii straddling R by 1e-9 cm on both sides.
  const double R = 2.0;
  std::vector<test::Sphere> s;
  std::set<int> expected_kept;
  int id = 0;
  for (double r : {1.0, 1.5, R - 1e-9, R, R + 1e-9, 2.5, 3.0})
    for (double a : {-0.2, 0.0, 0.2}) {
      s.push_back({{r * std::sin(a), r * std::cos(a), 0.5 + 0.2 * (id % 3)}, {0, 0, 0}, {0, 0, 0}, 0.01});
      if (r <= R) expected_kept.insert(id);
      ++id;
    }
  EngineSettings settings = test::open_box(5.0, test::spec_contact(0.5));
  Simulation sim(settings, test::make_particles(s), {});
  sim.setup();
  long removed = 0;
  const double mass = remove_beyond_radius(sim, R, removed);
  const HostParticles h = to_host(sim.particles());
  std::set<int> kept;
  for (int i = 0; i < h.n; ++i) kept.insert(h.id(i));
  CHECK(kept == expected_kept);
  CHECK(removed == static_cast<long>(s.size() - expected_kept.size()));
  CHECK(mass == Approx(removed * sphere_mass(0.01, 2.5)).epsilon(1e-14));
}

TEST_CASE("startup fit recovers known m_s and tau from noisy synthetic data", "[hopper][fit]") {
  // Bins of 2 ms over 0.2 s of a start-up with m_s = 10 g/s, tau = 0.02 s and Gaussian noise of
  // 0.5 g/s. Over many noise draws the fitted values scatter about the truth with the spread the
  // fit's own standard errors claim: the mean pull is 0 within 3/sqrt(draws) and its rms is 1
  // within the statistical error of an rms over `draws` values.
  const double m_true = 10.0, tau_true = 0.02, sigma = 0.5, width = 0.002;
  Rng rng(11);
  const int draws = 400;
  double pull_m = 0, pull_m2 = 0, pull_t = 0, pull_t2 = 0;
  for (int d = 0; d < draws; ++d) {
    FlowBins b;
    for (int k = 0; k < 100; ++k) {
      const double t0 = k * width, t1 = t0 + width;
      // Box-Muller normal deviate.
      const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
      const double noise = sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
      b.t0.push_back(t0);
      b.t1.push_back(t1);
      b.rate.push_back(startup_bin_average(m_true, tau_true, t0, t1) + noise);
    }
    const StartupFit f = fit_startup(b, 0.05);  // a start 2.5x off
    REQUIRE(f.converged);
    const double pm = (f.m_s - m_true) / f.m_s_se, pt = (f.tau - tau_true) / f.tau_se;
    pull_m += pm, pull_m2 += pm * pm, pull_t += pt, pull_t2 += pt * pt;
    if (d == 0) {
      CHECK(std::fabs(f.m_s - m_true) < 4 * f.m_s_se);
      CHECK(std::fabs(f.tau - tau_true) < 4 * f.tau_se);
      CHECK(f.residual_rms == Approx(sigma).epsilon(0.25));
    }
  }
  const double bound_mean = 3.0 / std::sqrt(draws), bound_rms = 3.0 / std::sqrt(2.0 * draws);
  CHECK(std::fabs(pull_m / draws) < bound_mean);
  CHECK(std::fabs(pull_t / draws) < bound_mean);
  CHECK(std::fabs(std::sqrt(pull_m2 / draws) - 1.0) < bound_rms + 0.05);  // + the nonlinearity of tau's error
  CHECK(std::fabs(std::sqrt(pull_t2 / draws) - 1.0) < bound_rms + 0.05);
}

TEST_CASE("steady rate and its batch-means error", "[hopper][fit]") {
  // A constant rate of 4 g/s sampled every 1 ms: rate exact, error zero.
  std::vector<double> t, D;
  for (int k = 0; k <= 100; ++k) t.push_back(1e-3 * k), D.push_back(4.0 * 1e-3 * k);
  const SteadyRate s = steady_rate(t, D, 20, 100, 5);
  CHECK(s.rate == Approx(4.0).epsilon(1e-12));
  CHECK(s.se < 1e-10);
  CHECK(s.t_end - s.t_start == Approx(0.08).epsilon(1e-12));
  const MeanSe m = mean_and_se({1.0, 2.0, 3.0, 4.0});
  CHECK(m.mean == 2.5);
  CHECK(m.se == Approx(std::sqrt(5.0 / 3.0 / 4.0)).epsilon(1e-14));
}

TEST_CASE("statistics over replicas: failed fits are left out, one replica keeps its own error", "[hopper][fit]") {
  auto replica = [](double rate, double rate_se, bool converged, double m_s, double tau) {
    ReplicaFlow r;
    r.steady.rate = rate, r.steady.se = rate_se;
    r.fit.converged = converged, r.fit.m_s = m_s, r.fit.tau = tau, r.fit.m_s_se = 0.1 * m_s, r.fit.tau_se = 0.2 * tau;
    return r;
  };
  // Three replicas; the second fit failed (as a start-up with too few bins leaves m_s = tau = 0).
  const FlowOverReplicas a = flow_over_replicas({replica(4.0, 0.3, true, 5.0, 1.0), replica(5.0, 0.3, false, 0.0, 0.0),
                                                 replica(6.0, 0.3, true, 7.0, 3.0)});
  CHECK(a.steady_rate.n == 3);
  CHECK(a.steady_rate.mean == Approx(5.0).epsilon(1e-15));
  CHECK(a.steady_rate.se == Approx(std::sqrt(1.0 / 3.0)).epsilon(1e-14));  // sample sd 1 over sqrt(3)
  CHECK(a.m_s.n == 2);
  CHECK(a.m_s.mean == 6.0);
  CHECK(a.m_s.se == Approx(1.0).epsilon(1e-14));  // sample sd sqrt(2) over sqrt(2)
  CHECK(a.tau.mean == 2.0);
  // One converged fit among two replicas: the fit's own covariance error, not zero.
  const FlowOverReplicas b = flow_over_replicas({replica(4.0, 0.3, true, 5.0, 1.0), replica(5.0, 0.3, false, 0.0, 0.0)});
  CHECK(b.m_s.n == 1);
  CHECK(b.m_s.mean == 5.0);
  CHECK(b.m_s.se == 0.5);
  CHECK(b.tau.se == 0.2);
  CHECK(b.steady_rate.se == Approx(std::sqrt(0.5 / 2.0)).epsilon(1e-14));
  // A single replica: its batch-means error; no converged fit: no estimate at all.
  const FlowOverReplicas c = flow_over_replicas({replica(4.0, 0.3, false, 0.0, 0.0)});
  CHECK(c.steady_rate.mean == 4.0);
  CHECK(c.steady_rate.se == 0.3);
  CHECK(c.m_s.n == 0);
  CHECK(std::isnan(c.m_s.mean));
  CHECK(std::isnan(c.tau.se));
}

TEST_CASE("the default angular bins tile any wedge evenly, so the fields always fold", "[hopper][fields]") {
  const std::string base = read_config_file(std::string(KDEM_TEST_DATA) + "/../cli/hopper_tiny.toml");
  for (const double angle : {15.0, 12.5, 7.3, 40.0}) {
    std::string text = base;
    const std::string from = "wall_angle = 15.0", r_d = "free_surface_radius = 2.0";
    text.replace(text.find(from), from.size(), "wall_angle = " + std::to_string(angle));
    // r_d halfway up this wedge's walls (height 1.2 cm, orifice 0.8 cm).
    const double theta = angle * M_PI / 180.0, r0 = 0.4 / std::sin(theta);
    text.replace(text.find(r_d), r_d.size(), "free_surface_radius = " + std::to_string(r0 + 0.6 / std::cos(theta)));
    INFO("wall_angle = " << angle);
    const HopperConfig c = parse_hopper_config(text, "t.toml");
    const HopperGeometry g = geometry_of(c);
    const PolarGrid grid = PolarGrid::for_hopper(g, c.field_dr, c.field_dtheta_deg * M_PI / 180.0);
    CHECK(grid.spec.ntheta % 2 == 0);
    CHECK(c.field_dtheta_deg == angle / std::round(angle));  // the even tiling nearest to 1 degree
    FieldSums sums;
    sums.sums.assign(grid.volume.size() * kFieldQuantities, 1.0);
    PolarGrid folded;
    CHECK_NOTHROW(fold_about_centreline(sums, grid, folded));
    CHECK(folded.spec.ntheta == grid.spec.ntheta / 2);
  }
}

TEST_CASE("hopper replica: closed gate holds, bookkeeping is exact, flow starts when it opens", "[hopper][slow]") {
  const HopperConfig c = tiny_config();
  const HopperGeometry g = geometry_of(c);
  const Scales sc = dimensionless_scales(c);
  std::vector<std::string> labels;
  ProtocolHooks hooks;
  bool gate_held = true;
  hooks.snapshot = [&](const std::string& label, const HostParticles& p, double) {
    labels.push_back(label);
    // Until the gate opens nothing may be at or below the exit plane.
    if (label == "settled" || label == "shaped" || label == "static_end")
      for (int i = 0; i < p.n; ++i) gate_held = gate_held && p.x(i, 1) > g.y_exit;
  };
  const PolarGrid grid = PolarGrid::for_hopper(g, c.field_dr, c.field_dtheta_deg * M_PI / 180.0);
  const ReplicaResult r = run_replica(c, g, grid, 0, c.m_s_dimless * sc.mass_flow, c.tau_dimless * sc.time, hooks);
  REQUIRE(r.complete);
  CHECK(gate_held);
  CHECK(labels == std::vector<std::string>{"filled", "settled", "shaped", "static_end", "reshaped", "flow_end"});
  std::vector<std::string> phases;
  for (const auto& p : r.phases) phases.push_back(p.name);
  CHECK(phases == std::vector<std::string>{"fill", "settle", "shape", "static_collect", "startup", "reshape",
                                           "flow_collect", "close"});
  // The closed gate: no particle lost over settling and the static phase.
  for (const auto& p : r.phases)
    if (p.name == "settle" || p.name == "static_collect") CHECK(p.particles_end == p.particles_start);
  // Every inserted particle is accounted for, by count exactly and by mass to round-off.
  const MassBook& b = r.mass;
  CHECK(b.n_inserted == b.n_above_exit + b.n_below_exit + b.n_removed_below + b.n_removed_shaping);
  CHECK(b.inserted == Approx(b.above_exit + b.below_exit + b.removed_below + b.removed_shaping).epsilon(1e-12));
  CHECK(b.n_removed_below > 0);  // the flow reached the bottom of the domain
  // The discharge series (net mass across the exit plane) equals the mass that is now below it.
  CHECK(r.discharged.back() == Approx(b.below_exit + b.removed_below).epsilon(1e-12));
  // The flow collection ended once the surface had dropped: the target mass was discharged.
  CHECK(r.discharged[r.end_sample] - r.discharged[r.reshape_sample] >= r.collection_target_mass);
  CHECK(r.steady.rate > 0.0);
  CHECK(r.discharged.front() == 0.0);
  // Shaping removed particles beyond r_s, the reshape those beyond r_d < r_s.
  CHECK(r.r_d < r.r_s);
  CHECK(b.n_removed_shaping > 0);
}

TEST_CASE("a bed that does not settle in time stops the replica and names its most energetic particle",
          "[hopper]") {
  HopperConfig c = tiny_config();
  // Two settle checks after the fill: the poured bed is still moving.
  c.settle_min_time = 0.0;
  c.settle_max_time = 1.5 * c.settle_check_every * c.dt;
  const HopperGeometry g = geometry_of(c);
  const Scales sc = dimensionless_scales(c);
  const PolarGrid grid = PolarGrid::for_hopper(g, c.field_dr, c.field_dtheta_deg * M_PI / 180.0);
  try {
    (void)run_replica(c, g, grid, 0, c.m_s_dimless * sc.mass_flow, c.tau_dimless * sc.time, ProtocolHooks{});
    FAIL("the replica should have stopped in the settle phase");
  } catch (const ReplicaFailure& e) {
    const std::string m = e.what();
    INFO(m);
    CHECK(e.partial.stopped_in == "settle");
    CHECK_THAT(m, Catch::Contains("did not settle within protocol.settle_max_time"));
    CHECK_THAT(m, Catch::Contains("raise protocol.settle_max_time or protocol.settle_ke"));
    CHECK_THAT(m, Catch::Contains("Most energetic: particle id"));
    // Its share of the bed's kinetic energy is a fraction.
    const auto at = m.find(" of the bed's kinetic energy");
    REQUIRE(at != std::string::npos);
    const double share = std::stod(m.substr(m.rfind(' ', at - 1) + 1, at));
    CHECK(share > 0.0);
    CHECK(share <= 1.0 + 1e-12);
  }
}

TEST_CASE("the settle criterion can leave spin out: a particle spinning in place is not motion", "[hopper]") {
  // Two spheres: one moving at 2 cm/s, one spinning in place at 300 rad/s (about a contact normal
  // such a spin meets no resistance in this contact law).
  HostParticles h = make_host_particles(2);
  for (int i = 0; i < 2; ++i) {
    h.id(i) = i;
    h.radius(i) = 0.05;
    h.mass(i) = sphere_mass(0.05, 2.5);
  }
  h.v(0, 0) = 2.0;
  h.omega(1, 2) = 300.0;
  const double moving = 0.5 * h.mass(0) * 4.0;
  const double spinning = 0.5 * 0.4 * h.mass(1) * 0.05 * 0.05 * 300.0 * 300.0;
  CHECK(host_translational_energy(h) == Approx(moving).epsilon(1e-15));
  CHECK(host_kinetic_energy(h) == Approx(moving + spinning).epsilon(1e-15));
  const std::string base = read_config_file(std::string(KDEM_TEST_DATA) + "/../cli/hopper_tiny.toml");
  CHECK_FALSE(parse_hopper_config(base, "t.toml").settle_translational_only);
  std::string text = base;
  const auto at = text.find("[protocol]");
  REQUIRE(at != std::string::npos);
  text.insert(at + std::string("[protocol]").size(), "\nsettle_energy = \"translational\"");
  CHECK(parse_hopper_config(text, "t.toml").settle_translational_only);
}

TEST_CASE("removals far apart: particles wait below the removal plane, inside the box", "[hopper][slow]") {
  // Between removals 10,000 steps (0.03 s) apart, discharged particles fall centimetres below the
  // removal plane; the box must reach down that far, or a health check takes them for an escape
  // and the replica fails (as it did with a box 2 d_p below the plane).
  const ReplicaResult r = run_replica_0(tiny_config_with("remove_every = 50", "remove_every = 10000"));
  REQUIRE(r.complete);
  const MassBook& b = r.mass;
  CHECK(b.n_removed_below > 0);
  CHECK(b.n_inserted == b.n_above_exit + b.n_below_exit + b.n_removed_below + b.n_removed_shaping);
  CHECK(r.discharged.back() == Approx(b.below_exit + b.removed_below).epsilon(1e-12));
}

TEST_CASE("a fill standing above the walls stays inside the hopper while it settles", "[hopper][slow]") {
  // The tiny hopper with a 6 d_p orifice: the fill for its shaping radius stands above the walls,
  // and before the rims existed a particle splashed over the top of a wall during the settle and
  // failed the replica as a leak (kdem sweep, orifice_width = 0.6).
  const HopperConfig c = tiny_config_with("orifice_width = 0.8", "orifice_width = 0.6");
  const HopperGeometry g = geometry_of(c);
  const Scales sc = dimensionless_scales(c);
  double top = 0;
  Rng rng(1);
  (void)fill_hopper(c, g, hopper_fill_count(c, g, shaping_radius(c, g, c.m_s_dimless * sc.mass_flow, c.tau_dimless * sc.time)),
                    rng, top);
  REQUIRE(top > g.y_exit + g.height);  // the loose fill does stand above the walls
  const ReplicaResult r = run_replica_0(c);
  REQUIRE(r.complete);
  const MassBook& b = r.mass;
  CHECK(b.n_inserted == b.n_above_exit + b.n_below_exit + b.n_removed_below + b.n_removed_shaping);
}

TEST_CASE("hopper config errors name the key, the value and the range", "[hopper][config]") {
  const std::string base = read_config_file(std::string(KDEM_TEST_DATA) + "/../cli/hopper_tiny.toml");
  auto error_of = [&](const std::string& from, const std::string& to) {
    std::string text = base;
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    try {
      parse_hopper_config(text, "t.toml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of("wall_angle = 15.0", "wall_angle = 95.0"), Catch::Contains("wall_angle") && Catch::Contains("95"));
  CHECK_THAT(error_of("orifice_width = 0.8", "orifice_width = 0.1"), Catch::Contains("orifice_width"));
  CHECK_THAT(error_of("free_surface_radius = 2.0", "free_surface_radius = 9.0"),
             Catch::Contains("free_surface_radius") && Catch::Contains("9"));
  CHECK_THAT(error_of("flow_bin = 0.0009", "flow_bin = 0.00095"), Catch::Contains("flow_bin"));
  CHECK_THAT(error_of("replicas = 2", "replicas = 0"), Catch::Contains("replicas"));
  CHECK_THAT(error_of("surface_drop = 0.2", "surfac_drop = 0.2"), Catch::Contains("surface_drop"));
  CHECK_THAT(error_of("dt = 3e-6", "dt = 1e-5"), Catch::Contains("dt"));
}
