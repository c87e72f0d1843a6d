// A box-scene run stopped and resumed from its checkpoint writes the files of a run that never
// stopped, byte for byte; a checkpoint that does not belong to the config or the output is refused.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "kdem/config_error.hpp"
#include "kdem/hopper_config.hpp"
#include "kdem/run_checkpoint.hpp"
#include "kdem/runner.hpp"
#include "kdem/scene_config.hpp"
#include "test_data_dir.hpp"

using namespace kdem;
namespace fs = std::filesystem;

namespace {

std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The determinism pour (240 frictional spheres, floor and side walls, 4000 steps, thermo every 500,
// snapshots every 2000) with the right wall switched off at step 1500 and on again at 3000, so that
// a resume has to carry the toggles, the wall history and the pair history over.
SceneConfig pour(uint64_t seed = 11) {
  std::string text = read_config_file(std::string(KDEM_TEST_DATA) + "/../cli/determinism.toml");
  text += "toggle_at = [0.0015, 0.003]\n";  // the last table in the file is the right wall
  const size_t at = text.find("seed = 11");
  REQUIRE(at != std::string::npos);
  text.replace(at, 9, "seed = " + std::to_string(seed));
  SceneConfig c = parse_scene_config(text, "determinism.toml + toggles");
  REQUIRE(c.walls.back().name == "right");
  REQUIRE(c.walls.back().toggle_at.size() == 2);
  REQUIRE(c.seed == seed);
  return c;
}

RunOptions options_in(const fs::path& dir) {
  RunOptions o;
  o.out_dir = dir.string();
  o.progress = false;
  return o;
}

}  // namespace

TEST_CASE("a box run stopped twice and resumed writes the files of a run that never stopped", "[engine][cli]") {
  const fs::path root = fs::temp_directory_path() / ("kdem-resume-" + std::to_string(getpid()));
  fs::remove_all(root);
  const SceneConfig c = pour();
  REQUIRE(c.steps == 4000);

  const RunResult whole = run_scene(c, options_in(root / "whole"));
  REQUIRE_FALSE(whole.interrupted);
  CHECK_FALSE(fs::exists(run_checkpoint_path((root / "whole").string())));  // complete: none left

  // Stopped at 1234 (between thermo lines, before the first toggle)...
  RunOptions o = options_in(root / "split");
  o.stop_after_step = 1234;
  const RunResult first = run_scene(c, o);
  CHECK(first.interrupted);
  CHECK(first.steps == 1234);
  const std::string checkpoint = run_checkpoint_path(o.out_dir);
  REQUIRE(fs::exists(checkpoint));
  CHECK(read_run_checkpoint(checkpoint).engine.step == 1234);
  fs::copy_file(checkpoint, root / "at_1234.h5");
  // ... resumed and stopped again at 2600 (past a toggle and a snapshot)...
  o.resume = true;
  o.stop_after_step = 2600;
  const RunResult second = run_scene(c, o);
  CHECK(second.interrupted);
  CHECK(second.resumed_from_step == 1234);
  CHECK(second.steps == 2600);
  // ... and resumed to the end.
  o.stop_after_step = 0;
  const RunResult third = run_scene(c, o);
  CHECK_FALSE(third.interrupted);
  CHECK(third.resumed_from_step == 2600);
  CHECK(third.steps == c.steps);
  CHECK_FALSE(fs::exists(checkpoint));

  // As if the run had been killed after its checkpoint at 1234 and gone on writing thermo lines and
  // a snapshot past it: the resume drops those lines and rewrites the snapshot.
  fs::create_directories(root / "killed");
  for (const char* name : {"thermo.csv", "particles_000000000.csv", "particles_000002000.csv"})
    fs::copy_file(root / "split" / name, root / "killed" / name);
  fs::copy_file(root / "at_1234.h5", run_checkpoint_path((root / "killed").string()));
  RunOptions k = options_in(root / "killed");
  k.resume = true;
  const RunResult killed = run_scene(c, k);
  CHECK(killed.resumed_from_step == 1234);
  CHECK(killed.steps == c.steps);

  const std::string thermo = file_text(root / "whole" / "thermo.csv");
  CHECK(std::count(thermo.begin(), thermo.end(), '\n') == 1 + 1 + 8);  // header, step 0, every 500 steps
  for (const char* name : {"thermo.csv", "particles_000000000.csv", "particles_000002000.csv",
                           "particles_000004000.csv", "particles_final.csv", "config.resolved.toml"}) {
    INFO(name);
    const std::string expected = file_text(root / "whole" / name);
    REQUIRE_FALSE(expected.empty());
    CHECK(file_text(root / "split" / name) == expected);
    CHECK(file_text(root / "killed" / name) == expected);
  }
  const std::string run = file_text(root / "split" / "run.json");
  CHECK_THAT(run, Catch::Contains("\"complete\": true") && Catch::Contains("\"resumed_from_step\": 2600"));
  CHECK_THAT(file_text(root / "whole" / "run.json"), Catch::Contains("\"resumed_from_step\": null"));

  // A complete run has nothing to resume, and says why.
  try {
    run_scene(c, o);
    FAIL("resumed a complete run");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::Contains("no checkpoint") && Catch::Contains("complete"));
  }
  fs::remove_all(root);
}

TEST_CASE("a box run refuses to resume a checkpoint of another config or a shortened thermo file", "[engine][cli]") {
  const fs::path root = fs::temp_directory_path() / ("kdem-resume-refused-" + std::to_string(getpid()));
  fs::remove_all(root);
  const SceneConfig c = pour();
  RunOptions o = options_in(root);
  o.stop_after_step = 300;
  REQUIRE(run_scene(c, o).interrupted);
  o.resume = true;
  o.stop_after_step = 0;
  try {
    run_scene(pour(12), o);  // another seed
    FAIL("resumed with another config");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::Contains("different configuration") && Catch::Contains("config.resolved.toml"));
  }
  fs::resize_file(root / "thermo.csv", 10);
  try {
    run_scene(c, o);
    FAIL("resumed onto a shortened thermo.csv");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::Contains("thermo.csv") && Catch::Contains("shorter"));
  }
  fs::remove_all(root);
}
