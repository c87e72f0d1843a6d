#include "kdem/replica_checkpoint.hpp"

#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "kdem/engine_checkpoint.hpp"

namespace kdem {

namespace {

const Phase kPhases[] = {Phase::fill,    Phase::settle,       Phase::shape, Phase::static_collect, Phase::startup,
                         Phase::reshape, Phase::flow_collect, Phase::close, Phase::done};

Phase phase_from_name(const std::string& name, const std::string& where) {
  for (Phase p : kPhases)
    if (name == phase_name(p)) return p;
  throw std::runtime_error(where + ": unknown phase '" + name + "'");
}

void write_fields(H5Output& h5, const std::string& g, const FieldSums& f) {
  h5.write(g + "/sums", f.sums, f.sums.size());
  h5.set_attribute(g, "samples", f.samples);
  h5.set_attribute(g, "duration_s", f.duration);
}

FieldSums read_fields(const H5Output& h5, const std::string& g) {
  FieldSums f;
  f.sums = h5.read_doubles(g + "/sums");
  f.samples = h5.attribute_long(g, "samples");
  f.duration = h5.attribute_double(g, "duration_s");
  return f;
}

std::string snapshot_group(const std::string& group, size_t k) {
  std::ostringstream s;
  s << group << "/snapshots/" << std::setw(2) << std::setfill('0') << k;
  return s.str();
}

}  // namespace

void write_replica_checkpoint(H5Output& h5, const std::string& group, const ReplicaCheckpoint& k) {
  const std::string pg = group + "/protocol";
  h5.set_attribute(pg, "phase", std::string(phase_name(k.phase)));
  h5.set_attribute(pg, "phase_start_step", k.phase_start_step);
  h5.set_attribute(pg, "open_time_s", k.open_time);
  h5.set_attribute(pg, "mass_prev_g", k.mass_prev);
  h5.set_attribute(pg, "last_ke_ratio", k.last_ke_ratio);
  h5.set_attribute(pg, "removed_below_g", k.removed_below_mass);
  h5.set_attribute(pg, "removed_shaping_g", k.removed_shaping_mass);
  h5.set_attribute(pg, "removed_below_n", k.removed_below_n);
  h5.set_attribute(pg, "removed_shaping_n", k.removed_shaping_n);
  h5.set_attribute(pg, "fields_active", k.fields_active ? 1L : 0L);
  h5.set_attribute(pg, "fields_start_step", k.fields_start_step);
  if (k.fields_active) write_fields(h5, pg + "/fields_in_progress", k.fields);
  std::vector<double> box;
  std::vector<long> periodic;
  for (int a = 0; a < 3; ++a) box.push_back(k.box.lo[a]), box.push_back(k.box.hi[a]), periodic.push_back(k.box.periodic[a]);
  h5.write(pg + "/box_lo_hi", box, 3, 2);
  h5.write(pg + "/box_periodic", periodic, 3);

  const ReplicaResult& r = k.partial;
  const std::string rg = group + "/result";
  h5.set_attribute(rg, "replica", static_cast<long>(r.replica));
  h5.set_attribute(rg, "seed", std::to_string(r.seed));
  h5.set_attribute(rg, "m_s_used_gps", r.m_s_used);
  h5.set_attribute(rg, "tau_used_s", r.tau_used);
  h5.set_attribute(rg, "r_s_cm", r.r_s);
  h5.set_attribute(rg, "r_d_cm", r.r_d);
  h5.set_attribute(rg, "settle_time_s", r.settle_time);
  h5.set_attribute(rg, "n_collect", r.n_collect);
  h5.set_attribute(rg, "surface_before_reshape_cm", r.surface_before_reshape);
  h5.set_attribute(rg, "reshape_sample", static_cast<long>(r.reshape_sample));
  h5.set_attribute(rg, "end_sample", static_cast<long>(r.end_sample));
  h5.set_attribute(rg, "collection_target_mass_g", r.collection_target_mass);
  h5.set_attribute(rg, "steps", r.steps);
  h5.set_attribute(rg, "particle_steps", r.particle_steps);
  h5.set_attribute(rg, "wall_seconds", r.wall_seconds);
  h5.set_attribute(rg, "inserted_g", r.mass.inserted);
  h5.set_attribute(rg, "n_inserted", r.mass.n_inserted);
  h5.write(rg + "/warnings", r.warnings);
  h5.write(rg + "/t_f_s", r.t_f, r.t_f.size());
  h5.write(rg + "/discharged_g", r.discharged, r.discharged.size());
  h5.set_attribute(rg, "static_fields_done", r.static_fields.samples > 0 || !r.static_fields.sums.empty() ? 1L : 0L);
  if (r.static_fields.samples > 0 || !r.static_fields.sums.empty()) write_fields(h5, rg + "/static_fields", r.static_fields);
  std::vector<std::string> names;
  std::vector<double> t0, t1, mass;
  std::vector<long> n0, n1;
  for (const PhaseRecord& p : r.phases) {
    names.push_back(p.name);
    t0.push_back(p.t_start), t1.push_back(p.t_end), mass.push_back(p.mass_end);
    n0.push_back(p.particles_start), n1.push_back(p.particles_end);
  }
  h5.write(rg + "/phases/name", names);
  h5.write(rg + "/phases/t_start_s", t0, t0.size());
  h5.write(rg + "/phases/t_end_s", t1, t1.size());
  h5.write(rg + "/phases/mass_end_g", mass, mass.size());
  h5.write(rg + "/phases/particles_start", n0, n0.size());
  h5.write(rg + "/phases/particles_end", n1, n1.size());

  write_engine_state(h5, group + "/engine", k.engine);

  h5.set_attribute(group, "snapshots", static_cast<long>(k.snapshots.size()));
  for (size_t s = 0; s < k.snapshots.size(); ++s) {
    const std::string sg = snapshot_group(group, s);
    write_particles(h5, sg, k.snapshots[s].particles);
    h5.set_attribute(sg, "label", k.snapshots[s].label);
    h5.set_attribute(sg, "time_s", k.snapshots[s].time);
  }
}

ReplicaCheckpoint read_replica_checkpoint(const H5Output& h5, const std::string& group) {
  ReplicaCheckpoint k;
  const std::string pg = group + "/protocol";
  k.phase = phase_from_name(h5.attribute_string(pg, "phase"), h5.path() + ": " + pg);
  k.phase_start_step = h5.attribute_long(pg, "phase_start_step");
  k.open_time = h5.attribute_double(pg, "open_time_s");
  k.mass_prev = h5.attribute_double(pg, "mass_prev_g");
  k.last_ke_ratio = h5.attribute_double(pg, "last_ke_ratio");
  k.removed_below_mass = h5.attribute_double(pg, "removed_below_g");
  k.removed_shaping_mass = h5.attribute_double(pg, "removed_shaping_g");
  k.removed_below_n = h5.attribute_long(pg, "removed_below_n");
  k.removed_shaping_n = h5.attribute_long(pg, "removed_shaping_n");
  k.fields_active = h5.attribute_long(pg, "fields_active") == 1;
  k.fields_start_step = h5.attribute_long(pg, "fields_start_step");
  if (k.fields_active) k.fields = read_fields(h5, pg + "/fields_in_progress");
  const std::vector<double> box = h5.read_doubles(pg + "/box_lo_hi");
  const std::vector<long> periodic = h5.read_longs(pg + "/box_periodic");
  if (box.size() != 6 || periodic.size() != 3) throw std::runtime_error(h5.path() + ": " + pg + ": box has the wrong shape");
  for (int a = 0; a < 3; ++a) k.box.lo[a] = box[2 * a], k.box.hi[a] = box[2 * a + 1], k.box.periodic[a] = periodic[a] != 0;

  ReplicaResult& r = k.partial;
  const std::string rg = group + "/result";
  r.replica = static_cast<int>(h5.attribute_long(rg, "replica"));
  r.seed = std::stoull(h5.attribute_string(rg, "seed"));
  r.m_s_used = h5.attribute_double(rg, "m_s_used_gps");
  r.tau_used = h5.attribute_double(rg, "tau_used_s");
  r.r_s = h5.attribute_double(rg, "r_s_cm");
  r.r_d = h5.attribute_double(rg, "r_d_cm");
  r.settle_time = h5.attribute_double(rg, "settle_time_s");
  r.n_collect = h5.attribute_long(rg, "n_collect");
  r.surface_before_reshape = h5.attribute_double(rg, "surface_before_reshape_cm");
  r.reshape_sample = static_cast<size_t>(h5.attribute_long(rg, "reshape_sample"));
  r.end_sample = static_cast<size_t>(h5.attribute_long(rg, "end_sample"));
  r.collection_target_mass = h5.attribute_double(rg, "collection_target_mass_g");
  r.steps = h5.attribute_long(rg, "steps");
  r.particle_steps = h5.attribute_double(rg, "particle_steps");
  r.wall_seconds = h5.attribute_double(rg, "wall_seconds");
  r.mass.inserted = h5.attribute_double(rg, "inserted_g");
  r.mass.n_inserted = h5.attribute_long(rg, "n_inserted");
  r.warnings = h5.read_strings(rg + "/warnings");
  r.t_f = h5.read_doubles(rg + "/t_f_s");
  r.discharged = h5.read_doubles(rg + "/discharged_g");
  if (r.t_f.size() != r.discharged.size())
    throw std::runtime_error(h5.path() + ": " + rg + ": t_f_s and discharged_g differ in length");
  if (h5.attribute_long(rg, "static_fields_done") == 1) r.static_fields = read_fields(h5, rg + "/static_fields");
  const std::vector<std::string> names = h5.read_strings(rg + "/phases/name");
  const std::vector<double> t0 = h5.read_doubles(rg + "/phases/t_start_s"), t1 = h5.read_doubles(rg + "/phases/t_end_s"),
                            mass = h5.read_doubles(rg + "/phases/mass_end_g");
  const std::vector<long> n0 = h5.read_longs(rg + "/phases/particles_start"),
                          n1 = h5.read_longs(rg + "/phases/particles_end");
  if (names.empty() || t0.size() != names.size() || t1.size() != names.size() || mass.size() != names.size() ||
      n0.size() != names.size() || n1.size() != names.size())
    throw std::runtime_error(h5.path() + ": " + rg + "/phases: inconsistent phase records");
  for (size_t p = 0; p < names.size(); ++p) r.phases.push_back({names[p], t0[p], t1[p], n0[p], n1[p], mass[p]});

  k.engine = read_engine_state(h5, group + "/engine");

  const long snapshots = h5.attribute_long(group, "snapshots");
  for (long s = 0; s < snapshots; ++s) {
    const std::string sg = snapshot_group(group, static_cast<size_t>(s));
    k.snapshots.push_back({h5.attribute_string(sg, "label"), h5.attribute_double(sg, "time_s"), read_particles(h5, sg)});
  }
  return k;
}

}  // namespace kdem
