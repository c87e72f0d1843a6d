// Bad input (issue 5): a table of malformed configs, each with the words its message must contain
// (the key, the offending value, what is allowed). Every one is a ConfigError (exit status 2 in the
// app), never a crash or a silently accepted value.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "kdem/config_reader.hpp"
#include "kdem/hopper_config.hpp"
#include "kdem/scene_config.hpp"
#include "fuzz/load_config_text.hpp"
#include "test_data_dir.hpp"

using namespace kdem;

namespace {

struct BadConfig {
  const char* scene;    // "box" (tests/cli/determinism.toml) or "hopper" (tests/cli/hopper_tiny.toml)
  const char* find;     // text replaced in the base config ("" appends `replace`)
  const char* replace;
  std::vector<const char*> expect;  // substrings of the message
};

std::string base(const std::string& scene) {
  return read_config_file(std::string(KDEM_TEST_DATA) + "/../cli/" +
                          (scene == "box" ? "determinism.toml" : "hopper_tiny.toml"));
}

std::string parse_error(const std::string& scene, const std::string& text) {
  try {
    if (scene == "box")
      parse_scene_config(text, "bad.toml");
    else
      parse_hopper_config(text, "bad.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("malformed configs give messages naming the key, the value and the allowed range", "[config]") {
  const std::vector<BadConfig> table = {
      // Syntax and types.
      {"box", "steps = 4000", "steps = = 4000", {"bad.toml:4:9", "TOML syntax"}},
      {"box", "steps = 4000", "steps = \"many\"", {"[run].steps", "many", "integer"}},
      {"box", "count = 240", "count = 2.5", {"[particles].count", "2.5"}},
      {"box", "mu = 0.5", "mu = true", {"[contact].mu", "true", "number"}},
      {"box", "hi = [1.0, 1.5, 0.4]", "hi = [1.0, 1.5]", {"[domain].hi", "3"}},
      {"box", "periodic = [false, false, true]", "periodic = [0, 0, 1]", {"[domain].periodic"}},
      // Missing required keys and unknown keys.
      {"box", "steps = 4000", "", {"[run].steps", "missing"}},
      {"box", "count = 240", "cuont = 240", {"[particles].count", "missing", "cuont", "misspelling"}},
      {"box", "[contact]", "[contacts]", {"contacts", "contact"}},
      {"hopper", "orifice_width = 0.8", "", {"[hopper].orifice_width", "missing"}},
      {"hopper", "surface_drop = 0.2", "surfac_drop = 0.2", {"[protocol].surface_drop", "the default", "surfac_drop"}},
      // Non-positive sizes, counts and times.
      {"box", "dt = 1e-6", "dt = 0.0", {"[run].dt", "0", "> 0"}},
      {"box", "dt = 1e-6", "dt = -1e-6", {"[run].dt", "-1e-06"}},
      {"box", "count = 240", "count = 0", {"[particles].count", "0"}},
      {"box", "[particles]", "[particles]\ndiameter = -0.1", {"[particles].diameter", "-0.1"}},
      {"box", "skin = 0.01", "skin = 0.0", {"[neighbor].skin", "0"}},
      {"hopper", "thickness = 0.3", "thickness = 0.0", {"[hopper].thickness", "0"}},
      {"hopper", "replicas = 2", "replicas = 0", {"[run].replicas", "0"}},
      {"hopper", "height = 1.2", "height = -1.2", {"[hopper].height", "-1.2"}},
      // Infinity and values whose derived counts would overflow.
      {"box", "dt = 1e-6", "dt = inf", {"[run].dt", "inf"}},
      {"box", "mu = 0.5", "mu = nan", {"[contact].mu", "nan"}},
      {"hopper", "static_time = 0.003", "static_time = inf", {"[protocol].static_time", "inf"}},
      {"hopper", "static_time = 0.003", "static_time = 1e7", {"[protocol].static_time", "1e+07", "1e+06"}},
      {"hopper", "tau_dimless = 0.5", "tau_dimless = 1e12", {"[protocol].startup_taus", "steps"}},
      {"hopper", "[run]", "[run]\nhealth_every = 3000000000", {"[run].health_every", "3000000000"}},
      {"box", "[run]", "[run]\ncheckpoint_interval = -60.0", {"[run].checkpoint_interval", "-60", ">= 0"}},
      {"box", "[run]", "[run]\ncheckpoint_interval = inf", {"[run].checkpoint_interval", "inf"}},
      {"hopper", "height = 1.2", "height = 1e5", {"hopper.height", "particles"}},
      // A field grid the analysis cannot fold about the centreline.
      {"hopper", "[fields]", "[fields]\ndtheta = 2.0", {"[fields].dtheta", "15 angular bins", "even"}},
      // Friction, polydispersity and densities out of range.
      {"box", "mu = 0.5", "mu = -0.1", {"[contact].mu", "-0.1", ">= 0"}},
      {"hopper", "wall_mu = 0.5", "wall_mu = -0.5", {"[hopper].wall_mu", "-0.5"}},
      {"box", "[particles]", "[particles]\npolydispersity = 1.0", {"[particles].polydispersity", "1", "[0, 1)"}},
      {"hopper", "density = 2.5", "density = 0", {"[particles].density", "0"}},
      // Geometry that cannot exist.
      {"hopper", "wall_angle = 15.0", "wall_angle = 0.0", {"[hopper].wall_angle", "0"}},
      {"hopper", "wall_angle = 15.0", "wall_angle = 95.0", {"[hopper].wall_angle", "95"}},
      {"hopper", "orifice_width = 0.8", "orifice_width = 0.1", {"[hopper].orifice_width", "largest particle"}},
      {"hopper", "free_surface_radius = 2.0", "free_surface_radius = 1.0", {"[protocol].free_surface_radius", "1"}},
      {"hopper", "free_surface_radius = 2.0", "free_surface_radius = 9.0", {"[protocol].free_surface_radius", "9"}},
      {"hopper", "below_exit = 0.2", "below_exit = 0.05", {"[hopper].below_exit", "2 diameters"}},
      {"box", "hi = [1.0, 1.5, 0.4]", "hi = [-1.0, 1.5, 0.4]", {"[domain].hi", "lo"}},
      {"box", "insert_lo = [0.0, 0.06, 0.0]", "insert_lo = [0.0, 2.0, 0.0]", {"insert"}},
      {"box", "normal = [0.0, 1.0, 0.0]", "normal = [0.0, 0.0, 0.0]", {"walls", "normal", "direction"}},
      // Contradictory options.
      {"hopper", "flow_bin = 0.0009", "flow_bin = 0.00095", {"[protocol].flow_bin", "whole number"}},
      {"hopper", "settle_min_time = 0.02", "settle_min_time = 0.9", {"[protocol].settle_max_time"}},
      {"hopper", "settle_min_time = 0.02", "settle_min_time = 0.02\nsettle_energy = \"spin\"",
       {"[protocol].settle_energy", "spin", "translational"}},
      {"hopper", "[contact]", "[contact]\nkt = 0.0", {"[contact].kt", "mu"}},
      {"hopper", "bulk_hi = 4.0", "bulk_hi = 0.1", {"[analysis].bulk_hi", "0.1"}},
      {"hopper", "bulk_hi = 4.0", "bulk_hi = 5.0", {"[analysis].bulk_hi", "5", "free surface", "free_surface_radius"}},
      {"hopper", "bulk_lo = 0.5\nbulk_hi = 4.0", "", {"[analysis].bulk_lo", "20 (the default)", "free surface"}},
      // A time step beyond stability.
      {"box", "dt = 1e-6", "dt = 2e-5", {"[run].dt", "2e-05", "collision time"}},
      {"hopper", "dt = 3e-6", "dt = 1e-5", {"[run].dt", "collision time"}},
      {"hopper", "[contact]", "[contact]\ngamma_n = 1e9", {"[contact].gamma_n", "overdamped"}},
      // The wrong scene kind.
      {"hopper", "scene = \"hopper\"", "scene = \"silo\"", {"scene"}},
  };
  int checked = 0;
  for (const BadConfig& b : table) {
    std::string text = base(b.scene);
    const std::string find = b.find;
    const auto at = text.find(find);
    INFO("case: " << b.scene << ": '" << b.find << "' -> '" << b.replace << "'");
    REQUIRE(at != std::string::npos);
    text.replace(at, find.size(), b.replace);
    const std::string message = b.scene == std::string("hopper") && std::string(b.replace).find("silo") != std::string::npos
                                    ? [&] {
                                        try {
                                          config_scene_kind(text, "bad.toml");
                                        } catch (const ConfigError& e) {
                                          return std::string(e.what());
                                        }
                                        return std::string("(accepted)");
                                      }()
                                    : parse_error(b.scene, text);
    INFO("message: " << message);
    CHECK(message != "(accepted)");
    for (const char* e : b.expect) CHECK_THAT(message, Catch::Contains(e));
    ++checked;
  }
  CHECK(checked >= 30);
}

TEST_CASE("the resolved config reads back as itself, every float to the last bit", "[config]") {
  for (const char* scene : {"box", "hopper"}) {
    const std::string text = base(scene);
    const std::string once = std::string(scene) == "box" ? parse_scene_config(text, "a.toml").resolved_toml
                                                         : parse_hopper_config(text, "a.toml").resolved_toml;
    const std::string twice = std::string(scene) == "box" ? parse_scene_config(once, "b.toml").resolved_toml
                                                          : parse_hopper_config(once, "b.toml").resolved_toml;
    INFO(once);
    CHECK(once == twice);
  }
  // Values that need all 17 digits, tiny and huge magnitudes, and the TOML forms of special values.
  toml::table t;
  t.insert("third", 1.0 / 3.0);
  t.insert("tiny", 1e-300);
  t.insert("dt", 1e-6);
  t.insert("whole", 2.0);
  t.insert("neg", -0.1);
  t.insert("name", "a \"quoted\"\\ text\n");
  toml::table sub;
  sub.insert("xs", toml::array{0.1, -981.0, 3e22});
  t.insert("sub", sub);
  const std::string text = to_toml_string(t);
  INFO(text);
  const auto back = parse_toml(text, "round.toml");
  CHECK(back->get("third")->value<double>().value() == 1.0 / 3.0);
  CHECK(back->get("tiny")->value<double>().value() == 1e-300);
  CHECK(back->get("dt")->value<double>().value() == 1e-6);
  CHECK(back->get("whole")->is_floating_point());
  CHECK(back->get("neg")->value<double>().value() == -0.1);
  CHECK(back->get("name")->value<std::string>().value() == "a \"quoted\"\\ text\n");
  const auto* xs = back->get("sub")->as_table()->get("xs")->as_array();
  REQUIRE(xs);
  CHECK(xs->get(2)->value<double>().value() == 3e22);
  CHECK(to_toml_string(*back) == text);
}

// Inputs the config fuzzer (tests/fuzz/, scripts/fuzz-config) found to reach undefined behaviour
// or an assertion inside toml++ 3.3, kept as regressions: each must come back as a ConfigError (or
// load), never as another exception or a sanitizer report (scripts/test-sanitizers).
TEST_CASE("inputs the config fuzzer found are ConfigErrors", "[config][fuzz]") {
  const std::string dir = std::string(KDEM_TEST_DATA) + "/../fuzz/regressions/";
  auto outcome = [&](const std::string& file) -> std::string {
    try {
      test::load_config_text(read_config_file(dir + file), file);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  CHECK_THAT(outcome("degree_sign.toml"), Catch::Contains("degree_sign.toml:3:") && Catch::Contains("non-ASCII"));
  CHECK_THAT(outcome("non_ascii_value.toml"), Catch::Contains("non-ASCII"));
  CHECK_THAT(outcome("table_header_dot.toml"), Catch::Contains("TOML syntax"));
  // Non-ASCII in comments stays legal (toml++ never sees it).
  CHECK_THAT(outcome("non_ascii_comment.toml"), !Catch::Contains("non-ASCII"));
  // Every input kept there, whatever it is, is a ConfigError or a config (outcome() lets any other
  // exception escape, which fails the test).
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    INFO(entry.path());
    CHECK_NOTHROW(outcome(entry.path().filename().string()));
  }
}

TEST_CASE("a time step that resolves collisions only coarsely is accepted with a warning", "[config]") {
  // tests/cli/hopper_tiny.toml runs at dt = 3e-6 s, 1/14 of the smallest pair's collision time.
  auto dt_warnings = [](const HopperConfig& c) {
    std::vector<std::string> w;
    for (const std::string& s : c.warnings)
      if (s.find("[run].dt") != std::string::npos) w.push_back(s);
    return w;
  };
  const HopperConfig coarse = parse_hopper_config(base("hopper"), "tiny.toml");
  REQUIRE(dt_warnings(coarse).size() == 1);
  CHECK_THAT(dt_warnings(coarse)[0], Catch::Contains("[run].dt = 3e-06") && Catch::Contains("coarsely"));
  std::string fine = base("hopper");
  fine.replace(fine.find("dt = 3e-6"), 9, "dt = 1e-6");
  CHECK(dt_warnings(parse_hopper_config(fine, "fine.toml")).empty());  // the paper's 1/43
}

TEST_CASE("a bulk range above the flowing bed's free surface is refused, or warned of when the surface "
          "falls below it during collection", "[config]") {
  // tests/cli/hopper_tiny.toml: r0 = 1.5455 cm, r_d = 2.0 cm, surface_drop = 0.2 cm, d_p = 0.1 cm: the
  // flowing bed reaches 4.545 d_p above the exit at the start of flow collection, 2.545 at its end.
  const HopperConfig tiny = parse_hopper_config(base("hopper"), "tiny.toml");  // bulk_hi = 4.0
  bool warned = false;
  for (const std::string& w : tiny.warnings)
    warned = warned || (w.find("[analysis].bulk_hi = 4") != std::string::npos && w.find("2.54") != std::string::npos);
  CHECK(warned);
  std::string text = base("hopper");
  text.replace(text.find("bulk_hi = 4.0"), 13, "bulk_hi = 2.5");
  for (const std::string& w : parse_hopper_config(text, "t.toml").warnings) CHECK(w.find("bulk_hi") == std::string::npos);
  // Without [analysis].bulk_hi the default (80) is cut at the surface at the end of collection.
  text.replace(text.find("bulk_hi = 2.5"), 13, "");
  CHECK(parse_hopper_config(text, "t.toml").bulk_hi == 2.5);
}
