#pragma once
// `kdem run`: builds the scene of a config, runs it with progress, and writes the output folder.
#include <string>

#include "kdem/box.hpp"
#include "kdem/particles.hpp"
#include "kdem/scene_config.hpp"

namespace kdem {

struct RunOptions {
  std::string out_dir = "kdem-out";
  bool progress = true;
  // Continue the run in out_dir from its checkpoint (run_checkpoint.hpp), bitwise as if it had not
  // stopped; the config must be the one it was run with.
  bool resume = false;
  // Stop after this step as an interrupt would, checkpoint included (0: never). Tests use it to stop
  // a run at a chosen step.
  long stop_after_step = 0;
};

struct RunResult {
  long steps = 0;  // the step the run stopped at (fewer than the config's when interrupted)
  long resumed_from_step = -1;  // the checkpoint's step when resumed, else -1
  bool interrupted = false;
  int particles = 0;
  double wall_seconds = 0.0;
  double particle_steps_per_second = 0.0;
};

// Output: config.resolved.toml, thermo.csv, particles_<step>.csv snapshots (wrapped positions,
// sorted by id, %.17g), particles_final.csv and run.json with provenance and throughput. Ctrl-C or
// SIGTERM ends the run after the current step with the same files, as of that step, and run.json
// saying "complete": false, "interrupted": true. A checkpoint (.kdem.checkpoint.h5) is written then
// and every [run].checkpoint_interval wall seconds, and removed when the run completes; with
// options.resume the run continues from it and its files end up byte for byte those of a run that
// never stopped (run.json aside: wall time, throughput and resumed_from_step).
RunResult run_scene(const SceneConfig& config, const RunOptions& options);

// Writes a particle table (sorted by id, periodic coordinates wrapped) at full precision.
void write_particles_csv(const std::string& path, const HostParticles& p, const Box& box);

std::string provenance_json();

// Translational + rotational kinetic energy [erg], summed in index order (thread-count independent).
double host_kinetic_energy(const HostParticles& h);
// Translational part only (sum m v^2 / 2), in id order likewise.
double host_translational_energy(const HostParticles& h);
// One particle's kinetic energy: m v^2 / 2, plus I w^2 / 2 (I = 2/5 m r^2) when with_spin.
double particle_kinetic_energy(const HostParticles& h, int i, bool with_spin);

}  // namespace kdem
