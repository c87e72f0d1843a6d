#pragma once
// The checkpoint of a box-scene run (`kdem run` on a [run]/[domain] config): what `kdem run --resume`
// needs to continue the run bitwise as if it had never stopped. One HDF5 file in the output folder,
// written to a temporary name and renamed, so that a run killed while writing it keeps the previous one.
#include <string>

#include "kdem/engine_state.hpp"

namespace kdem {

struct RunCheckpoint {
  std::string config;     // the resolved config it was run with; a resume must bring the same
  EngineState engine;     // the engine after step engine.step
  long next_toggle = 0;   // wall toggles (in time order) already applied
  long thermo_bytes = 0;  // size of thermo.csv with the lines up to engine.step that a whole run writes
  double wall_seconds = 0.0;  // wall time of the run up to this checkpoint, earlier resumes included
};

// The file's name inside an output folder.
std::string run_checkpoint_path(const std::string& out_dir);

void write_run_checkpoint(const std::string& path, const RunCheckpoint& k);
// Throws std::runtime_error naming the file and the item when it is missing or inconsistent.
RunCheckpoint read_run_checkpoint(const std::string& path);

}  // namespace kdem
