#pragma once
// The scene a `kdem run` config describes: box, particles and how to insert them, contact law,
// walls, neighbour settings and the run length. Loaded and validated from TOML.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace kdem {

struct WallConfig {
  std::string name;
  std::array<double, 3> point{};
  std::array<double, 3> normal{};  // normalised on load
  bool bounded = false;
  std::array<double, 3> along{};   // normalised on load
  double s_lo = 0.0, s_hi = 0.0;
  double mu = 0.0;
  bool active = true;
  std::vector<double> toggle_at;   // simulated times [s] at which the wall switches on/off
};

struct SceneConfig {
  // [run]
  double dt = 1e-6;
  long steps = 0;
  long thermo_every = 1000;
  long snapshot_every = 0;
  uint64_t seed = 1;
  std::vector<std::string> warnings;  // accepted but worth saying (printed at start)
  long health_every = 100;   // steps between stability checks (0: none)
  double max_overlap = 0.1;  // overlap / smaller radius taken for a blown-up step
  double checkpoint_interval = 600.0;  // wall-clock seconds between checkpoints (0: only on an interrupt)
  // [domain]
  std::array<double, 3> lo{}, hi{};
  std::array<bool, 3> periodic{};
  std::array<double, 3> gravity{};
  // [particles]
  long count = 0;
  double diameter = 0.1;
  double polydispersity = 0.1;
  double density = 2.5;
  std::array<double, 3> insert_lo{}, insert_hi{};
  double initial_speed = 0.0;
  // [contact]
  double kn = 0, kt = 0, gamma_n = 0, gamma_t = 0, mu = 0;
  // [neighbor]
  double skin = 0.0;
  double contact_margin = -1.0;  // [cm] the CPU sweep's contact list (EngineSettings); < 0: skin / 8
  long reorder_every = 0;
  std::string pair_kernel = "auto";  // "auto", "full_list" or "colored" (see EngineSettings)
  // [[walls]]
  std::vector<WallConfig> walls;

  std::string resolved_toml;  // every value used, defaults included
};

class TableReader;

// The [contact] table (shared by every scene kind): Silbert L3 defaults, kt = 2/7 kn.
void read_contact_table(TableReader& t, double& kn, double& kt, double& gamma_n, double& gamma_t, double& mu);
// Stability: the binary collision time of the smallest pair must span at least 10 steps; throws
// ConfigError naming [run].dt and the allowed bound otherwise.
// Throws ConfigError when dt does not resolve the smallest pair's collision time (dt > t_c / 10);
// returns a warning (else empty) when it resolves it only coarsely (dt > t_c / 25).
std::string check_collision_time_step(double dt, double diameter, double polydispersity, double density, double kn,
                               double gamma_n);

SceneConfig parse_scene_config(const std::string& text, const std::string& source_name);
SceneConfig load_scene_config(const std::string& path);

}  // namespace kdem
