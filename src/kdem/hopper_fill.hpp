#pragma once
// Filling the hopper (../shared/docs/hopper-study.md §4 step 1): enough non-overlapping particles
// of random diameters at random positions that, once settled at the nominal solid fraction, the bed
// reaches past the shaping radius r_s by a margin.
#include "kdem/hopper_config.hpp"
#include "kdem/hopper_geometry.hpp"
#include "kdem/particles.hpp"
#include "kdem/random.hpp"

namespace kdem {

// Particles needed so the settled bed (at solid_fraction) fills the hopper up to r_s + fill_margin.
long hopper_fill_count(const HopperConfig& c, const HopperGeometry& g, double r_s);

// The fill: a simple cubic lattice (spacing just above the largest diameter) inside the wedge and
// its extension above the walls, clear of the walls; the lowest rows holding count / 0.9 sites; a
// random subset of count of them, jittered, with random diameters; at rest.
// `top` receives the highest particle centre, for sizing the box.
HostParticles fill_hopper(const HopperConfig& c, const HopperGeometry& g, long count, Rng& rng, double& top);

}  // namespace kdem
