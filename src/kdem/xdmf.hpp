#pragma once
// XDMF 3 sidecar (.xmf) that lets ParaView open particle snapshots stored in an H5Output file: one
// Temporal collection with one Uniform Polyvertex grid per snapshot. The .xmf holds only the layout;
// every array stays in the .h5 and is referenced as "file.h5:/dataset/path".
#include <string>
#include <vector>

namespace kdem {

// One per-particle array of a snapshot.
struct XdmfField {
  std::string name;       // attribute name shown in ParaView, e.g. "radius"
  std::string dataset;    // HDF5 dataset path, e.g. "/snapshots/replica_0/03_shaped/radius"
  bool integer = false;   // true for datasets written from std::vector<long> (64-bit ints), false for doubles
};

struct XdmfSnapshot {
  std::string name;              // grid name, e.g. "replica_0/03_shaped"
  double time = 0.0;             // Temporal collection value; must increase from snapshot to snapshot
  long count = 0;                // number of particles
  std::string position;          // dataset of count x 3 doubles
  std::vector<XdmfField> scalars;  // datasets of count values, e.g. {"radius", ".../radius"}, {"id", ".../id", true}
  std::vector<XdmfField> vectors;  // datasets of count x 3 values, e.g. {"velocity", ".../velocity"}
  // Optional dataset of count 64-bit ints 0, 1, ..., count-1: one vertex cell per particle. ParaView's
  // Xdmf3 readers make cells only from an explicit connectivity; without it they load the points and
  // their arrays but no cells. ParaView's legacy "XDMF Reader" generates it when left empty.
  std::string connectivity;
};

// Writes the XDMF file (Xdmf Version="3.0") for all `snapshots`, replacing xmf_path as a whole
// (written to a temporary file and renamed, so a reader never sees half of it); callers rewrite it
// after each new snapshot. h5_name is the HDF5 file as seen from the .xmf's folder, normally its bare
// file name. Throws std::runtime_error naming the path when the file cannot be written.
void write_xdmf(const std::string& xmf_path, const std::string& h5_name, const std::vector<XdmfSnapshot>& snapshots);

}  // namespace kdem
