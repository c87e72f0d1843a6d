// The pieces of `kdem sweep`: a case's config is the base config with one value replaced, the
// --vary argument is read strictly, and the Beverloo fit recovers C and k with honest errors.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include "kdem/beverloo_fit.hpp"
#include "kdem/config_error.hpp"
#include "kdem/config_patch.hpp"
#include "kdem/hopper_config.hpp"
#include "kdem/hopper_sweep.hpp"
#include "test_data_dir.hpp"

using namespace kdem;

namespace {

std::string tiny_text() { return read_config_file(std::string(KDEM_TEST_DATA) + "/../cli/hopper_tiny.toml"); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("a sweep case's config is the base config with one value replaced", "[sweep][config]") {
  const std::string base = tiny_text();
  const HopperConfig b = parse_hopper_config(base, "tiny");
  const HopperConfig c = parse_hopper_config(config_with_value(base, "tiny", "hopper.orifice_width", 0.7), "case");
  CHECK(c.orifice_width == 0.7);
  // Everything else as in the base: only the replaced line differs in the resolved config.
  HopperConfig back = parse_hopper_config(config_with_value(base, "tiny", "hopper.orifice_width", 0.8), "case");
  CHECK(back.resolved_toml == b.resolved_toml);
  // An integral value is an integer (replicas must be one, number keys take one); a key the base
  // leaves out is added, in a table the base leaves out too.
  CHECK(parse_hopper_config(config_with_value(base, "tiny", "run.replicas", 3), "case").replicas == 3);
  CHECK(parse_hopper_config(config_with_value(base, "tiny", "hopper.height", 2), "case").height == 2.0);
  CHECK(parse_hopper_config(config_with_value(base, "tiny", "protocol.settle_ke", 2e-3), "case").settle_ke == 2e-3);
  const std::string without_fields = base.substr(0, base.find("[fields]")) + base.substr(base.find("[analysis]"));
  CHECK(parse_hopper_config(config_with_value(without_fields, "tiny", "fields.sample_every", 300), "case").field_sample_every ==
        300);
  // Malformed keys are refused here; unknown keys and bad values by the config reader, as usual.
  CHECK_THAT(error_of([&] { config_with_value(base, "tiny", "orifice_width", 0.7); }), Catch::Contains("table.key"));
  CHECK_THAT(error_of([&] { config_with_value(base, "tiny", "hopper.orifice_width.x", 0.7); }),
             Catch::Contains("table.key"));
  CHECK_THAT(error_of([&] { config_with_value(base, "tiny", "scene.x", 0.7); }), Catch::Contains("not a table"));
  CHECK_THAT(error_of([&] { parse_hopper_config(config_with_value(base, "tiny", "hopper.orifise_width", 0.7), "c"); }),
             Catch::Contains("orifise_width"));
  CHECK_THAT(error_of([&] { parse_hopper_config(config_with_value(base, "tiny", "hopper.wall_angle", 95), "c"); }),
             Catch::Contains("wall_angle") && Catch::Contains("95"));
}

TEST_CASE("--vary is table.key=v1,v2,... with finite numbers", "[sweep][config]") {
  const SweepParameter p = parse_sweep_parameter("hopper.orifice_width=0.6,0.8,1e0");
  CHECK(p.key == "hopper.orifice_width");
  CHECK(p.values == std::vector<double>{0.6, 0.8, 1.0});
  for (const char* bad : {"hopper.orifice_width", "=0.6", "hopper.orifice_width=", "hopper.orifice_width=0.6,,0.8",
                          "hopper.orifice_width=0.6x", "hopper.orifice_width=inf", "hopper.orifice_width=nan"}) {
    INFO(bad);
    CHECK_THAT(error_of([&] { parse_sweep_parameter(bad); }), Catch::Contains("--vary") && Catch::Contains(bad));
  }
}

TEST_CASE("--with moves a second key with a --vary, value for value", "[sweep][config]") {
  // hopper-study.md §8's wedge-angle cases hold r0 at its base value: D = 2 r0 sin theta_w.
  const std::string base = tiny_text();
  const HopperConfig b = parse_hopper_config(base, "tiny");
  const double pi = std::acos(-1.0);
  const double r0 = b.orifice_width / (2.0 * std::sin(b.wall_angle_deg * pi / 180.0));
  const std::vector<double> angles = {10.0, 15.0, 20.0}, margins = {0.25, 0.2, 0.15};
  std::string widths;
  for (double a : angles) {
    char w[40];
    std::snprintf(w, sizeof w, "%s%.17g", widths.empty() ? "" : ",", 2.0 * r0 * std::sin(a * pi / 180.0));
    widths += w;
  }
  SweepParameter angle = parse_sweep_parameter("hopper.wall_angle=10,15,20");
  add_co_varied_key(angle, "hopper.orifice_width=" + widths);
  add_co_varied_key(angle, "protocol.fill_margin=0.25,0.2,0.15");
  const std::vector<SweepCasePlan> plan = plan_hopper_sweep(base, "tiny", {angle});
  REQUIRE(plan.size() == 3);
  for (size_t i = 0; i < plan.size(); ++i) {
    const HopperConfig& c = plan[i].config;
    CHECK(plan[i].key == "hopper.wall_angle");
    CHECK(plan[i].value == angles[i]);
    REQUIRE(plan[i].with.size() == 2);
    CHECK(plan[i].with[0].key == "hopper.orifice_width");
    CHECK(plan[i].with[1].value == margins[i]);
    CHECK(c.wall_angle_deg == angles[i]);
    CHECK(c.fill_margin == plan[i].with[1].value);
    CHECK(c.orifice_width / (2.0 * std::sin(c.wall_angle_deg * pi / 180.0)) == Approx(r0).epsilon(1e-14));
  }
  // The middle case is the base config (the widths' text reads back to 0.8 within round-off).
  CHECK(plan[1].config.orifice_width == Approx(b.orifice_width).epsilon(1e-15));
  // Refused, naming --with and the argument: another count of values, a key already varied, a
  // malformed argument.
  SweepParameter p = parse_sweep_parameter("hopper.wall_angle=15,16,17");
  CHECK_THAT(error_of([&] { add_co_varied_key(p, "hopper.orifice_width=0.6,0.8"); }),
             Catch::Contains("--with 'hopper.orifice_width=0.6,0.8'") && Catch::Contains("2 values") &&
                 Catch::Contains("has 3"));
  CHECK_THAT(error_of([&] { add_co_varied_key(p, "hopper.wall_angle=1,2,3"); }),
             Catch::Contains("--with") && Catch::Contains("already"));
  add_co_varied_key(p, "hopper.wall_mu=0.1,0.2,0.3");
  CHECK_THAT(error_of([&] { add_co_varied_key(p, "hopper.wall_mu=0.4,0.5,0.6"); }), Catch::Contains("already"));
  CHECK_THAT(error_of([&] { add_co_varied_key(p, "hopper.wall_mu=0.4,x,0.6"); }),
             Catch::Contains("--with") && Catch::Contains("'x'"));
  // A value the reader refuses names the whole case.
  add_co_varied_key(p, "hopper.height=1.2,1.2,-1");
  CHECK_THAT(error_of([&] { plan_hopper_sweep(base, "tiny", {p}); }),
             Catch::Contains("height") && Catch::Contains("hopper.wall_angle=17+hopper.wall_mu=0.3+hopper.height=-1"));
}

TEST_CASE("the Beverloo fit recovers C and k, and its errors match the scatter of noisy data", "[sweep][fit]") {
  const double C = 0.62, k = 1.4;
  const std::vector<double> D = {6, 8, 10, 12, 14}, G = {3.1, 2.9, 3.3, 3.0, 2.7};
  std::vector<double> m(D.size()), se(D.size());
  for (size_t i = 0; i < D.size(); ++i) m[i] = C * G[i] * std::pow(D[i] - k, 1.5), se[i] = 0.01 * m[i];
  // Exact data: the line through them is exact.
  const BeverlooFit exact = fit_beverloo(D, m, se, G);
  CHECK(exact.C.value == Approx(C).epsilon(1e-12));
  CHECK(exact.k.value == Approx(k).epsilon(1e-12));
  // Noisy data (1 % Gaussian on m, the se given): over many draws the fitted C and k scatter by
  // their reported standard errors, and centre on the truth within that scatter / sqrt(draws).
  // (The fit scales its covariance by the reduced chi^2 when above 1, which inflates the errors
  // of draws that scatter more than their se; at 3 dof that is a mean factor of about 1.2.)
  std::mt19937_64 gen(2026);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int draws = 2000;
  double sum_C = 0, sum_C2 = 0, sum_k = 0, sum_k2 = 0, se_C = 0, se_k = 0;
  for (int t = 0; t < draws; ++t) {
    std::vector<double> mn(m);
    for (size_t i = 0; i < m.size(); ++i) mn[i] += se[i] * noise(gen);
    const BeverlooFit f = fit_beverloo(D, mn, se, G);
    sum_C += f.C.value, sum_C2 += f.C.value * f.C.value, sum_k += f.k.value, sum_k2 += f.k.value * f.k.value;
    se_C += f.C.se, se_k += f.k.se;
  }
  const double mean_C = sum_C / draws, mean_k = sum_k / draws;
  const double sd_C = std::sqrt(sum_C2 / draws - mean_C * mean_C), sd_k = std::sqrt(sum_k2 / draws - mean_k * mean_k);
  CHECK(std::fabs(mean_C - C) < 4 * sd_C / std::sqrt(draws) + 1e-3 * sd_C);
  CHECK(std::fabs(mean_k - k) < 4 * sd_k / std::sqrt(draws) + 1e-3 * sd_k);
  // The mean reported se against the scatter: between 1 (no inflation) and 1.5.
  CHECK(se_C / draws / sd_C > 0.9);
  CHECK(se_C / draws / sd_C < 1.5);
  CHECK(se_k / draws / sd_k > 0.9);
  CHECK(se_k / draws / sd_k < 1.5);
  // Fewer than three usable cases: no fit.
  const BeverlooFit two = fit_beverloo({6, 8, 10}, {m[0], m[1], NAN}, {se[0], se[1], se[2]}, {G[0], G[1], G[2]});
  CHECK(std::isnan(two.C.value));
  CHECK(std::isnan(two.k.value));
}
