#include "kdem/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "kdem/config_error.hpp"
#include "kdem/random.hpp"

namespace kdem {

EngineSettings engine_settings(const SceneConfig& c) {
  EngineSettings s;
  for (int a = 0; a < 3; ++a) {
    s.box.lo[a] = c.lo[a];
    s.box.hi[a] = c.hi[a];
    s.box.periodic[a] = c.periodic[a];
  }
  s.contact = {c.kn, c.kt, c.gamma_n, c.gamma_t, c.mu};
  s.gravity = {c.gravity[0], c.gravity[1], c.gravity[2]};
  s.dt = c.dt;
  s.skin = c.skin;
  s.contact_margin = c.contact_margin;
  s.reorder_every = static_cast<int>(c.reorder_every);
  s.pair_kernel = pair_kernel_named(c.pair_kernel);
  s.health_every = static_cast<int>(c.health_every);
  s.max_overlap = c.max_overlap;
  return s;
}

PairKernel pair_kernel_named(const std::string& name) {
  return name == "full_list" ? PairKernel::full_list : name == "colored" ? PairKernel::colored : PairKernel::automatic;
}

std::string pair_kernel_backend_warning(PairKernel kernel) {
  if (kernel != PairKernel::colored || Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible) return "";
  return std::string("[neighbor].pair_kernel = \"colored\" runs one thread per slab of cells, which leaves the ") +
         ExecSpace::name() + " backend almost idle; \"auto\" (or \"full_list\") picks the full-list kernel there";
}

std::vector<PlaneWall> make_walls(const SceneConfig& c) {
  std::vector<PlaneWall> walls;
  for (const WallConfig& w : c.walls) {
    PlaneWall p{};
    p.point = {w.point[0], w.point[1], w.point[2]};
    p.normal = {w.normal[0], w.normal[1], w.normal[2]};
    p.bounded = w.bounded ? 1 : 0;
    p.along = {w.along[0], w.along[1], w.along[2]};
    p.s_lo = w.s_lo;
    p.s_hi = w.s_hi;
    p.contact = {c.kn, c.kt, c.gamma_n, c.gamma_t, w.mu};
    p.active = w.active ? 1 : 0;
    walls.push_back(p);
  }
  return walls;
}

HostParticles insert_particles(const SceneConfig& c, const std::vector<PlaneWall>& walls) {
  const double d_max = c.diameter * (1.0 + c.polydispersity);
  const double spacing = d_max * 1.02;
  int n[3];
  double step[3];
  bool full_periodic[3];
  for (int a = 0; a < 3; ++a) {
    const double L = c.insert_hi[a] - c.insert_lo[a];
    // A periodic axis filled end to end must also leave a gap across the boundary.
    full_periodic[a] = c.periodic[a] && c.insert_lo[a] == c.lo[a] && c.insert_hi[a] == c.hi[a];
    n[a] = full_periodic[a] ? static_cast<int>(std::floor(L / spacing)) : static_cast<int>(std::floor((L - d_max) / spacing)) + 1;
    n[a] = std::max(n[a], 0);
    step[a] = full_periodic[a] && n[a] > 0 ? L / n[a] : spacing;
  }
  // Site i along axis a: centred in its slot on a fully periodic axis, else a radius in from the edge.
  auto site = [&](int a, int i) {
    return c.insert_lo[a] + (full_periodic[a] ? (i + 0.5) * step[a] : 0.5 * d_max + i * step[a]);
  };
  std::vector<Vec3> sites;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const Vec3 s = {site(0, i), site(1, j), site(2, k)};
        // Clear of every active wall by more than a radius: in front of an unbounded wall, and away
        // from a bounded one on either side.
        bool clear = true;
        for (const PlaneWall& w : walls) {
          if (!w.active) continue;
          const double h = dot(s - w.point, w.normal);
          Vec3 del;
          if (!w.bounded)
            clear = clear && h > 0.5 * spacing;
          else if (wall_branch(w, s, del))
            clear = clear && dot(del, del) > 0.25 * spacing * spacing;
          else {
            PlaneWall flipped = w;
            flipped.normal = -w.normal;
            clear = clear && (!wall_branch(flipped, s, del) || dot(del, del) > 0.25 * spacing * spacing);
          }
        }
        if (clear) sites.push_back(s);
      }
  if (static_cast<long>(sites.size()) < c.count) {
    std::ostringstream m;
    m << "config error: [particles].count = " << c.count << " does not fit the insertion region clear of walls; at most "
      << sites.size() << " particles of diameter up to " << d_max << " cm fit there (enlarge insert_lo..insert_hi)";
    throw ConfigError(m.str());
  }
  Rng rng(c.seed);
  return place_on_sites(sites, c.count, {c.diameter, c.polydispersity, c.density, spacing, c.initial_speed}, rng);
}

HostParticles place_on_sites(const std::vector<Vec3>& sites, long count, const SiteFill& f, Rng& rng) {
  if (static_cast<long>(sites.size()) < count) throw std::invalid_argument("place_on_sites: fewer sites than particles");
  // Partial Fisher-Yates: a random subset of the sites, in random order.
  std::vector<int> index(sites.size());
  std::iota(index.begin(), index.end(), 0);
  for (long k = 0; k < count; ++k) {
    const long r = k + static_cast<long>(rng.uniform() * (index.size() - k));
    std::swap(index[k], index[std::min<long>(r, index.size() - 1)]);
  }
  HostParticles h = make_host_particles(static_cast<int>(count));
  for (long k = 0; k < count; ++k) {
    const Vec3 s = sites[index[k]];
    const double d = f.diameter * rng.uniform(1.0 - f.polydispersity, 1.0 + f.polydispersity);
    h.id(k) = static_cast<int>(k);
    h.radius(k) = 0.5 * d;
    h.mass(k) = sphere_mass(h.radius(k), f.density);
    // Jitter within the site's free space, so a settled bed is not a crystal of stacked columns.
    const double slack = 0.5 * (f.spacing - d);
    h.x(k, 0) = s.x + slack * rng.uniform(-1.0, 1.0);
    h.x(k, 1) = s.y + slack * rng.uniform(-1.0, 1.0);
    h.x(k, 2) = s.z + slack * rng.uniform(-1.0, 1.0);
    // Direction uniform on the sphere.
    const double u = rng.uniform(-1.0, 1.0), phi = 2.0 * M_PI * rng.uniform();
    const double sxy = std::sqrt(1.0 - u * u);
    h.v(k, 0) = f.initial_speed * sxy * std::cos(phi);
    h.v(k, 1) = f.initial_speed * sxy * std::sin(phi);
    h.v(k, 2) = f.initial_speed * u;
  }
  return h;
}

}  // namespace kdem
