#include "kdem/hopper_study.hpp"

#include "kdem/json_text.hpp"

#include <Kokkos_Core.hpp>
#include <Kokkos_Timer.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>

#include "kdem/config_error.hpp"
#include "kdem/h5_output.hpp"
#include "kdem/hopper_geometry.hpp"
#include "kdem/hopper_protocol.hpp"
#include "kdem/interrupt.hpp"
#include "kdem/replica_checkpoint.hpp"
#include "kdem/runner.hpp"
#include "kdem/version.hpp"
#include "kdem/xdmf.hpp"

namespace kdem {

namespace fs = std::filesystem;

ReplicaFlow read_replica_flow(const H5Output& h5, const std::string& group) {
  const std::string mf = group + "/mass_flow";
  ReplicaFlow f;
  f.steady.rate = h5.attribute_double(mf, "steady_rate_gps");
  f.steady.se = h5.attribute_double(mf, "steady_rate_se_gps");
  f.fit.m_s = h5.attribute_double(mf, "fit_m_s_gps");
  f.fit.m_s_se = h5.attribute_double(mf, "fit_m_s_se_gps");
  f.fit.tau = h5.attribute_double(mf, "fit_tau_s");
  f.fit.tau_se = h5.attribute_double(mf, "fit_tau_se_s");
  f.fit.converged = h5.attribute_long(mf, "fit_converged") == 1;
  return f;
}

namespace {

std::string replica_group(int k) {
  std::ostringstream s;
  s << "/replicas/replica_" << std::setw(3) << std::setfill('0') << k;
  return s.str();
}

// Writes particle snapshots into the HDF5 file and keeps the XDMF sidecar in step.
class SnapshotWriter {
 public:
  // Snapshots of replicas before `first_replica` already in the file (a resumed run).
  void adopt_existing(int first_replica) {
    if (!h5_.exists("/snapshots")) return;
    for (int k = 0; k < first_replica; ++k) {
      std::ostringstream g;
      g << "/snapshots/replica_" << std::setw(3) << std::setfill('0') << k;
      if (!h5_.exists(g.str())) continue;
      for (const std::string& name : h5_.children(g.str())) {
        const std::string base = g.str() + "/" + name;
        size_t n = 0;
        h5_.read_doubles(base + "/radius", &n);
        snapshots_.push_back(describe(base, n));
      }
    }
  }

  SnapshotWriter(H5Output& h5, std::string xmf_path, std::string h5_name)
      : h5_(h5), xmf_(std::move(xmf_path)), h5_name_(std::move(h5_name)) {}

  void write(int replica, const std::string& label, const HostParticles& p, double sim_time) {
    std::ostringstream g;
    g << "/snapshots/replica_" << std::setw(3) << std::setfill('0') << replica << "/" << std::setw(2)
      << std::setfill('0') << per_replica_count(replica) << "_" << label;
    const std::string base = g.str();
    const size_t n = p.n;
    std::vector<double> x(3 * n), v(3 * n), w(3 * n), r(n);
    std::vector<long> id(n), cells(n);
    for (size_t i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) {
        x[3 * i + a] = a == 2 ? box_wrap_z(p.x(i, 2)) : p.x(i, a);
        v[3 * i + a] = p.v(i, a);
        w[3 * i + a] = p.omega(i, a);
      }
      r[i] = p.radius(i);
      id[i] = p.id(i);
      cells[i] = static_cast<long>(i);
    }
    h5_.write(base + "/position", x, n, 3);
    h5_.write(base + "/velocity", v, n, 3);
    h5_.write(base + "/angular_velocity", w, n, 3);
    h5_.write(base + "/radius", r, n);
    h5_.write(base + "/id", id, n);
    h5_.write(base + "/vertices", cells, n);
    h5_.set_attribute(base, "time", sim_time);
    h5_.set_attribute(base, "label", label);
    snapshots_.push_back(describe(base, n));
    h5_.flush();
    write_xdmf(xmf_, h5_name_, snapshots_);
  }

  double thickness = 1.0;

 private:
  XdmfSnapshot describe(const std::string& base, size_t n) const {
    XdmfSnapshot s;
    s.name = base.substr(std::string("/snapshots/").size());
    s.time = static_cast<double>(snapshots_.size());
    s.count = static_cast<long>(n);
    s.position = base + "/position";
    s.scalars = {{"radius", base + "/radius", false}, {"id", base + "/id", true}};
    s.vectors = {{"velocity", base + "/velocity", false}, {"angular_velocity", base + "/angular_velocity", false}};
    s.connectivity = base + "/vertices";
    return s;
  }
  double box_wrap_z(double z) const { return z - thickness * std::floor(z / thickness); }
  int per_replica_count(int replica) {
    if (replica != current_replica_) current_replica_ = replica, count_ = 0;
    return count_++;
  }
  H5Output& h5_;
  std::string xmf_, h5_name_;
  std::vector<XdmfSnapshot> snapshots_;
  int current_replica_ = -1, count_ = 0;
};

void write_fields(H5Output& h5, const std::string& group, const FieldSums& f, int bins) {
  if (f.samples == 0) return;
  h5.write(group + "/sums", f.sums, bins, kFieldQuantities);
  h5.set_attribute(group, "samples", f.samples);
  h5.set_attribute(group, "duration_s", f.duration);
}

void write_grid(H5Output& h5, const PolarGrid& grid) {
  const std::string g = "/fields_grid";
  h5.set_attribute(g, "dr_cm", grid.spec.dr);
  h5.set_attribute(g, "dtheta_rad", grid.spec.dtheta);
  h5.set_attribute(g, "theta_min_rad", grid.spec.theta_min);
  h5.set_attribute(g, "theta_max_rad", grid.theta_max);
  h5.set_attribute(g, "nr", static_cast<long>(grid.spec.nr));
  h5.set_attribute(g, "ntheta", static_cast<long>(grid.spec.ntheta));
  h5.set_attribute(g, "y_min_cm", grid.spec.y_min);
  h5.set_attribute(g, "thickness_cm", grid.thickness);
  h5.set_attribute(g, "layout", std::string("sums[bin][quantity], bin = ir * ntheta + jtheta; r in [ir dr, (ir+1) dr), "
                                            "theta in [theta_min + j dtheta, ...) from the centreline towards +x"));
  h5.write(g + "/bin_volume_cm3", grid.volume, grid.spec.nr, grid.spec.ntheta);
  h5.write(g + "/quantities", std::vector<std::string>{"volume", "mass", "m_v_r", "m_v_theta", "m_v_r_v_r",
                                                       "m_v_theta_v_theta", "m_v_r_v_theta", "W_rr", "W_thetatheta",
                                                       "W_rtheta", "W_zz", "F_r", "F_theta", "count"});
}

void write_replica(H5Output& h5, const ReplicaResult& r, const Scales& sc, int bins) {
  const std::string g = replica_group(r.replica);
  write_fields(h5, g + "/fields/static", r.static_fields, bins);
  write_fields(h5, g + "/fields/flowing", r.flowing_fields, bins);
  h5.set_attribute(g, "seed", std::to_string(r.seed));
  h5.set_attribute(g, "complete", r.complete ? 1L : 0L);
  h5.set_attribute(g, "stopped_in", r.stopped_in);
  h5.set_attribute(g, "m_s_used_gps", r.m_s_used);
  h5.set_attribute(g, "tau_used_s", r.tau_used);
  h5.set_attribute(g, "r_s_cm", r.r_s);
  h5.set_attribute(g, "r_d_cm", r.r_d);
  h5.set_attribute(g, "settle_time_s", r.settle_time);
  h5.set_attribute(g, "n_particles_collect", r.n_collect);
  h5.set_attribute(g, "surface_radius_before_reshape_cm", r.surface_before_reshape);
  h5.write(g + "/warnings", r.warnings);
  h5.set_attribute(g, "collection_target_mass_g", r.collection_target_mass);
  h5.set_attribute(g, "steps", r.steps);
  h5.set_attribute(g, "particle_steps", r.particle_steps);
  h5.set_attribute(g, "wall_seconds", r.wall_seconds);
  // Phases.
  std::vector<std::string> names;
  std::vector<double> t0, t1, mass;
  std::vector<long> n0, n1;
  for (const PhaseRecord& p : r.phases) {
    names.push_back(p.name);
    t0.push_back(p.t_start);
    t1.push_back(p.t_end);
    n0.push_back(p.particles_start);
    n1.push_back(p.particles_end);
    mass.push_back(p.mass_end);
  }
  h5.write(g + "/phases/name", names);
  h5.write(g + "/phases/t_start_s", t0, t0.size());
  h5.write(g + "/phases/t_end_s", t1, t1.size());
  h5.write(g + "/phases/particles_start", n0, n0.size());
  h5.write(g + "/phases/particles_end", n1, n1.size());
  h5.write(g + "/phases/mass_end_g", mass, mass.size());
  // Mass bookkeeping.
  const MassBook& b = r.mass;
  const std::string mb = g + "/mass_book";
  h5.set_attribute(mb, "inserted_g", b.inserted);
  h5.set_attribute(mb, "above_exit_g", b.above_exit);
  h5.set_attribute(mb, "below_exit_g", b.below_exit);
  h5.set_attribute(mb, "removed_below_g", b.removed_below);
  h5.set_attribute(mb, "removed_shaping_g", b.removed_shaping);
  h5.set_attribute(mb, "n_inserted", b.n_inserted);
  h5.set_attribute(mb, "n_above_exit", b.n_above_exit);
  h5.set_attribute(mb, "n_below_exit", b.n_below_exit);
  h5.set_attribute(mb, "n_removed_below", b.n_removed_below);
  h5.set_attribute(mb, "n_removed_shaping", b.n_removed_shaping);
  // Mass flow.
  const std::string mf = g + "/mass_flow";
  h5.write(mf + "/t_f_s", r.t_f, r.t_f.size());
  h5.write(mf + "/discharged_g", r.discharged, r.discharged.size());
  h5.write(mf + "/bin_t0_s", r.bins.t0, r.bins.t0.size());
  h5.write(mf + "/bin_t1_s", r.bins.t1, r.bins.t1.size());
  h5.write(mf + "/bin_rate_gps", r.bins.rate, r.bins.rate.size());
  h5.set_attribute(mf, "reshape_sample", static_cast<long>(r.reshape_sample));
  h5.set_attribute(mf, "end_sample", static_cast<long>(r.end_sample));
  h5.set_attribute(mf, "steady_rate_gps", r.steady.rate);
  h5.set_attribute(mf, "steady_rate_se_gps", r.steady.se);
  h5.set_attribute(mf, "steady_rate_dimless", r.steady.rate / sc.mass_flow);
  h5.set_attribute(mf, "steady_rate_se_dimless", r.steady.se / sc.mass_flow);
  h5.set_attribute(mf, "steady_window_s", r.steady.t_end - r.steady.t_start);
  h5.set_attribute(mf, "fit_m_s_gps", r.fit.m_s);
  h5.set_attribute(mf, "fit_m_s_se_gps", r.fit.m_s_se);
  h5.set_attribute(mf, "fit_tau_s", r.fit.tau);
  h5.set_attribute(mf, "fit_tau_se_s", r.fit.tau_se);
  h5.set_attribute(mf, "fit_m_s_dimless", r.fit.m_s / sc.mass_flow);
  h5.set_attribute(mf, "fit_tau_dimless", r.fit.tau / sc.time);
  h5.set_attribute(mf, "fit_converged", r.fit.converged ? 1L : 0L);
  h5.set_attribute(mf, "fit_points", static_cast<long>(r.fit.points));
  h5.set_attribute(mf, "fit_residual_rms_gps", r.fit.residual_rms);
}

// What the final statistics need from a replica that a resumed run finds complete in the file.
ReplicaResult read_replica_summary(const H5Output& h5, int k) {
  const std::string g = replica_group(k);
  ReplicaResult r;
  r.replica = k;
  r.complete = h5.attribute_long(g, "complete") == 1;
  r.settle_time = h5.attribute_double(g, "settle_time_s");
  r.n_collect = h5.attribute_long(g, "n_particles_collect");
  r.surface_before_reshape = h5.attribute_double(g, "surface_radius_before_reshape_cm");
  r.steps = h5.attribute_long(g, "steps");
  r.particle_steps = h5.attribute_double(g, "particle_steps");
  r.wall_seconds = h5.attribute_double(g, "wall_seconds");
  r.m_s_used = h5.attribute_double(g, "m_s_used_gps");
  r.tau_used = h5.attribute_double(g, "tau_used_s");
  r.mass.n_inserted = h5.attribute_long(g + "/mass_book", "n_inserted");
  const ReplicaFlow flow = read_replica_flow(h5, g);
  r.steady = flow.steady;
  r.fit = flow.fit;
  r.warnings = h5.read_strings(g + "/warnings");
  return r;
}

// A consistent copy of the output after each complete replica, written beside it and renamed into
// place, so a crash (even SIGKILL in the middle of an HDF5 write) never costs more than the replica
// in progress.
void write_checkpoint(H5Output& h5, const std::string& h5_path, const std::string& checkpoint_path) {
  h5.flush();
  const std::string partial = checkpoint_path + ".partial";
  fs::copy_file(h5_path, partial, fs::copy_options::overwrite_existing);
  fs::rename(partial, checkpoint_path);
}

// The state of the replica in progress, written beside the output (temporary file, then rename):
// with the per-replica checkpoint it lets --resume continue that replica bitwise. It names its
// replica; a state whose replica is already complete in the per-replica checkpoint is stale.
void write_state_file(const std::string& path, const HopperConfig& c, int replica, double m_s, double tau,
                      const ReplicaCheckpoint& k) {
  const std::string partial = path + ".partial";
  {
    H5Output h5(partial);
    h5.write_text("/config", c.resolved_toml);
    h5.set_attribute("/", "kdem_version", std::string(kVersion));
    h5.set_attribute("/", "git_hash", std::string(kGitHash));
    h5.set_attribute("/", "replica", static_cast<long>(replica));
    h5.set_attribute("/", "m_s_gps", m_s);
    h5.set_attribute("/", "tau_s", tau);
    write_replica_checkpoint(h5, "/replica", k);
    h5.flush();
  }
  fs::rename(partial, path);
}

std::string format_eta(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  std::ostringstream o;
  if (s >= 3600) o << s / 3600 << "h" << std::setw(2) << std::setfill('0') << (s % 3600) / 60 << "m";
  else if (s >= 60) o << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60 << "s";
  else o << s << "s";
  return o.str();
}

}  // namespace

StudyResult run_hopper_study(const HopperConfig& c, const StudyOptions& o) {
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  {
    std::ofstream t(fs::path(o.out_dir) / "config.resolved.toml");
    if (ec || !t)
      throw ConfigError("config error: --out = '" + o.out_dir + "': the output directory cannot be created or written");
    t << "# kdem " << kVersion << " (" << kGitHash << "): the configuration as run, defaults included\n"
      << c.resolved_toml;
  }
  const HopperGeometry g(c.orifice_width, c.wall_angle_deg * M_PI / 180.0, c.height, c.below_exit, c.thickness);
  const Scales sc = dimensionless_scales(c);
  const std::string h5_path = (fs::path(o.out_dir) / "hopper.h5").string();
  const std::string xmf_path = (fs::path(o.out_dir) / "hopper.xmf").string();
  // Two checkpoints: the output as it was after the last complete replica, and the state of the
  // replica in progress (every [output].checkpoint_interval seconds, and on an interrupt).
  const std::string checkpoint_path = (fs::path(o.out_dir) / ".hopper.checkpoint.h5").string();
  const std::string state_path = (fs::path(o.out_dir) / ".hopper.state.h5").string();
  int first_replica = 0;
  const bool have_replicas = o.resume && fs::exists(checkpoint_path);
  const bool have_state = o.resume && fs::exists(state_path);
  if (o.resume) {
    if (!have_replicas && !have_state)
      throw ConfigError("config error: --resume: no checkpoint in '" + o.out_dir +
                        "' (the first is written after output.checkpoint_interval seconds or the first replica); "
                        "run without --resume");
    for (const std::string& path : {checkpoint_path, state_path}) {
      if (!fs::exists(path)) continue;
      const H5Output ck(path, H5Mode::read);
      if (ck.read_text("/config") != c.resolved_toml)
        throw ConfigError("config error: --resume: '" + o.out_dir +
                          "' was run with a different configuration; resume with the config in its "
                          "config.resolved.toml, or choose another --out");
    }
    if (have_replicas) fs::copy_file(checkpoint_path, h5_path, fs::copy_options::overwrite_existing);
  }
  H5Output h5 = have_replicas ? H5Output(h5_path, H5Mode::append) : H5Output(h5_path);
  if (have_replicas)
    while (first_replica < c.replicas && h5.exists(replica_group(first_replica)) &&
           h5.attribute_long(replica_group(first_replica), "complete") == 1)
      ++first_replica;
  // The replica in progress, if the state file is for the first one not complete.
  std::unique_ptr<ReplicaCheckpoint> resume_state;
  double resume_m_s = 0.0, resume_tau = 0.0;
  if (have_state) {
    const H5Output st(state_path, H5Mode::read);
    if (st.attribute_long("/", "replica") == first_replica) {
      resume_state = std::make_unique<ReplicaCheckpoint>(read_replica_checkpoint(st, "/replica"));
      resume_m_s = st.attribute_double("/", "m_s_gps");
      resume_tau = st.attribute_double("/", "tau_s");
    }
  }
  h5.write_text("/config", c.resolved_toml);
  h5.write_text("/provenance", provenance_json());
  h5.set_attribute("/", "kdem_version", std::string(kVersion));
  h5.set_attribute("/", "git_hash", std::string(kGitHash));
  h5.set_attribute("/", "kokkos_version", static_cast<long>(KOKKOS_VERSION));
  h5.set_attribute("/", "execution_space", std::string(ExecSpace::name()));
  h5.set_attribute("/", "threads", static_cast<long>(ExecSpace().concurrency()));
  h5.set_attribute("/", "replicas_planned", c.replicas);
  h5.set_attribute("/", "complete", 0L);
  h5.set_attribute("/geometry", "r0_cm", g.r0);
  h5.set_attribute("/geometry", "y_exit_cm", g.y_exit);
  h5.set_attribute("/geometry", "top_width_cm", g.top_width);
  h5.set_attribute("/geometry", "theta_w_rad", g.theta_w);
  h5.set_attribute("/geometry", "apex", std::string("origin; y up; z periodic over [0, b]"));
  h5.flush();
  const PolarGrid grid = PolarGrid::for_hopper(g, c.field_dr, c.field_dtheta_deg * M_PI / 180.0);
  if (c.fields) write_grid(h5, grid);
  SnapshotWriter snaps(h5, xmf_path, "hopper.h5");
  snaps.thickness = g.thickness;
  snaps.adopt_existing(first_replica);

  InterruptGuard guard;
  clear_interrupt();
  Kokkos::Timer wall;
  StudyResult result;
  std::vector<ReplicaResult> done;
  double m_s = c.m_s_dimless * sc.mass_flow, tau = c.tau_dimless * sc.time;
  double last_print = -1.0;
  double settle_estimate = std::max(c.settle_min_time, 0.15);

  double resumed_wall = 0.0;  // wall time the checkpointed replicas took in earlier runs
  for (int k = 0; k < first_replica; ++k) {
    ReplicaResult r = read_replica_summary(h5, k);
    resumed_wall += r.wall_seconds;
    settle_estimate = r.settle_time;
    if (k == 0 && c.shaping_source == "first_replica" && r.fit.converged && r.fit.m_s > 0 && r.fit.tau > 0)
      m_s = r.fit.m_s, tau = r.fit.tau;
    ++result.replicas_done;
    result.steps += r.steps;
    done.push_back(std::move(r));
  }
  if (o.resume && o.progress) {
    std::fprintf(stderr, "resuming: %d of %ld replicas complete in the checkpoint", first_replica, c.replicas);
    if (resume_state)
      std::fprintf(stderr, "; replica %d continues in %s at t = %.4f s", first_replica + 1,
                   phase_name(resume_state->phase), resume_state->engine.step * c.dt);
    std::fprintf(stderr, "\n");
  }
  if (resume_state && (resume_m_s != m_s || resume_tau != tau))
    throw std::runtime_error("--resume: the replica state in '" + o.out_dir +
                             "' was shaped with other m_s, tau than this run derives; the checkpoints are inconsistent");
  Kokkos::Timer since_checkpoint;

  auto planned_time = [&](double settle) {
    return settle + c.static_time + c.startup_taus * tau + surface_drop_mass(c, g) / m_s;
  };

  for (int k = first_replica; k < c.replicas && !result.interrupted; ++k) {
    if (interrupt_requested()) {  // arrived as the last replica finished: nothing to checkpoint
      result.interrupted = true;
      break;
    }
    ProtocolHooks hooks;
    hooks.interrupted = [] { return interrupt_requested(); };
    hooks.checkpoint_due = [&] {
      return c.checkpoint_interval > 0.0 && since_checkpoint.seconds() >= c.checkpoint_interval;
    };
    hooks.checkpoint = [&, k](const ReplicaCheckpoint& state) {
      write_state_file(state_path, c, k, m_s, tau, state);
      since_checkpoint.reset();
    };
    hooks.warning = [](const std::string& w) { std::fprintf(stderr, "\nwarning: %s\n", w.c_str()); };
    if (c.snapshots)
      hooks.snapshot = [&, k](const std::string& label, const HostParticles& p, double t) { snaps.write(k, label, p, t); };
    if (o.progress)
      hooks.progress = [&, k](const ProgressInfo& info) {
        const double now = wall.seconds();
        if (now - last_print < 1.0) return;
        last_print = now;
        const double per_replica = planned_time(settle_estimate);
        const double left = std::max(per_replica - info.sim_time, 0.0) + (c.replicas - k - 1) * per_replica;
        std::fprintf(stderr, "\r[replica %d/%ld] %-14s t = %.4f s  N = %ld  %.0f steps/s  ETA %s   ", k + 1, c.replicas,
                     phase_name(info.phase), info.sim_time, info.particles, info.steps_per_second,
                     format_eta(left / c.dt / std::max(info.steps_per_second, 1e-9)).c_str());
        std::fflush(stderr);
      };
    ReplicaResult r;
    try {
      r = run_replica(c, g, grid, k, m_s, tau, hooks, k == first_replica ? resume_state.get() : nullptr);
    } catch (ReplicaFailure& failure) {
      write_replica(h5, failure.partial, sc, grid.bins());
      h5.set_attribute("/", "error", std::string(failure.what()));
      h5.flush();
      if (o.progress) std::fprintf(stderr, "\n");
      throw;
    }
    write_replica(h5, r, sc, grid.bins());
    h5.flush();
    if (r.complete) {
      write_checkpoint(h5, h5_path, checkpoint_path);
      fs::remove(state_path, ec);  // stale now: its replica is complete in the checkpoint
      since_checkpoint.reset();
    }
    result.interrupted = !r.complete;
    if (r.complete) {
      settle_estimate = r.settle_time;
      if (k == 0 && c.shaping_source == "first_replica" && r.fit.converged && r.fit.m_s > 0 && r.fit.tau > 0) {
        m_s = r.fit.m_s;
        tau = r.fit.tau;
      }
      ++result.replicas_done;
    }
    result.steps += r.steps;
    done.push_back(std::move(r));
  }
  if (o.progress) std::fprintf(stderr, "\n");

  // Statistics over complete replicas.
  std::vector<ReplicaFlow> flows;
  std::vector<double> n_collect;
  double particle_steps = 0.0;
  for (const ReplicaResult& r : done) {
    particle_steps += r.particle_steps;
    if (!r.complete) continue;
    flows.push_back({r.steady, r.fit});
    n_collect.push_back(static_cast<double>(r.n_collect));
  }
  const FlowOverReplicas stats = flow_over_replicas(flows);
  const MeanSe &m = stats.steady_rate, &ms = stats.m_s, &ta = stats.tau;
  const MeanSe nc = mean_and_se(n_collect);
  const std::string se_method =
      m.n == 1 ? "batch means within the single replica" : "standard error over replicas";
  result.complete = result.replicas_done == c.replicas;
  result.wall_seconds = wall.seconds() + resumed_wall;
  result.particle_steps_per_second = particle_steps / std::max(result.wall_seconds, 1e-9);
  result.m_dot_dimless = m.mean / sc.mass_flow;
  result.m_dot_dimless_se = m.se / sc.mass_flow;
  const double layers = c.thickness / c.diameter;

  std::ostringstream j;
  j << "{\n";
  j << "  \"complete\": " << (result.complete ? "true" : "false") << ",\n";
  j << "  \"interrupted\": " << (result.interrupted ? "true" : "false") << ",\n";
  j << "  \"replicas\": " << m.n << ",\n";
  j << "  \"replicas_planned\": " << c.replicas << ",\n";
  j << "  \"n_particles_collect\": " << json_number(nc.mean) << ",\n";
  j << "  \"m_dot_dimless\": " << json_number(m.mean / sc.mass_flow) << ",\n";
  j << "  \"m_dot_dimless_se\": " << json_number(m.se / sc.mass_flow) << ",\n";
  j << "  \"m_dot_per_thickness_dimless\": " << json_number(m.mean / sc.mass_flow / layers) << ",\n";
  j << "  \"m_dot_per_thickness_dimless_se\": " << json_number(m.se / sc.mass_flow / layers) << ",\n";
  j << "  \"m_dot_gps\": " << json_number(m.mean) << ",\n";
  j << "  \"m_dot_gps_se\": " << json_number(m.se) << ",\n";
  j << "  \"m_dot_se_method\": \"" << se_method << "\",\n";
  j << "  \"m_s_fit_dimless\": " << json_number(ms.mean / sc.mass_flow) << ",\n";
  j << "  \"m_s_fit_dimless_se\": " << json_number(ms.se / sc.mass_flow) << ",\n";
  j << "  \"tau_fit_dimless\": " << json_number(ta.mean / sc.time) << ",\n";
  j << "  \"tau_fit_dimless_se\": " << json_number(ta.se / sc.time) << ",\n";
  j << "  \"m_s_fit_gps\": " << json_number(ms.mean) << ",\n";
  j << "  \"tau_fit_s\": " << json_number(ta.mean) << ",\n";
  j << "  \"fit_replicas\": " << ms.n << ",\n";
  j << "  \"mass_flow_scale_gps\": " << json_number(sc.mass_flow) << ",\n";
  j << "  \"time_scale_s\": " << json_number(sc.time) << ",\n";
  j << "  \"wall_seconds\": " << json_number(result.wall_seconds) << ",\n";
  j << "  \"steps\": " << result.steps << ",\n";
  j << "  \"particle_steps_per_second\": " << json_number(result.particle_steps_per_second) << ",\n";
  j << "  \"warnings\": [";
  {
    bool first = true;
    for (const ReplicaResult& r : done)
      for (const std::string& w : r.warnings) j << (first ? "" : ", ") << json_string(w), first = false;
  }
  j << "],\n";
  j << "  \"per_replica\": [";
  for (size_t k = 0; k < done.size(); ++k) {
    const ReplicaResult& r = done[k];
    j << (k ? ",\n" : "\n") << "    {\"replica\": " << r.replica << ", \"complete\": " << (r.complete ? "true" : "false")
      << ", \"m_dot_gps\": " << json_number(r.steady.rate) << ", \"m_dot_gps_se\": " << json_number(r.steady.se)
      << ", \"m_s_fit_gps\": " << json_number(r.fit.m_s) << ", \"tau_fit_s\": " << json_number(r.fit.tau)
      << ", \"n_inserted\": " << r.mass.n_inserted << ", \"n_particles_collect\": " << r.n_collect
      << ", \"settle_time_s\": " << json_number(r.settle_time)
      << ", \"surface_radius_before_reshape_cm\": " << json_number(r.surface_before_reshape)
      << ", \"warnings\": " << r.warnings.size() << ", \"wall_seconds\": " << json_number(r.wall_seconds)
      << "}";
  }
  j << "\n  ],\n";
  j << "  \"provenance\": " << provenance_json() << "\n";
  j << "}\n";
  {
    std::ofstream out(fs::path(o.out_dir) / "summary.json");
    out << j.str();
  }
  h5.write_text("/summary_json", j.str());
  h5.set_attribute("/", "replicas_done", static_cast<long>(result.replicas_done));
  h5.set_attribute("/", "interrupted", result.interrupted ? 1L : 0L);
  h5.set_attribute("/", "complete", result.complete ? 1L : 0L);
  h5.flush();
  return result;
}

}  // namespace kdem
