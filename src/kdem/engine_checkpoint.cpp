#include "kdem/engine_checkpoint.hpp"

#include <stdexcept>

namespace kdem {

namespace {

std::vector<long> as_longs(const std::vector<int>& v) { return std::vector<long>(v.begin(), v.end()); }

std::vector<int> as_ints(const std::vector<long>& v) { return std::vector<int>(v.begin(), v.end()); }

template <class HostView>
std::vector<double> rows3(const HostView& v, int n) {
  std::vector<double> out(3 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) out[3 * i + a] = v(i, a);
  return out;
}

template <class HostView>
void set_rows3(HostView& v, const std::vector<double>& flat, int n) {
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) v(i, a) = flat[3 * i + a];
}

}  // namespace

void write_particles(H5Output& h5, const std::string& pg, const HostParticles& p) {
  const size_t n = static_cast<size_t>(p.n);
  std::vector<long> id(n);
  std::vector<double> radius(n), mass(n);
  for (size_t i = 0; i < n; ++i) id[i] = p.id(i), radius[i] = p.radius(i), mass[i] = p.mass(i);
  h5.write(pg + "/id", id, n);
  h5.write(pg + "/radius", radius, n);
  h5.write(pg + "/mass", mass, n);
  h5.write(pg + "/x", rows3(p.x, p.n), n, 3);
  h5.write(pg + "/v", rows3(p.v, p.n), n, 3);
  h5.write(pg + "/omega", rows3(p.omega, p.n), n, 3);
  h5.write(pg + "/f", rows3(p.f, p.n), n, 3);
  h5.write(pg + "/torque", rows3(p.torque, p.n), n, 3);
}

HostParticles read_particles(const H5Output& h5, const std::string& pg) {
  size_t n = 0, rows = 0, cols = 0;
  const std::vector<long> id = h5.read_longs(pg + "/id", &n);
  const std::vector<double> radius = h5.read_doubles(pg + "/radius");
  const std::vector<double> mass = h5.read_doubles(pg + "/mass");
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw std::runtime_error(h5.path() + ": " + pg + ": inconsistent particle arrays (" + what + ")");
  };
  need(radius.size() == n && mass.size() == n, "radius/mass length");
  HostParticles p = make_host_particles(static_cast<int>(n));
  for (size_t i = 0; i < n; ++i) p.id(i) = static_cast<int>(id[i]), p.radius(i) = radius[i], p.mass(i) = mass[i];
  const char* vecs[] = {"x", "v", "omega", "f", "torque"};
  decltype(p.x)* dst[] = {&p.x, &p.v, &p.omega, &p.f, &p.torque};
  for (int k = 0; k < 5; ++k) {
    const std::vector<double> flat = h5.read_doubles(pg + "/" + vecs[k], &rows, &cols);
    need(rows == n && cols == 3, std::string(vecs[k]) + " shape");
    set_rows3(*dst[k], flat, static_cast<int>(n));
  }
  return p;
}

void write_engine_state(H5Output& h5, const std::string& group, const EngineState& s) {
  const size_t n = static_cast<size_t>(s.particles.n);
  write_particles(h5, group + "/particles", s.particles);
  h5.set_attribute(group, "step", s.step);
  h5.set_attribute(group, "walls", static_cast<long>(s.walls));
  h5.write(group + "/wall_active", as_longs(s.wall_active), s.wall_active.size());
  const std::string lg = group + "/neighbor_list";
  h5.set_attribute(lg, "capacity", static_cast<long>(s.capacity));
  h5.set_attribute(lg, "builds", static_cast<long>(s.builds));
  h5.set_attribute(lg, "grow_events", static_cast<long>(s.grow_events));
  h5.write(lg + "/x_at_build", s.x_at_build, s.x_at_build.size() / 3, 3);
  h5.set_attribute(lg, "has_history", s.count.empty() ? 0L : 1L);
  if (!s.count.empty()) {
    const size_t cap = static_cast<size_t>(s.capacity);
    h5.write(lg + "/count", as_longs(s.count), n);
    h5.write(lg + "/partner_ids", as_longs(s.partner_ids), n, cap);
    h5.write(lg + "/history", s.history, n, 3 * cap);
  }
  h5.set_attribute(group, "has_wall_history", s.wall_history.empty() ? 0L : 1L);
  if (!s.wall_history.empty())
    h5.write(group + "/wall_history", s.wall_history, n, 3 * static_cast<size_t>(s.walls));
}

EngineState read_engine_state(const H5Output& h5, const std::string& group) {
  EngineState s;
  s.particles = read_particles(h5, group + "/particles");
  const size_t n = static_cast<size_t>(s.particles.n);
  size_t rows = 0, cols = 0;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw std::runtime_error(h5.path() + ": " + group + ": inconsistent engine state (" + what + ")");
  };
  s.step = h5.attribute_long(group, "step");
  s.walls = static_cast<int>(h5.attribute_long(group, "walls"));
  s.wall_active = as_ints(h5.read_longs(group + "/wall_active"));
  need(static_cast<int>(s.wall_active.size()) == s.walls, "wall_active length");
  const std::string lg = group + "/neighbor_list";
  s.capacity = static_cast<int>(h5.attribute_long(lg, "capacity"));
  s.builds = static_cast<int>(h5.attribute_long(lg, "builds"));
  s.grow_events = static_cast<int>(h5.attribute_long(lg, "grow_events"));
  s.x_at_build = h5.read_doubles(lg + "/x_at_build", &rows, &cols);
  need(s.x_at_build.size() == 3 * n, "x_at_build shape");
  if (h5.attribute_long(lg, "has_history") == 1) {
    s.count = as_ints(h5.read_longs(lg + "/count"));
    s.partner_ids = as_ints(h5.read_longs(lg + "/partner_ids"));
    s.history = h5.read_doubles(lg + "/history");
    const size_t cap = static_cast<size_t>(s.capacity);
    need(s.count.size() == n && s.partner_ids.size() == n * cap && s.history.size() == 3 * n * cap,
         "pair history shape");
  }
  if (h5.attribute_long(group, "has_wall_history") == 1) {
    s.wall_history = h5.read_doubles(group + "/wall_history");
    need(s.wall_history.size() == 3 * n * static_cast<size_t>(s.walls), "wall history shape");
  }
  return s;
}

}  // namespace kdem
