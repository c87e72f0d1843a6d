#pragma once
// The hopper study a `kdem run` config with `scene = "hopper"` describes: the wedge's physical
// parameters (../shared/docs/hopper-study.md §2-§3), the particles and contact law, and the
// protocol's phase criteria (§4). Loaded and validated from TOML; every error names the key, the
// value and the allowed range.
#include <cstdint>
#include <string>
#include <vector>

namespace kdem {

struct HopperConfig {
  // [run]
  double dt = 1e-6;
  uint64_t seed = 1;
  std::vector<std::string> warnings;  // accepted but worth saying (printed at start)
  long health_every = 100;   // steps between stability checks (0: none)
  double max_overlap = 0.1;  // overlap / smaller radius taken for a blown-up step
  long replicas = 1;
  // [hopper]
  double orifice_width = 0.8;  // D [cm]
  double wall_angle_deg = 15;  // theta_w
  double height = 15;          // h0 above the exit [cm]
  double below_exit = 2;       // h_m [cm]
  double thickness = 1;        // b [cm]
  double wall_mu = 0.5;        // mu_w (side walls and gate)
  // [particles]
  double diameter = 0.1, polydispersity = 0.1, density = 2.5;
  // [contact]
  double kn = 0, kt = 0, gamma_n = 0, gamma_t = 0, mu = 0;
  // [neighbor]
  double skin = 0.02;
  double contact_margin = -1.0;  // [cm] the CPU sweep's contact list (EngineSettings); < 0: skin / 8
  long reorder_every = 20;
  std::string pair_kernel = "auto";
  // [protocol]
  double solid_fraction = 0.6;
  double free_surface_radius = 0;  // r_d [cm]
  double fill_margin = 0.3;        // [cm]
  double settle_ke = 1e-4;         // per particle, in units of m g d_p
  // What settle_ke measures: "total" (translational + rotational, as the LAMMPS script) or
  // "translational". Spin meets no resistance in a caged particle without contacts, nor about a
  // contact normal in this contact law, so one particle spinning in place can hold the total up for
  // ever while the packing is at rest.
  bool settle_translational_only = false;
  long settle_check_every = 1000;  // steps
  double settle_min_time = 0.05, settle_max_time = 1.0;
  double static_time = 0.1;
  double startup_taus = 5.0;
  double surface_drop = 0.5;       // [cm]
  double flow_max_time = 0.5;
  double m_s_dimless = 32.0, tau_dimless = 2.0;  // estimates used for r_s
  std::string shaping_source = "config";         // or "first_replica"
  long flow_sample_every = 500;
  double flow_bin = 0.002;
  long remove_every = 100;
  // [fields]: coarse-graining on the (r, theta) grid during the two collection windows
  bool fields = true;
  double field_dr = 0.2;             // [cm]
  double field_dtheta_deg = 1.0;
  long field_sample_every = 1000;    // steps
  // [analysis]: fit ranges of `kdem analyze`, dimensionless (in d_p)
  double bulk_lo = 20, bulk_hi = 80;  // r - r0 range of the bulk (§6)
  double wall_exclusion = 2;          // velocity fit: bins closer to a wall are left out
  // [output]
  bool snapshots = true;
  double checkpoint_interval = 600.0;  // wall-clock seconds between in-replica checkpoints; 0: none

  double gravity = 981.0;  // along -y [cm/s^2]
  std::string resolved_toml;
};

// The scene kind a config declares (top-level `scene`, "box" when absent); throws ConfigError.
std::string config_scene_kind(const std::string& text, const std::string& source_name);

HopperConfig parse_hopper_config(const std::string& text, const std::string& source_name);

// Mean volume of a sphere whose diameter is uniform in [1 - p, 1 + p] d: pi/6 d^3 (1 + p^2).
double mean_particle_volume(double diameter, double polydispersity);

// Reads a whole file; throws ConfigError naming the path when it cannot be opened.
std::string read_config_file(const std::string& path);

}  // namespace kdem
