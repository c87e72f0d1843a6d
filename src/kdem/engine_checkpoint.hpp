#pragma once
// An EngineState (engine_state.hpp) in an HDF5 group, every value at full precision, so that a
// state written and read back restores a Simulation bitwise.
#include <string>

#include "kdem/engine_state.hpp"
#include "kdem/h5_output.hpp"

namespace kdem {

// All per-particle arrays of `p` under `group` (id, radius, mass; x, v, omega, f, torque as n x 3).
void write_particles(H5Output& h5, const std::string& group, const HostParticles& p);
HostParticles read_particles(const H5Output& h5, const std::string& group);

void write_engine_state(H5Output& h5, const std::string& group, const EngineState& s);
// Throws std::runtime_error naming the file and the item when the group is missing or inconsistent.
EngineState read_engine_state(const H5Output& h5, const std::string& group);

}  // namespace kdem
