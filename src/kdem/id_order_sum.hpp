#pragma once
// A sum over particles taken in the order of their ids, not of their place in memory: particle
// order changes with spatial sorting, deletion and rebuild timing, and a floating-point sum in
// memory order would carry that into the last bits of every mass, energy and flow rate recorded.
// Summed in id order they are bitwise the same whenever the particles' states are (the full-list
// kernel makes those independent of rebuild timing, the thread count and particle order).
// Values are placed by id into a dense array (ids are < a few times the particle count here), so
// adding is O(1) and the total O(largest id).
#include <vector>

namespace kdem {

class IdOrderSum {
 public:
  void add(int id, double value) {
    if (static_cast<size_t>(id) >= by_id_.size()) by_id_.resize(static_cast<size_t>(id) + 1 + by_id_.size() / 2, 0.0);
    by_id_[static_cast<size_t>(id)] += value;
  }
  double total() const {
    double s = 0.0;
    for (double v : by_id_) s += v;
    return s;
  }

 private:
  std::vector<double> by_id_;
};

}  // namespace kdem
