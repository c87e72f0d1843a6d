#pragma once
// Coarse-grained fields of the hopper on the (r, theta) grid about the apex (hopper-study.md §5):
// the grid and its bin volumes inside the hopper, and the accumulation of per-sample bin sums over a
// collection window. Fields are formed later from the sums (see hopper_fields.hpp).
#include <vector>

#include "kdem/hopper_geometry.hpp"
#include "kdem/polar_sampling.hpp"

namespace kdem {

class Simulation;

struct PolarGrid {
  PolarGridSpec spec;
  double thickness = 0;         // periodic layer b [cm]
  std::vector<double> volume;   // per bin: its part inside the hopper above the exit, times b [cm^3]

  // Bins of dr x dtheta from r = 0 to the top of the walls and from -theta_w to +theta_w (the last
  // angular bin narrower if 2 theta_w is not a multiple of dtheta).
  static PolarGrid for_hopper(const HopperGeometry& g, double dr, double dtheta);
  int bins() const { return spec.nr * spec.ntheta; }
  double r_center(int ir) const { return (ir + 0.5) * spec.dr; }
  double theta_center(int jt) const;  // of the part of the bin inside the wedge
  double theta_max = 0;               // +theta_w
};

// Sums of the FieldQuantity values per bin over the samples of one collection window.
struct FieldSums {
  std::vector<double> sums;  // bins x kFieldQuantities, row-major
  long samples = 0;
  double duration = 0;       // [s] covered by the samples
};

class FieldAccumulator {
 public:
  explicit FieldAccumulator(const PolarGrid& grid);
  // One sample of the current state: contact virial, per-particle contributions and their bin sums,
  // all on the device (nothing crosses to the host until sums() is asked for).
  void sample(Simulation& sim);
  // The same from given particles and virial (W may be empty: no contact stress), for tests.
  void sample(const Particles& p, const VirialView& W);
  // The sums so far, copied to the host.
  const FieldSums& sums();
  // Continues from sums a checkpoint saved (sums() of an accumulator on the same grid): the sums
  // then grow exactly as they would have in the run that saved them.
  void restore(const FieldSums& saved);

 private:
  PolarGrid grid_;
  FieldSums sums_;
  long samples_ = 0;
  VirialView W_;
  IntView bin_;
  FieldRowView rows_;
  BinSortScratch scratch_;
  BinSumView acc_;
};

}  // namespace kdem
