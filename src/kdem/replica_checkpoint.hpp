#pragma once
// A ReplicaCheckpoint (hopper_protocol.hpp) in an HDF5 group: the engine state, the protocol's
// phase and counters, the partial replica result (phase records, mass-flow series, field sums) and
// the snapshots taken so far, every number at full precision, so that what is read back resumes the
// replica bitwise.
#include <string>

#include "kdem/h5_output.hpp"
#include "kdem/hopper_protocol.hpp"

namespace kdem {

void write_replica_checkpoint(H5Output& h5, const std::string& group, const ReplicaCheckpoint& k);
// Throws std::runtime_error naming the file and the item when something is missing or inconsistent.
ReplicaCheckpoint read_replica_checkpoint(const H5Output& h5, const std::string& group);

}  // namespace kdem
