#pragma once
// An EngineState (engine_state.hpp) in an HDF5 group, every value at full precision, so that a
// state written and read back restores a Simulation bitwise.
#include <string>

#include "kdem/engine_state.hpp"
#include "kdem/h5_output.hpp"

namespace kdem {

void write_engine_state(H5Output& h5, const std::string& group, const EngineState& s);
// Throws std::runtime_error naming the file and the item when the group is missing or inconsistent.
EngineState read_engine_state(const H5Output& h5, const std::string& group);

}  // namespace kdem
