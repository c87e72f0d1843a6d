#pragma once
// One replica of the hopper protocol (../shared/docs/hopper-study.md §4) as a state machine:
// fill -> settle -> shape (remove r > r_s) -> static collection -> open and flow for startup_taus
// tau -> reshape (remove r > r_d) -> flow collection (until the free surface has dropped by
// surface_drop) -> close. Each phase ends on its own configurable criterion.
//
// Mass flow is measured as the net mass crossing the exit plane: M_above, the mass above the exit,
// is sampled every flow_sample_every steps from the moment the gate opens, and the cumulative
// discharge D grows by each decrease of M_above (the reshaping removal is not discharge).
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "kdem/box.hpp"
#include "kdem/engine_state.hpp"
#include "kdem/flow_fit.hpp"
#include "kdem/hopper_config.hpp"
#include "kdem/hopper_geometry.hpp"
#include "kdem/particles.hpp"
#include "kdem/polar_fields.hpp"

namespace kdem {

class Simulation;

enum class Phase { fill, settle, shape, static_collect, startup, reshape, flow_collect, close, done };
const char* phase_name(Phase p);

struct PhaseRecord {
  std::string name;
  double t_start = 0, t_end = 0;  // simulated time since the fill [s]
  long particles_start = 0, particles_end = 0;
  double mass_end = 0;            // mass in the domain at the end [g]
};

// Where the bed's mass went; inserted = above_exit + below_exit + removed_below + removed_shaping.
struct MassBook {
  double inserted = 0, above_exit = 0, below_exit = 0, removed_below = 0, removed_shaping = 0;
  long n_inserted = 0, n_above_exit = 0, n_below_exit = 0, n_removed_below = 0, n_removed_shaping = 0;
};

struct ReplicaResult {
  int replica = 0;
  uint64_t seed = 0;
  bool complete = false;        // every phase ran to its criterion
  std::string stopped_in;       // the phase an interrupt or error stopped, else empty
  std::vector<PhaseRecord> phases;
  double m_s_used = 0, tau_used = 0;  // shaping inputs [g/s], [s]
  double r_s = 0, r_d = 0;            // [cm]
  double settle_time = 0;             // [s]
  long n_collect = 0;                 // particles in the hopper when flow collection starts
  double surface_before_reshape = 0;  // free-surface radius from the mass above the exit [cm]
  std::vector<std::string> warnings;  // protocol deviations worth a user's attention
  MassBook mass;
  // Mass-flow series since the gate opened: sample times t_f [s] and cumulative discharge [g].
  std::vector<double> t_f, discharged;
  size_t reshape_sample = 0, end_sample = 0;  // sample indices bounding the flow collection
  double collection_target_mass = 0;          // discharge that drops the surface by surface_drop [g]
  FieldSums static_fields, flowing_fields;  // the two collection windows (empty if [fields] is off)
  FlowBins bins;
  StartupFit fit;
  SteadyRate steady;
  long steps = 0;
  double particle_steps = 0;
  double wall_seconds = 0;
};

// A particle snapshot the replica has taken (kept so that a resumed replica writes them again).
struct SnapshotRecord {
  std::string label;
  double time = 0;  // [s]
  HostParticles particles;
};

// A replica stopped between two sampling intervals of a phase that loops (settle, static_collect,
// startup, flow_collect), with everything needed to continue it bitwise: the engine (particles,
// pair and wall history, neighbour-list reference state, step), the phase and its counters, the
// mass-flow series, the field sums (finished and in progress), and the snapshots taken so far.
// No random numbers are drawn after the fill, so there is no generator state to keep.
struct ReplicaCheckpoint {
  Phase phase = Phase::settle;
  ReplicaResult partial;  // the replica so far; its last phase record is the open phase
  EngineState engine;
  Box box{};
  long phase_start_step = 0;
  double open_time = 0, mass_prev = 0, last_ke_ratio = 0;
  double removed_below_mass = 0, removed_shaping_mass = 0;
  long removed_below_n = 0, removed_shaping_n = 0;
  bool fields_active = false;
  FieldSums fields;  // the collection window in progress, when fields_active
  long fields_start_step = 0;
  std::vector<SnapshotRecord> snapshots;
};

struct ProgressInfo {
  int replica = 0, replicas = 1;
  Phase phase = Phase::fill;
  double sim_time = 0;       // [s] in this replica
  double steps_per_second = 0;
  long particles = 0;
};

struct ProtocolHooks {
  std::function<void(const std::string& label, const HostParticles& p, double sim_time)> snapshot;
  std::function<void(const ProgressInfo&)> progress;  // called about every 1000 steps
  std::function<bool()> interrupted;                  // true: stop at the end of the sampling interval
  std::function<void(const std::string&)> warning;
  // Between two sampling intervals: when checkpoint_due() says so, or when an interrupt stops the
  // run, checkpoint() receives the state to store (an interrupt is honoured there, at most one
  // sampling interval after it arrives, so that the checkpoint it leaves can be resumed).
  std::function<bool()> checkpoint_due;
  std::function<void(const ReplicaCheckpoint&)> checkpoint;
};

// m_s [g/s] and tau [s] set the shaping radius r_s. Throws std::runtime_error when a phase misses
// its criterion within its time limit (the result so far is in `partial`).
// `grid` is the field grid (unused when [fields].enabled is false).
// With `resume`, the replica continues from that checkpoint (taken by a run with the same config,
// replica, m_s and tau) and ends exactly as the run that saved it would have.
ReplicaResult run_replica(const HopperConfig& c, const HopperGeometry& g, const PolarGrid& grid, int replica,
                          double m_s, double tau, const ProtocolHooks& hooks,
                          const ReplicaCheckpoint* resume = nullptr);

// r_s = sqrt(r_d^2 + 5 tau m_s / (theta_w b rho_p phi)) (§4 step 2).
double shaping_radius(const HopperConfig& c, const HopperGeometry& g, double m_s, double tau);
// Discharge that lowers an arc-shaped free surface from r_d by surface_drop at solid_fraction.
double surface_drop_mass(const HopperConfig& c, const HopperGeometry& g);
// Shaping: removes every particle farther than R from the apex in the x-y plane; returns their
// mass and sets `removed` to their number.
double remove_beyond_radius(Simulation& sim, double R, long& removed);
// Independent stream per replica from the run's seed.
uint64_t replica_seed(uint64_t seed, int replica);

// Scales of §1.
struct Scales {
  double length, time, velocity, stress, mass_flow;
};
Scales dimensionless_scales(const HopperConfig& c);

}  // namespace kdem

namespace kdem {

// A phase missed its criterion within its time limit (or the bed left the domain): the message says
// which and what to change; `partial` holds the replica up to there.
class ReplicaFailure : public std::runtime_error {
 public:
  ReplicaFailure(const std::string& what, ReplicaResult partial) : std::runtime_error(what), partial(std::move(partial)) {}
  ReplicaResult partial;
};

}  // namespace kdem
