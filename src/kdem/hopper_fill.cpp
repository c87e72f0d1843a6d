#include "kdem/hopper_fill.hpp"

#include <cmath>
#include <sstream>

#include "kdem/config_error.hpp"
#include "kdem/scene.hpp"

namespace kdem {

long hopper_fill_count(const HopperConfig& c, const HopperGeometry& g, double r_s) {
  const double volume = g.area_below_arc(r_s + c.fill_margin) * g.thickness;
  return static_cast<long>(std::ceil(c.solid_fraction * volume / mean_particle_volume(c.diameter, c.polydispersity)));
}

HostParticles fill_hopper(const HopperConfig& c, const HopperGeometry& g, long count, Rng& rng, double& top) {
  const double d_max = c.diameter * (1.0 + c.polydispersity);
  const double s = 1.02 * d_max;
  const int nz = static_cast<int>(std::floor(g.thickness / s));
  if (nz < 1) throw ConfigError("config error: hopper.thickness must hold at least one particle layer");
  const double dz = g.thickness / nz;  // layers spread over the periodic thickness, >= s apart across it
  const long wanted = static_cast<long>(std::ceil(count / 0.9));
  // Jitter moves a centre up to slack per axis, so up to sqrt(2) slack towards an inclined wall.
  const double slack_max = 0.5 * (s - c.diameter * (1.0 - c.polydispersity));
  const double clearance = 0.5 * d_max + std::sqrt(2.0) * slack_max;
  const double half_width = 0.5 * g.top_width - clearance;
  const int nx = static_cast<int>(std::floor(half_width / s));
  // Rows upward from the exit until enough sites; the wedge's extension above the walls is allowed
  // (particles there fall in), up to three hopper heights.
  std::vector<Vec3> sites;
  const double y_limit = g.y_exit + 3.0 * g.height;
  for (double y = g.y_exit + clearance; static_cast<long>(sites.size()) < wanted; y += s) {
    if (y > y_limit) {
      std::ostringstream m;
      m << "config error: the hopper cannot hold the fill of " << count << " particles (shaping radius plus "
        << "protocol.fill_margin needs more than three hopper heights of loose fill); raise hopper.height = "
        << c.height << " or lower protocol.free_surface_radius / m_s_dimless / tau_dimless";
      throw ConfigError(m.str());
    }
    for (int k = 0; k < nz; ++k)
      for (int i = -nx; i <= nx; ++i) {
        const double x = i * s;
        if (g.inside(x, y, clearance) && std::fabs(x) < half_width) sites.push_back({x, y, (k + 0.5) * dz});
      }
  }
  HostParticles h = place_on_sites(sites, count, {c.diameter, c.polydispersity, c.density, s, 0.0}, rng);
  top = g.y_exit;
  for (int i = 0; i < h.n; ++i) top = std::max(top, h.x(i, 1));
  return h;
}

}  // namespace kdem
