#pragma once
// Everything a Simulation needs to continue bitwise as if it had never stopped: the particles in
// their current order (forces and torques included: the next half-kick uses them, and recomputing
// them would advance the shear history a second time), the neighbour list's reference positions and
// history rows (the next rebuild is triggered by displacement from x_at_build, and the list rebuilt
// from x_at_build is the one the run had), the per-particle wall history, which walls are active,
// and the step counter. Host copies only; src/kdem/engine_checkpoint.hpp stores it in HDF5.
#include <vector>

#include "kdem/particles.hpp"

namespace kdem {

struct EngineState {
  HostParticles particles;
  long step = 0;
  std::vector<int> wall_active;  // per wall, 0 or 1
  // Neighbour list.
  std::vector<double> x_at_build;  // n x 3
  int capacity = 0, builds = 0, grow_events = 0;
  std::vector<int> count;           // n; empty when the scene has no pair history
  std::vector<int> partner_ids;     // n x capacity
  std::vector<double> history;      // n x capacity x 3
  // Wall history, n x walls x 3; empty without wall friction.
  std::vector<double> wall_history;
  int walls = 0;
};

}  // namespace kdem
