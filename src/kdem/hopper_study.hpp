#pragma once
// `kdem run` on a hopper config: the replicas of the protocol, their mass-flow statistics, and the
// output folder (hopper.h5 with an XDMF sidecar hopper.xmf, summary.json, config.resolved.toml).
#include <string>

#include "kdem/flow_fit.hpp"
#include "kdem/hopper_config.hpp"

namespace kdem {

class H5Output;

// A replica's steady rate and start-up fit as the run wrote them into hopper.h5 (`group`:
// /replicas/replica_NNN), in CGS: what kdem analyze and a resumed run take the statistics from.
ReplicaFlow read_replica_flow(const H5Output& h5, const std::string& group);

struct StudyOptions {
  std::string out_dir = "kdem-out";
  bool progress = true;
  // Continue from the checkpoint in out_dir (the output as it was after the last complete replica):
  // replicas are deterministic, so the resumed study is bitwise the one that was not interrupted.
  bool resume = false;
};

struct StudyResult {
  bool complete = false;     // every replica ran every phase
  bool interrupted = false;  // stopped by Ctrl-C / SIGTERM
  int replicas_done = 0;
  long steps = 0;
  double wall_seconds = 0;
  double particle_steps_per_second = 0;
  double m_dot_dimless = 0, m_dot_dimless_se = 0;
};

// Throws ConfigError for an unusable output folder, ReplicaFailure (after writing the partial
// output) when a phase misses its criterion.
StudyResult run_hopper_study(const HopperConfig& c, const StudyOptions& options);

}  // namespace kdem
