#pragma once
// The engine driver: owns the particles, neighbour list, walls and histories, selects the kernel
// variants a scene needs once, and runs velocity-Verlet steps exactly in the order LAMMPS does
// (set-up force evaluation without history update, then kick-drift / rebuild / force / kick).
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "kdem/batch_gather.hpp"
#include "kdem/box.hpp"
#include "kdem/cell_list.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/contact_list.hpp"
#include "kdem/contact_virial.hpp"
#include "kdem/integrate.hpp"
#include "kdem/engine_state.hpp"
#include "kdem/neighbor_list.hpp"
#include "kdem/pair_forces_colored.hpp"
#include "kdem/particles.hpp"
#include "kdem/walls.hpp"

namespace kdem {

// How pair forces are summed without atomics (both are exact to round-off and thread-count
// independent): `full_list` evaluates each pair from both sides and is also bitwise independent of
// particle order and rebuild timing (the GPU choice); `colored` evaluates each pair once and writes
// the reaction to the partner in a slab-colored sweep (the CPU choice: half the arithmetic).
enum class PairKernel { automatic, full_list, colored };

struct EngineSettings {
  Box box{};
  HookeParams contact{};       // particle-particle
  Vec3 gravity{0.0, 0.0, 0.0};
  double dt = 1e-6;
  double skin = 0.01;
  // The colored CPU sweep's contact list (kernels/kdem/contact_list.hpp): the Verlet list's pairs
  // whose gap is below this margin (plus four times the displacement since the Verlet build), refreshed
  // from the Verlet list once a particle has moved half of it further. Never changes a result, only
  // the time. < 0: skin / kContactMarginPerSkin; 0: none (the sweep tests every pair within the skin).
  double contact_margin = -1.0;
  int reorder_every = 0;       // spatial sort every this many neighbour builds (0: never)
  int initial_neighbor_capacity = 16;
  PairKernel pair_kernel = PairKernel::automatic;
  // Stability checks (check_health) every this many steps (0: never), and the overlap, as a fraction
  // of the smaller radius, beyond which a contact is taken for a blown-up step.
  int health_every = 100;
  double max_overlap = 0.1;
};

// The run has gone unstable (non-finite values, an overlap beyond EngineSettings::max_overlap, a
// particle outside the box): the message names the step, the particle and the value, and suggests
// what to change. Thrown before the bad state can reach any output.
class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Wall-clock seconds spent per kernel group, collected only when profiling is on (it fences).
struct KernelTimes {
  double neighbor = 0, pair = 0, wall = 0, integrate = 0;
};

class Simulation {
 public:
  Simulation(const EngineSettings& settings, const Particles& particles, const std::vector<PlaneWall>& walls);

  // Builds the neighbour list and evaluates forces without advancing the history (LAMMPS's setup).
  void setup();
  void step();
  // steps steps, with the bits of as many step() calls (health checks included), in fewer passes.
  void run(long steps);

  // Forces a neighbour rebuild now (optionally with a spatial reorder), as after a restart.
  void rebuild_neighbors(bool reorder);
  // Reorders the particles (new index k holds old particle order(k)), history included, and rebuilds.
  void permute(const IntView& order);
  // Re-evaluates forces at the current state without advancing history (for tests and diagnostics).
  void evaluate_forces();

  // Per-particle contact virial (kernels/kdem/contact_virial.hpp) at the current state, walls
  // included; reads the shear history without changing it. For field sampling steps only.
  void contact_virial(const VirialView& W);

  // Throws InstabilityError if the state shows a blown-up step (see health.hpp); step() calls it
  // every health_every steps, output writers may call it before they write (a state already checked
  // at this step is not scanned again).
  void check_health();

  void set_wall_active(int wall, bool active);
  // Removes every particle i with keep(i) == 0 (moving all per-particle state, history included).
  void remove_particles(const IntView& keep);
  // Appends particles (their history starts empty).
  void insert_particles(const HostParticles& added);

  // The complete dynamic state (engine_state.hpp), and its restoration into a Simulation made with
  // the same settings and walls: the run then continues bitwise as the saved one would have. The
  // restore rebuilds the neighbour list at the saved reference positions and carries the saved
  // history into it, so no force is recomputed and no history advanced. Throws
  // std::invalid_argument when the state does not fit this Simulation (wall count, array sizes).
  // Into a Simulation with other settings (a different skin) the state restores exactly as well,
  // but the run then continues as that Simulation's would.
  EngineState save_state() const;
  void restore_state(const EngineState& state);

  const Particles& particles() const { return p_; }
  Particles& particles_mutable() {
    healthy_at_step_ = -1;  // the caller may change the state: check it again
    return p_;
  }
  const NeighborList& neighbor_list() const { return list_; }
  // The colored CPU sweep's contact list, and how often it was refreshed (0 without one).
  const ContactList& contact_list() const { return contacts_; }
  double contact_margin() const { return contact_margin_; }
  // The cells as binned at the last neighbour build, and the colored sweep's slab schedule (for
  // benchmarks that drive the kernels one by one).
  const CellList& cell_list() const { return cells_; }
  const SlabColoring& slab_coloring() const { return coloring_; }
  const HistoryView& wall_history() const { return wall_history_; }
  const std::vector<PlaneWall>& walls() const { return walls_host_; }
  const EngineSettings& settings() const { return s_; }
  long step_count() const { return step_; }
  double time() const { return step_ * s_.dt; }
  bool friction() const { return friction_; }
  PairKernel pair_kernel() const { return pair_kernel_; }
  bool wall_friction() const { return wall_friction_; }
  // Translational + rotational [erg]; a device reduction, whose last bits depend on the thread count
  // (host_kinetic_energy in runner.hpp sums in index order for output).
  double kinetic_energy() const;
  double max_radius() const { return max_radius_; }
  // Neighbour-list builds so far (setup's included): the cost side of the Verlet skin.
  long neighbor_builds() const { return list_.builds; }

  void set_profiling(bool on) { profile_ = on; }
  const KernelTimes& kernel_times() const { return times_; }

 private:
  void validate_geometry() const;
  // Pair (and, with_walls, wall) forces into f and torque. step() passes ForceStart::already_reset
  // and no walls when its fused passes do those parts.
  // The sweep runs over `contacts` where given (valid for the current positions), else over the
  // whole Verlet list.
  void compute_forces(bool update_history, ForceStart start = ForceStart::reset, bool with_walls = true,
                      const ContactList* contacts = nullptr);
  void apply_order(const IntView& order);  // gather every per-particle array (history rows too)
  void refresh_max_radius();
  void upload_walls();  // copies walls_host_ to the device and marks the wall candidates stale
  int refresh_wall_candidates();  // finds them again after a rebuild or a wall toggle; returns the wall count
  void recenter_far_particles();
  void build_list();  // cells, Verlet list (history carried) and slab coloring for the current positions
  // The parts of a step: the first half kick and drift (returning the largest squared displacement
  // since the last build), the neighbour check and forces, the second half kick; and the second
  // half joined to the next step's first (Simulation::run).
  bool fused_passes() const;
  bool reset_in_first_half() const;
  bool walls_in_second_half() const;
  double first_half_step();
  // The references of the next drift's displacement measure (integrate.hpp), and whether it
  // includes the contact list's.
  DisplacementRefs displacement_refs();
  // Rebuilds the Verlet list where the measure shows a particle moved half the skin, and marks the
  // contact list stale where one moved half its margin.
  void rebuild_if_drifted(double measure);
  // The contact list for the next forces (refreshed if stale), or null where the sweep has none.
  const ContactList* contacts_for_forces();
  void forces_after_drift(double max_disp_sq);
  void second_half_step();
  double second_half_and_next_first_half();
  // seam(rotation, wall_friction) with the two as std::bool_constant: the seam's kind for this
  // scene (wall friction only where walls act in the second half).
  template <class SeamOfKind>
  double with_seam_kind(bool with_walls, const SeamOfKind& seam) const;
  // forces_after_drift, then second_half_and_next_first_half: with the colored sweep on lanes, in
  // one parallel region (sweep_then_seam).
  double forces_and_seam(double max_disp_sq);
  template <bool Rotation, bool WallFriction>
  double sweep_then_seam(bool with_walls, int nwalls, ForceStart start, const ContactList* contacts);

  EngineSettings s_;
  Particles p_;
  std::vector<PlaneWall> walls_host_;
  WallView walls_;
  HistoryView wall_history_;
  WallCandidates wall_candidates_;
  bool wall_candidates_stale_ = true;
  NeighborList list_;
  CellList cells_;
  SlabColoring coloring_;
  int colored_slabs_ = -1;  // slab count and axis the coloring was made for
  int colored_axis_ = -1;
  GatherChoice gather_;  // how the colored sweep on lanes gathers its batches, sweep by sweep
  ContactList contacts_;
  double contact_margin_ = 0.0;  // resolved; 0: no contact list
  bool measured_with_contacts_ = false;  // the last displacement measure included the contact list's
  PairKernel pair_kernel_ = PairKernel::full_list;
  bool friction_ = false;       // particle-particle tangential forces and history
  bool wall_friction_ = false;  // particle-wall tangential forces and history
  bool any_wall_active_ = false;
  double max_radius_ = 0.0;
  long step_ = 0;
  long healthy_at_step_ = -1;  // the last step check_health passed (a state is checked once)
  bool profile_ = false;
  KernelTimes times_;
};

}  // namespace kdem
